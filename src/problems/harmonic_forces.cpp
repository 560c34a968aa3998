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

// F0 sgn(v(theta)) integrated exactly between the zero crossings of v (a trigonometric
// polynomial), so the coefficients are smooth in V; crossings located by safeguarded Newton.
class CoulombPart {
 public:
  CoulombPart(double F0, const FourierBasis& b) : F0_(F0), b_(b) {}

  void add(const VectorXd& V, const VectorXd& v, VectorXd& F, MatrixXd* Fv) const {
    const int N = b_.samples();
    if (v.cwiseAbs().maxCoeff() == 0.0) return;  // no motion: the set-valued law gives zero by symmetry
    const VectorXd DV = b_.derivative() * V;
    std::vector<double> th;
    for (int n = 0; n < N; ++n) {
      const int m = (n + 1) % N;
      if ((v(n) >= 0.0) == (v(m) >= 0.0)) continue;
      th.push_back(locate(V, DV, b_.theta(n), n + 1 == N ? 2.0 * kPi : b_.theta(m), v(n)));
    }
    if (th.empty()) {
      F(0) += F0_ * (v(0) >= 0.0 ? 1.0 : -1.0);
      return;
    }
    std::sort(th.begin(), th.end());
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

  double locate(const VectorXd& V, const VectorXd& DV, double lo, double hi, double vlo) const {
    double t = 0.5 * (lo + hi);
    for (int it = 0; it < 60; ++it) {
      const double f = b_.row(t).dot(V);
      if (f == 0.0) return t;
      if ((f >= 0.0) == (vlo >= 0.0)) lo = t; else hi = t;
      const double d = b_.row(t).dot(DV), next = t - f / d;
      t = (d != 0.0 && next > lo && next < hi) ? next : 0.5 * (lo + hi);
      if (hi - lo < 1e-15 * (1.0 + hi)) break;
    }
    return std::fmod(t, 2.0 * kPi);
  }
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

// Rate-independent hysteresis: the settled loop over the samples; Fz by differences of the map.
class Hysteretic : public ForceEvaluator {
 public:
  Hysteretic(elements::ElementPtr e, const FourierBasis& b) : e_(std::move(e)), b_(b) {}

  void evaluate(const VectorXd& Z, const VectorXd& V, double /*w*/, bool derivs, HarmonicForce& out) const override {
    const int m = b_.size();
    out.F = map(Z, V);
    if (!derivs) return;
    out.Fz.resize(m, m);
    const double h = 1e-7 * std::max(Z.cwiseAbs().maxCoeff(), 1e-300);
    VectorXd Zp = Z;
    for (int c = 0; c < m; ++c) {
      Zp(c) = Z(c) + h;
      const VectorXd up = map(Zp, V);
      Zp(c) = Z(c) - h;
      out.Fz.col(c) = (up - map(Zp, V)) / (2.0 * h);
      Zp(c) = Z(c);
    }
    out.Fv.setZero(m, m);
    out.Fw.setZero(m);
  }

 private:
  elements::ElementPtr e_;
  const FourierBasis& b_;
  mutable VectorXd z_, v_, f_;

  VectorXd map(const VectorXd& Z, const VectorXd& V) const {
    z_.noalias() = b_.synthesis() * Z;
    v_.noalias() = b_.synthesis() * V;
    f_.resize(b_.samples());
    e_->steady_cycle({z_.data(), static_cast<std::size_t>(z_.size())}, {v_.data(), static_cast<std::size_t>(v_.size())},
                     {f_.data(), static_cast<std::size_t>(f_.size())});
    return b_.analysis() * f_;
  }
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
  if (e->state_size() > 0) return std::make_unique<Hysteretic>(std::move(e), basis);
  return std::make_unique<Pointwise>(std::move(e), basis);
}

std::unique_ptr<ForceEvaluator> describing_forces(elements::ElementPtr e) { return std::make_unique<Describing>(std::move(e)); }

}  // namespace dfcont::problems
