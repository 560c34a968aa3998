// Force evaluators of the harmonic-balance problem: AFT on the exact element law, and the
// describing functions for H = 1.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "dfcont/error.hpp"
#include "dfcont/problems/harmonic_balance.hpp"

namespace dfcont::problems {

namespace {

using numerics::FourierBasis;
constexpr double kPi = std::numbers::pi;

// Central-difference slope of the law in z (or zdot); steps relative to the signal's size.
double slope(const elements::Element& e, double z, double v, double h, bool in_rate) {
  if (in_rate) return (e.force(z, v + h) - e.force(z, v - h)) / (2.0 * h);
  return (e.force(z + h, v) - e.force(z - h, v)) / (2.0 * h);
}

// The angle in (lo, hi) where the trigonometric polynomial x (coefficients X, derivative DX)
// crosses `level`, x(lo) - level having the sign of `below`: safeguarded Newton.
double locate(const FourierBasis& b, const VectorXd& X, const VectorXd& DX, double level, double lo, double hi,
              double below) {
  double t = 0.5 * (lo + hi);
  for (int it = 0; it < 60; ++it) {
    const double f = b.row(t).dot(X) - level;
    if (f == 0.0) return t;
    if ((f >= 0.0) == (below >= 0.0)) lo = t; else hi = t;
    const double d = b.row(t).dot(DX), next = t - f / d;
    t = (d != 0.0 && next > lo && next < hi) ? next : 0.5 * (lo + hi);
    if (hi - lo < 1e-15 * (1.0 + hi)) break;
  }
  return std::fmod(t, 2.0 * kPi);
}

using Monotone = std::vector<std::pair<double, double>>;

// A bound on |x'''| for x = E X: the sum over harmonics of k^3 times their amplitude.
double third_derivative_bound(const FourierBasis& b, const VectorXd& X) {
  double m = 0.0;
  for (int k = 1; k <= b.harmonics(); ++k)
    m += k * k * k * std::hypot(X(FourierBasis::cos_index(k)), X(FourierBasis::sin_index(k)));
  return m;
}

// Angles between which x = E X is monotone, with x there: the samples and every extremum of x,
// so a shallow dip between two samples (a contact that starts to lift, a rate that touches zero)
// is bracketed too. An extremum is a zero of x': one where x' changes sign between two samples;
// two where it keeps its sign there but dips across zero and back (a rate that flattens as it
// crosses zero), found on either side of the extremum of x' in between. Such a dip is possible
// only where x' at a sample is within the linear interpolation's error bound,
// h^2 / 8 max |x'''|, of zero. Ends at 2 pi.
Monotone monotone_pieces(const FourierBasis& b, const VectorXd& X, const VectorXd& DX, const VectorXd& x) {
  const int N = b.samples();
  const VectorXd dx = b.synthesis() * DX, DDX = b.derivative() * DX;
  const double h = 2.0 * kPi / N, dip = h * h / 8.0 * third_derivative_bound(b, DX);
  VectorXd ddx, DDDX;  // formed only where a dip is possible
  Monotone pts;
  pts.reserve(2 * N + 1);
  auto extremum = [&](double lo, double hi, double below) {
    double t = locate(b, DX, DDX, 0.0, lo, hi, below);
    if (t < lo) t = hi;  // wrapped to 0 at the end of the period
    pts.emplace_back(t, b.row(t).dot(X));
  };
  for (int n = 0; n < N; ++n) {
    const int m = (n + 1) % N;
    const double lo = b.theta(n), hi = n + 1 == N ? 2.0 * kPi : b.theta(m);
    pts.emplace_back(lo, x(n));
    if ((dx(n) >= 0.0) != (dx(m) >= 0.0)) {
      extremum(lo, hi, dx(n));
      continue;
    }
    if (std::min(std::fabs(dx(n)), std::fabs(dx(m))) > dip) continue;
    if (ddx.size() == 0) ddx = b.synthesis() * DDX, DDDX = b.derivative() * DDX;
    if ((ddx(n) >= 0.0) == (ddx(m) >= 0.0)) continue;  // x' monotone here: no dip
    double tc = locate(b, DDX, DDDX, 0.0, lo, hi, ddx(n));
    if (tc < lo) tc = hi;
    if ((b.row(tc).dot(DX) >= 0.0) == (dx(n) >= 0.0)) continue;  // the dip stays on one side
    extremum(lo, tc, dx(n));
    extremum(tc, hi, -dx(n));
  }
  pts.emplace_back(2.0 * kPi, x(0));
  return pts;
}

// The angles where x crosses `level`, sorted: at most one in each monotone piece.
std::vector<double> crossings(const FourierBasis& b, const VectorXd& X, const VectorXd& DX, const Monotone& pts,
                              double level) {
  std::vector<double> th;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const double fa = pts[i].second - level, fc = pts[i + 1].second - level;
    if ((fa >= 0.0) != (fc >= 0.0)) th.push_back(locate(b, X, DX, level, pts[i].first, pts[i + 1].first, fa));
  }
  std::sort(th.begin(), th.end());
  return th;
}

// F0 sgn(v(theta)) integrated exactly between the zero crossings of v (a trigonometric
// polynomial), so the coefficients are smooth in V; crossings located by safeguarded Newton.
class CoulombPart {
 public:
  CoulombPart(double F0, const FourierBasis& b) : F0_(F0), b_(b) {}

  void add(const VectorXd& V, const VectorXd& v, VectorXd& F, MatrixXd* Fv) const {
    if (v.cwiseAbs().maxCoeff() == 0.0) return;  // no motion: the set-valued law gives zero by symmetry
    const VectorXd DV = b_.derivative() * V;
    const std::vector<double> th = crossings(b_, V, DV, monotone_pieces(b_, V, DV, v), 0.0);
    if (th.empty()) {
      F(0) += F0_ * (v(0) >= 0.0 ? 1.0 : -1.0);
      return;
    }
    const std::size_t k = th.size();
    // Sign on each interval (th[i], th[i+1]): that of v just after th[i].
    std::vector<double> s(k);
    for (std::size_t i = 0; i < k; ++i) s[i] = b_.row(th[i]).dot(DV) > 0.0 ? 1.0 : -1.0;
    for (std::size_t i = 0; i < k; ++i) {
      const double a = th[i], c = i + 1 < k ? th[i + 1] : th[0] + 2.0 * kPi;
      F(0) += F0_ * s[i] * (c - a) / (2.0 * kPi);
      for (int h = 1; h <= b_.harmonics(); ++h) {
        F(FourierBasis::cos_index(h)) += F0_ * s[i] * (std::sin(h * c) - std::sin(h * a)) / (kPi * h);
        F(FourierBasis::sin_index(h)) += F0_ * s[i] * (std::cos(h * a) - std::cos(h * c)) / (kPi * h);
      }
    }
    if (!Fv) return;
    // dF/dth_i = F0 (s_before - s_after) basis(th_i) / norm, dth_i/dV = -basis(th_i) / v'(th_i).
    for (std::size_t i = 0; i < k; ++i) {
      const Eigen::RowVectorXd r = b_.row(th[i]);
      const double jump = s[(i + k - 1) % k] - s[i], vt = r.dot(DV);
      if (vt == 0.0) continue;  // a tangential zero: no first-order motion of the crossing
      VectorXd dth(r.size());
      dth(0) = F0_ * jump / (2.0 * kPi);
      for (int c = 1; c < r.size(); ++c) dth(c) = F0_ * jump * r(c) / kPi;
      Fv->noalias() -= dth * (r / vt);
    }
  }

 private:
  double F0_;
  const FourierBasis& b_;
};

class Pointwise : public ForceEvaluator {
 public:
  Pointwise(elements::ElementPtr e, const FourierBasis& b) : e_(std::move(e)), b_(b), coulomb_(e_->coulomb_level(), b) {}

  void evaluate(const VectorXd& Z, const VectorXd& V, double /*w*/, bool derivs, HarmonicForce& out) const override {
    const int N = b_.samples(), m = b_.size();
    const auto& E = b_.synthesis();
    z_.noalias() = E * Z;
    v_.noalias() = E * V;
    const bool coul = e_->coulomb_level() > 0.0, pos = e_->uses_position(), rate = e_->uses_rate() && !coul;
    const double hz = 1e-7 * std::max(z_.cwiseAbs().maxCoeff(), 1e-300), hv = 1e-7 * std::max(v_.cwiseAbs().maxCoeff(), 1e-300);
    f_.resize(N), fz_.resize(N), fv_.resize(N);
    for (int n = 0; n < N; ++n) {
      const double vn = coul ? 0.0 : v_(n);  // a Coulomb part is added exactly below
      f_(n) = e_->force(z_(n), vn);
      if (!derivs) continue;
      fz_(n) = pos ? slope(*e_, z_(n), vn, hz, false) : 0.0;
      fv_(n) = rate ? slope(*e_, z_(n), vn, hv, true) : 0.0;
    }
    const auto& P = b_.analysis();
    out.F.noalias() = P * f_;
    if (derivs) {
      PE_.noalias() = P * fz_.asDiagonal();
      out.Fz.noalias() = PE_ * E;
      if (rate) {
        PE_.noalias() = P * fv_.asDiagonal();
        out.Fv.noalias() = PE_ * E;
      } else {
        out.Fv.setZero(m, m);
      }
      out.Fw.setZero(m);
    }
    if (coul) coulomb_.add(V, v_, out.F, derivs ? &out.Fv : nullptr);
  }

 private:
  elements::ElementPtr e_;
  const FourierBasis& b_;
  CoulombPart coulomb_;
  mutable VectorXd z_, v_, f_, fz_, fv_;
  mutable MatrixXd PE_;
};

// Integrals over [a, c] of the products of basis functions, G(i, l) = int phi_i phi_l, and of the
// functions themselves, g(i) = int phi_i (phi = 1, cos t, sin t, ..., cos Ht, sin Ht).
void add_products(int H, double a, double c, MatrixXd& G, VectorXd& g) {
  std::vector<double> C(2 * H + 1), S(2 * H + 1);  // int cos(n t), int sin(n t), n = 0..2H
  C[0] = c - a, S[0] = 0.0;
  for (int n = 1; n <= 2 * H; ++n) {
    C[n] = (std::sin(n * c) - std::sin(n * a)) / n;
    S[n] = (std::cos(n * a) - std::cos(n * c)) / n;
  }
  auto Sd = [&](int n) { return n >= 0 ? S[n] : -S[-n]; };
  for (int p = 0; p <= H; ++p) {
    const int cp = FourierBasis::cos_index(p), sp = FourierBasis::sin_index(p);
    g(cp) += C[p];
    if (p > 0) g(sp) += S[p];
    for (int q = 0; q <= H; ++q) {
      const int cq = FourierBasis::cos_index(q), sq = FourierBasis::sin_index(q), d = std::abs(p - q);
      G(cp, cq) += 0.5 * (C[d] + C[p + q]);
      if (p > 0 && q > 0) G(sp, sq) += 0.5 * (C[d] - C[p + q]);
      if (p > 0) G(sp, cq) += 0.5 * (S[p + q] + Sd(p - q));
      if (q > 0) G(cp, sq) += 0.5 * (S[p + q] + Sd(q - p));
    }
  }
}

// Integrals of products into Fourier coefficients, normalised as the analysis (1/2pi, 1/pi).
void as_coefficients(MatrixXd& G, VectorXd& g) {
  const Eigen::Index m = g.size();
  G.row(0) /= 2.0 * kPi;
  G.bottomRows(m - 1) /= kPi;
  g(0) /= 2.0 * kPi;
  g.tail(m - 1) /= kPi;
}

// Continuous piecewise-linear laws (deadband, stops, saturation, one-sided springs, contacts),
// f(z) = c0 + s0 z + sum_j ds_j max(z - k_j, 0), plus any Coulomb part: each ramp is integrated
// exactly over the located intervals where z > k_j. The coefficients carry no sampling error, so
// a few samples per harmonic suffice (they only find the crossings), and dF/dZ is exact: the ramp
// vanishes at the crossings, so moving them adds nothing.
class Kinked : public ForceEvaluator {
 public:
  Kinked(elements::ElementPtr e, const FourierBasis& b) : e_(std::move(e)), b_(b), coulomb_(e_->coulomb_level(), b) {
    kinks_ = e_->kinks();
    std::sort(kinks_.begin(), kinks_.end());
    kinks_.erase(std::unique(kinks_.begin(), kinks_.end()), kinks_.end());
    auto f = [&](double z) { return e_->force(z, 0.0); };
    double span = 1.0;
    for (double k : kinks_) span = std::max(span, 2.0 * std::fabs(k));
    if (kinks_.empty()) {
      s0_ = (f(span) - f(-span)) / (2.0 * span), c0_ = f(0.0);
      return;
    }
    const double k1 = kinks_.front();
    s0_ = (f(k1) - f(k1 - span)) / span, c0_ = f(k1) - s0_ * k1;
    double before = s0_;
    for (std::size_t j = 0; j < kinks_.size(); ++j) {
      const double kj = kinks_[j];
      const double after = j + 1 < kinks_.size() ? (f(kinks_[j + 1]) - f(kj)) / (kinks_[j + 1] - kj) : (f(kj + span) - f(kj)) / span;
      ds_.push_back(after - before);
      before = after;
    }
  }

  void evaluate(const VectorXd& Z, const VectorXd& V, double /*w*/, bool derivs, HarmonicForce& out) const override {
    const int m = b_.size();
    out.F = s0_ * Z;
    out.F(0) += c0_;
    if (derivs) {
      out.Fz = s0_ * MatrixXd::Identity(m, m);
      out.Fv.setZero(m, m);
      out.Fw.setZero(m);
    }
    if (!kinks_.empty()) {
      z_.noalias() = b_.synthesis() * Z;
      const VectorXd DZ = b_.derivative() * Z;
      const Monotone pieces = monotone_pieces(b_, Z, DZ, z_);  // shared by every kink
      for (std::size_t j = 0; j < kinks_.size(); ++j) ramp(Z, DZ, pieces, kinks_[j], ds_[j], out, derivs);
    }
    if (e_->coulomb_level() > 0.0) {
      v_.noalias() = b_.synthesis() * V;
      coulomb_.add(V, v_, out.F, derivs ? &out.Fv : nullptr);
    }
  }

 private:
  elements::ElementPtr e_;
  const FourierBasis& b_;
  CoulombPart coulomb_;
  std::vector<double> kinks_, ds_;
  double s0_ = 0.0, c0_ = 0.0;
  mutable VectorXd z_, v_, g_;
  mutable MatrixXd G_;

  // ds max(z - k, 0): int over {z > k} of (z - k) phi, normalised as the analysis (1/2pi, 1/pi).
  void ramp(const VectorXd& Z, const VectorXd& DZ, const Monotone& pieces, double k, double ds, HarmonicForce& out,
            bool derivs) const {
    const int m = b_.size(), H = b_.harmonics();
    const std::vector<double> th = crossings(b_, Z, DZ, pieces, k);
    if (th.empty() && z_(0) < k) return;  // below the kink all period
    G_.setZero(m, m);
    g_.setZero(m);
    if (th.empty()) {
      add_products(H, 0.0, 2.0 * kPi, G_, g_);
    } else {
      for (std::size_t i = 0; i < th.size(); ++i) {
        const double a = th[i], c = i + 1 < th.size() ? th[i + 1] : th[0] + 2.0 * kPi;
        if (b_.row(0.5 * (a + c)).dot(Z) > k) add_products(H, a, c, G_, g_);
      }
    }
    as_coefficients(G_, g_);
    out.F.noalias() += ds * (G_ * Z - k * g_);
    if (derivs) out.Fz.noalias() += ds * G_;
  }
};

// The Jenkins law K (z - s) with the slider s a play operator of half width r: |z - s| <= r,
// s moves only while it is dragged (slip, force +-K r). The settled loop is found exactly on the
// monotone pieces of z: on each, s sticks until z reaches s +- r (one located crossing), then
// slips to the piece's end. One period from s = mean z settles it (the samples' loop does the
// same); the next is integrated like the ramps: stick intervals K (z - s), slip intervals +-K r.
// The force is continuous at every switch, so moving a switch adds nothing to dF/dZ; s itself
// is z at the extremum where it stopped slipping (dz/dZ there is the basis row, z' = 0), or the
// mean when it never slips. No sampling error, and an exact Jacobian.
class Play : public ForceEvaluator {
 public:
  Play(elements::ElementPtr e, const FourierBasis& b) : e_(std::move(e)), b_(b), K_(e_->linear_gain()), r_(e_->play_width()) {}

  // Whether e's law is K (z - s) with K = its linear gain: then Play evaluates it.
  static bool applies(const elements::Element& e) {
    if (e.state_size() != 1 || !(e.play_width() > 0.0)) return false;
    const double K = e.linear_gain(), r = e.play_width();
    for (const double z : {0.0, 0.3 * r, -2.0 * r}) {
      const double s = 0.5 * r;
      if (std::fabs(e.force(z, 0.0, &s) - K * (z - s)) > 1e-12 * std::fabs(K) * (std::fabs(z) + r)) return false;
    }
    return true;
  }

  void evaluate(const VectorXd& Z, const VectorXd& /*V*/, double /*w*/, bool derivs, HarmonicForce& out) const override {
    const int m = b_.size(), H = b_.harmonics();
    z_.noalias() = b_.synthesis() * Z;
    const VectorXd DZ = b_.derivative() * Z;
    const Monotone pieces = monotone_pieces(b_, Z, DZ, z_);
    State st{Z(0), -1.0, 0};
    sweep(Z, DZ, pieces, st, nullptr);  // settles the loop
    std::vector<Interval> iv;
    sweep(Z, DZ, pieces, st, &iv);
    out.F = VectorXd::Zero(m);
    if (derivs) {
      out.Fz = MatrixXd::Zero(m, m);
      out.Fv.setZero(m, m);
      out.Fw.setZero(m);
    }
    for (const Interval& i : iv) {
      G_.setZero(m, m);
      g_.setZero(m);
      add_products(H, i.a, i.c, G_, g_);
      as_coefficients(G_, g_);
      if (i.slip != 0) {
        out.F.noalias() += (i.slip * K_ * r_) * g_;
        continue;
      }
      out.F.noalias() += K_ * (G_ * Z - i.s * g_);
      if (!derivs) continue;
      out.Fz.noalias() += K_ * G_;
      if (i.from < 0.0) out.Fz.col(0) -= K_ * g_;  // s = mean z = Z(0)
      else out.Fz.noalias() -= K_ * g_ * b_.row(i.from);
    }
  }

 private:
  struct State {
    double s;     // slider position
    double from;  // angle of the extremum whose z set s (s = z -+ r there); < 0: the mean
    int slip;     // direction of the slip in progress (0: sticking)
  };
  struct Interval {
    double a, c;
    int slip;     // 0: stick with slider s; +-1: slipping up or down (force +-K r)
    double s, from;
  };

  // Appends [a, c]; one that continues the last interval's stick or slip extends it instead.
  void emit(std::vector<Interval>* iv, double a, double c, int slip, const State& st) const {
    if (!iv || !(c > a)) return;
    if (!iv->empty()) {
      Interval& l = iv->back();
      if (l.c == a && l.slip == slip && (slip != 0 || (l.s == st.s && l.from == st.from))) {
        l.c = c;
        return;
      }
    }
    iv->push_back({a, c, slip, st.s, st.from});
  }

  // One period over the monotone pieces, from st (updated); records the intervals when iv is given.
  void sweep(const VectorXd& Z, const VectorXd& DZ, const Monotone& p, State& st, std::vector<Interval>* iv) const {
    for (std::size_t k = 0; k + 1 < p.size(); ++k) {
      const double a = p[k].first, c = p[k + 1].first, za = p[k].second, zc = p[k + 1].second;
      const int dir = zc > za ? 1 : (zc < za ? -1 : 0);
      if (dir == 0 || (st.slip != 0 && st.slip != dir)) {  // z turned: the slip stopped at a
        if (st.slip != 0) st.from = a;
        st.slip = 0;
      }
      if (dir == 0) {
        emit(iv, a, c, 0, st);
        continue;
      }
      double t = a;  // where slip starts in this piece
      if (st.slip == 0) {
        const double level = st.s + dir * r_;
        if ((zc - level) * dir <= 0.0) {  // never reaches the edge of the play
          emit(iv, a, c, 0, st);
          continue;
        }
        if ((za - level) * dir < 0.0) t = locate(b_, Z, DZ, level, a, c, za - level);
        if (t < a) t = c;  // located at the period's end (wrapped to 0)
        emit(iv, a, t, 0, st);
      }
      emit(iv, t, c, dir, st);
      st.slip = dir;
      st.s = zc - dir * r_;
    }
  }

  elements::ElementPtr e_;
  const FourierBasis& b_;
  double K_, r_;
  mutable VectorXd z_, g_;
  mutable MatrixXd G_;
};

// H = 1 describing functions: z = B + Re(Zc e^{jt}), Zc = a1 - j b1, force mean + Re(gain Zc e^{jt}).
class Describing : public ForceEvaluator {
 public:
  explicit Describing(elements::ElementPtr e) : e_(std::move(e)) {}

  void evaluate(const VectorXd& Z, const VectorXd& /*V*/, double w, bool derivs, HarmonicForce& out) const override {
    out.F = at(Z, w);
    if (!derivs) return;
    const double size = std::max({std::fabs(Z(0)), std::hypot(Z(1), Z(2)), 1e-300});
    const double h = 1e-6 * size;
    out.Fz.resize(3, 3);
    VectorXd Zp = Z;
    for (int c = 0; c < 3; ++c) {
      Zp(c) = Z(c) + h;
      const VectorXd up = at(Zp, w);
      Zp(c) = Z(c) - h;
      out.Fz.col(c) = (up - at(Zp, w)) / (2.0 * h);
      Zp(c) = Z(c);
    }
    out.Fv.setZero(3, 3);
    out.Fw.setZero(3);
    if (e_->uses_rate() && w > 0.0) {
      const double hw = 1e-6 * w;
      out.Fw = (at(Z, w + hw) - at(Z, w - hw)) / (2.0 * hw);
    }
  }

 private:
  elements::ElementPtr e_;

  VectorXd at(const VectorXd& Z, double w) const {
    const double B = Z(0), A = std::hypot(Z(1), Z(2));
    const cplx Zc(Z(1), -Z(2));
    const elements::BiasSineDF d = e_->didf(B, A, w);
    const cplx gain = B == 0.0 && A > 0.0 ? e_->sidf(A, w) : d.gain;
    const cplx Fc = A > 0.0 ? gain * Zc : cplx(0.0);
    VectorXd F(3);
    F << d.mean, Fc.real(), -Fc.imag();
    return F;
  }
};

}  // namespace

std::unique_ptr<ForceEvaluator> aft_forces(elements::ElementPtr e, const FourierBasis& basis) {
  if (Play::applies(*e)) return std::make_unique<Play>(std::move(e), basis);
  if (e->state_size() > 0) {
    std::string what = "harmonic balance: ";
    what += e->label();
    what += " has a hysteretic law other than a spring and slider, which AFT cannot evaluate yet";
    throw Error(what);
  }
  if (e->piecewise_linear()) return std::make_unique<Kinked>(std::move(e), basis);
  return std::make_unique<Pointwise>(std::move(e), basis);
}

bool aft_is_exact(const elements::Element& e) {
  return Play::applies(e) || (e.piecewise_linear() && e.state_size() == 0);
}

std::unique_ptr<ForceEvaluator> describing_forces(elements::ElementPtr e) { return std::make_unique<Describing>(std::move(e)); }

}  // namespace dfcont::problems
