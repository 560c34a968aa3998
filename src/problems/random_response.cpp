#include "dfcont/problems/random_response.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "dfcont/elements/builtin.hpp"
#include "dfcont/error.hpp"
#include "dfcont/numerics/quadrature.hpp"

namespace dfcont::problems {

using model::MatrixXcd;
using model::VectorXcd;
using std::numbers::pi;

double RandomInput::spectrum(double w, double V) const {
  if (kind == Kind::spatial) return spatial(w / V) / V;
  return kind == Kind::white ? Q / pi : K * V / (w0 * w0 + w * w);
}

namespace {
bool nonzero(const VectorXd& v) { return v.size() && v.cwiseAbs().maxCoeff() > 0.0; }
}  // namespace

RandomResponse::RandomResponse(const model::Model& m, RandomInput in, Hysteresis h)
    : m_(m), in_(std::move(in)), hyst_(h), p_(m.parameter_value()), mats_(m.at(p_)) {
  if (m.ni() == 0) throw Error("random response: model '" + m.name() + "' has no inputs");
  if (in_.shape.empty()) in_.shape.assign(static_cast<std::size_t>(m.ni()), 1.0);
  if (static_cast<int>(in_.shape.size()) != m.ni())
    throw Error("random response: " + std::to_string(in_.shape.size()) + " input weights for " +
                std::to_string(m.ni()) + " model inputs");
  if (in_.kind == RandomInput::Kind::spatial ? !in_.spatial
      : in_.kind == RandomInput::Kind::white ? !(in_.Q > 0) : !(in_.K > 0 && in_.w0 > 0))
    throw Error("random response: the input needs Q > 0 (white) or K > 0 and w0 > 0 (track; w0 = 0 is not stationary)");
  for (int e = 0; e < static_cast<int>(m.elements.size()); ++e) {
    const auto ue = static_cast<std::size_t>(e);
    const auto& el = *m.elements[ue].element;
    const bool rate = el.uses_rate() || el.state_size() > 0;
    if (rate && (nonzero(mats_.d[ue]) || nonzero(mats_.g[ue]) || nonzero(mats_.gd[ue])))
      throw Error("random response: " + el.label() + " depends on the rate of an input with velocity or track "
                  "terms, whose variance is unbounded under white-noise input");
    const std::string name = m.elements[ue].element->name();
    if (el.play_width() > 0.0 && hyst_ == Hysteresis::auxiliary) {
      sig_.push_back({e, Sigma::Of::moment, "sigma_M(" + name + ")"});
      aux_.push_back(e);
      continue;
    }
    sig_.push_back({e, Sigma::Of::input, "sigma(" + name + ")"});
    if (rate) sig_.push_back({e, Sigma::Of::rate, "sigma_dot(" + name + ")"});
  }
  // Natural frequencies of the linear model: where |H|^2 peaks, so the quadrature splits there.
  for (const cplx& ev : model::eigenvalues(model::state_matrix(mats_, 0.0, model::linear_gains(m))))
    if (ev.imag() > 0.0) cuts_.push_back(ev.imag());
  if (in_.kind == RandomInput::Kind::track) cuts_.push_back(in_.w0);
  for (double W : in_.spatial_cuts) cuts_.push_back(W * p_);
}

bool RandomResponse::delay_free() const { return mats_.lag.size() == 0 || mats_.lag.cwiseAbs().maxCoeff() == 0.0; }

double RandomResponse::aux_rate(const VectorXd& s, int e) const {
  if (s.size() == 0) return 0.0;
  for (std::size_t i = 0; i < sig_.size(); ++i)
    if (sig_[i].element == e && sig_[i].of == Sigma::Of::moment) {
      const auto* j = dynamic_cast<const elements::Jenkins*>(m_.elements[static_cast<std::size_t>(e)].element.get());
      if (!j) throw Error("random response: the auxiliary moment state is defined for the jenkins element only");
      return j->seed_auxiliary_rate(s(static_cast<int>(i)));  // (Kbar/psi0) erfc(K psi0/(sqrt2 sigma_M)), 3-86
    }
  return 0.0;
}

std::vector<cplx> RandomResponse::gains(const VectorXd& s, double w) const {
  std::vector<cplx> N;
  for (int e = 0; e < static_cast<int>(m_.elements.size()); ++e) {
    const auto& el = *m_.elements[static_cast<std::size_t>(e)].element;
    if (s.size() == 0) {  // the linear model (initial guess)
      N.emplace_back(el.linear_gain(), 0.0);
      continue;
    }
    double sz = 1.0, szd = 1.0;
    bool aux = false;
    for (std::size_t i = 0; i < sig_.size(); ++i) {
      if (sig_[i].element != e) continue;
      if (sig_[i].of == Sigma::Of::input) sz = s(static_cast<int>(i));
      if (sig_[i].of == Sigma::Of::rate) szd = s(static_cast<int>(i));
      if (sig_[i].of == Sigma::Of::moment) aux = true;
    }
    if (aux) {
      const double K = el.linear_gain();
      N.push_back(K * cplx(0.0, w) / cplx(aux_rate(s, e), w));  // M = K jw Z / (jw + a)
      continue;
    }
    const elements::GaussianDF g = el.ridf(0.0, sz, szd);
    N.emplace_back(g.k, w * g.c);
  }
  return N;
}

VectorXcd RandomResponse::forcing(double w, const VectorXcd& sh, const std::vector<cplx>& N, std::vector<cplx>& zu) const {
  const cplx jw(0.0, w);
  VectorXcd F = mats_.Bu.cast<cplx>() * sh + jw * (mats_.Bd.cast<cplx>() * sh);
  zu.resize(N.size());
  for (std::size_t e = 0; e < N.size(); ++e) {
    zu[e] = mats_.g[e].cast<cplx>().dot(sh) + jw * mats_.gd[e].cast<cplx>().dot(sh);
    F -= N[e] * zu[e] * mats_.b[e].cast<cplx>();
  }
  return F;
}

void RandomResponse::transfer(const VectorXd& s, double w, VectorXcd& q, VectorXcd& z) const {
  const cplx jw(0.0, w);
  VectorXcd sh(m_.ni());
  for (int k = 0; k < m_.ni(); ++k) sh(k) = in_.shape[static_cast<std::size_t>(k)] * std::exp(-jw * mats_.lag(k));
  const std::vector<cplx> N = gains(s, w);
  std::vector<cplx> zu;
  const VectorXcd F = forcing(w, sh, N, zu);
  q = model::dynamic_matrix(mats_, w, N).partialPivLu().solve(F);
  z.resize(static_cast<int>(N.size()));
  for (std::size_t e = 0; e < N.size(); ++e)
    z(static_cast<int>(e)) = mats_.c[e].cast<cplx>().dot(q) + jw * mats_.d[e].cast<cplx>().dot(q) + zu[e];
}

double RandomResponse::scale_frequency() const {
  return cuts_.empty() ? 1.0 : *std::max_element(cuts_.begin(), cuts_.end());
}

std::vector<bool> RandomResponse::acceleration_bounded(const VectorXd& s) const {
  // An acceleration has a finite rms only if its PSD falls faster than 1/w (not so for white
  // noise, or a track input acting through a damper). Far above the dynamics the acceleration
  // tends to M^-1 F(w); its bound summed over the inputs (no cancellation between axle delays)
  // times w S(w) must fall by more than a factor 3 over a decade (PSD ~ w^-1.5 or faster).
  const int n = m_.n();
  const Eigen::PartialPivLU<MatrixXd> lu(mats_.M);
  auto tail = [&](double w) {
    const std::vector<cplx> N = gains(s, w);
    VectorXd bound = VectorXd::Zero(n);
    std::vector<cplx> zu;
    for (int k = 0; k < m_.ni(); ++k) {
      VectorXcd sh = VectorXcd::Zero(m_.ni());
      sh(k) = in_.shape[static_cast<std::size_t>(k)];
      bound += lu.solve(forcing(w, sh, N, zu)).cwiseAbs();
    }
    return VectorXd(bound.array().square() * (w * in_.spectrum(w, p_)));
  };
  const double w1 = 1e3 * scale_frequency();
  const VectorXd t1 = tail(w1), t2 = tail(10.0 * w1);
  std::vector<bool> out(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) out[static_cast<std::size_t>(j)] = t2(j) <= t1(j) / 3.0;
  return out;
}

// what = 0: the unknown sigmas; what = 1: rms of q, q' and element inputs; what = 2: rms of q''.
VectorXd RandomResponse::integrate(const VectorXd& s, int what, double w_lo, double w_hi) const {
  const int n = m_.n(), ne = static_cast<int>(m_.elements.size());
  const int size = what == 0 ? static_cast<int>(sig_.size()) : what == 1 ? 2 * n + ne : n;
  const double ws = scale_frequency();
  const std::vector<bool> bounded =
      what == 2 && std::isinf(w_hi) ? acceleration_bounded(s) : std::vector<bool>(static_cast<std::size_t>(n), true);
  auto f = [&](double th) -> VectorXd {
    const double c = std::cos(th), w = ws * std::tan(th), jac = ws / (c * c);
    VectorXcd q, z;
    transfer(s, w, q, z);
    const double S = in_.spectrum(w, p_) * jac;
    VectorXd out(size);
    if (what == 0) {
      const std::vector<cplx> N = hyst_ == Hysteresis::auxiliary ? gains(s, w) : std::vector<cplx>{};
      for (std::size_t i = 0; i < sig_.size(); ++i) {
        const cplx ze = z(sig_[i].element);
        const double a2 = std::norm(ze);
        out(static_cast<int>(i)) = S * (sig_[i].of == Sigma::Of::input  ? a2
                                        : sig_[i].of == Sigma::Of::rate ? w * w * a2
                                                                        : std::norm(N[static_cast<std::size_t>(sig_[i].element)] * ze));
      }
    } else if (what == 1) {
      for (int j = 0; j < n; ++j) out(j) = S * std::norm(q(j)), out(n + j) = S * w * w * std::norm(q(j));
      for (int e = 0; e < ne; ++e) out(2 * n + e) = S * std::norm(z(e));
    } else {
      for (int j = 0; j < n; ++j) out(j) = bounded[static_cast<std::size_t>(j)] ? S * std::pow(w, 4) * std::norm(q(j)) : 0.0;
    }
    return out;
  };
  std::vector<double> cuts;
  for (double w : cuts_) cuts.push_back(std::atan(w / ws));
  numerics::QuadOptions o;
  o.rel_tol = rel_tol_;
  o.abs_tol = 0.0;
  o.max_intervals = 2000;
  const double th_hi = std::isinf(w_hi) ? 0.5 * pi : std::atan(w_hi / ws);
  VectorXd v = numerics::integrate_pieces<VectorXd>(f, std::atan(w_lo / ws), th_hi, cuts, o).cwiseMax(0.0).cwiseSqrt();
  if (what == 2)
    for (std::size_t j = 0; j < bounded.size(); ++j)
      if (!bounded[j]) v(static_cast<int>(j)) = std::numeric_limits<double>::quiet_NaN();
  return v;
}

VectorXd RandomResponse::frequency(const VectorXd& s) const { return integrate(s, 0); }

RandomResponse::StateSpace RandomResponse::state_space(const VectorXd& s, bool inputs) const {
  const int n = m_.n(), ne = static_cast<int>(m_.elements.size());
  const bool track = inputs && in_.kind == RandomInput::Kind::track;
  const int ix = 2 * n, im = 2 * n + (track ? 1 : 0), N = im + static_cast<int>(aux_.size());
  const VectorXd sh = inputs ? VectorXd(Eigen::Map<const VectorXd>(in_.shape.data(), m_.ni())) : VectorXd::Zero(m_.ni());
  StateSpace ss;
  MatrixXd& A = ss.A;
  VectorXd& G = ss.G;
  A = MatrixXd::Zero(N, N), G = VectorXd::Zero(N);
  MatrixXd Fm = MatrixXd::Zero(n, N);
  VectorXd Fg = VectorXd::Zero(n);
  ss.aux0 = im;
  A.block(0, n, n, n).setIdentity();
  Fm.leftCols(n) = -mats_.K;
  Fm.middleCols(n, n) = -mats_.C;
  const VectorXd bu = mats_.Bu * sh, bd = mats_.Bd * sh;
  if (track) {
    Fm.col(ix) += bu - in_.w0 * bd;
    Fg += bd;
    A(ix, ix) = -in_.w0;
    G(ix) = 1.0;
  } else {
    if (nonzero(bd)) throw Error("random response: white-noise input cannot enter through its rate (Bd)");
    Fg += bu;
  }
  int k_aux = 0;
  auto& zrow = ss.z;
  auto& zdrow = ss.zd;
  zrow.resize(static_cast<std::size_t>(ne)), zdrow.resize(static_cast<std::size_t>(ne));
  for (int e = 0; e < ne; ++e) {
    const auto ue = static_cast<std::size_t>(e);
    Eigen::RowVectorXd az = Eigen::RowVectorXd::Zero(N), azd = Eigen::RowVectorXd::Zero(N);
    az.head(n) = mats_.c[ue].transpose();
    az.segment(n, n) = mats_.d[ue].transpose();
    const double gs = mats_.g[ue].dot(sh);
    if (gs != 0.0) {
      if (!track) throw Error("random response: an element input containing white noise has unbounded variance");
      az(ix) = gs;
    }
    azd.segment(n, n) = mats_.c[ue].transpose();
    zrow[ue] = az, zdrow[ue] = azd;
    if (std::find(aux_.begin(), aux_.end(), e) != aux_.end()) {
      const int r = im + k_aux++;
      Fm.col(r) -= mats_.b[ue];
      A.row(r) = m_.elements[ue].element->linear_gain() * azd;
      A(r, r) -= aux_rate(s, e);
      continue;
    }
    const auto& el = *m_.elements[ue].element;
    double sz = 1.0, szd = 1.0;
    for (std::size_t i = 0; i < sig_.size(); ++i) {
      if (sig_[i].element != e) continue;
      if (sig_[i].of == Sigma::Of::input) sz = s(static_cast<int>(i));
      if (sig_[i].of == Sigma::Of::rate) szd = s(static_cast<int>(i));
    }
    const elements::GaussianDF gd = el.ridf(0.0, sz, szd);
    Fm -= mats_.b[ue] * (gd.k * az + gd.c * azd);
  }
  Eigen::PartialPivLU<MatrixXd> lu(mats_.M);
  A.block(n, 0, n, N) = lu.solve(Fm);
  G.segment(n, n) = lu.solve(Fg);
  return ss;
}

std::optional<cplx> RandomResponse::unstable_mode(const VectorXd& s) const {
  const MatrixXd A = state_space(s, false).A;
  const cplx e = model::eigenvalues(A).front();
  // Eigenvalues are known to about eps ||A||, which held (stuck) elements make large: their slow
  // relaxation modes, -k/c, land on either side of zero.
  const double resolution = 64 * std::numeric_limits<double>::epsilon() * A.cwiseAbs().colwise().sum().maxCoeff();
  return e.real() > resolution ? std::optional<cplx>(e) : std::nullopt;
}

VectorXd RandomResponse::lyapunov(const VectorXd& s) const {
  if (!delay_free())
    throw Error("random response: the state-space (Lyapunov) solver needs delay-free inputs; "
                "use the frequency-domain solver for axle delays");
  if (in_.kind == RandomInput::Kind::spatial)
    throw Error("random response: the state-space (Lyapunov) solver needs white noise or the first-order "
                "track filter; a tabulated spatial spectrum uses the frequency-domain solver");
  const StateSpace ss = state_space(s, true);
  const MatrixXd& A = ss.A;
  const VectorXd& G = ss.G;
  const auto& zrow = ss.z;
  const auto& zdrow = ss.zd;
  const int N = static_cast<int>(A.rows()), im = ss.aux0;
  const bool track = in_.kind == RandomInput::Kind::track;
  const double Q = track ? pi * in_.K * p_ : in_.Q;
  // A P + P A^T = -Q G G^T by Kronecker products (small systems).
  const MatrixXd I = MatrixXd::Identity(N, N);
  MatrixXd L(N * N, N * N);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) L.block(i * N, j * N, N, N) = A(i, j) * I + (i == j ? A : MatrixXd::Zero(N, N));
  const MatrixXd R = -Q * G * G.transpose();
  const VectorXd p = L.partialPivLu().solve(Eigen::Map<const VectorXd>(R.data(), N * N));
  const MatrixXd P = Eigen::Map<const MatrixXd>(p.data(), N, N);
  VectorXd out(static_cast<int>(sig_.size()));
  for (std::size_t i = 0; i < sig_.size(); ++i) {
    const auto e = static_cast<std::size_t>(sig_[i].element);
    double v = 0.0;
    if (sig_[i].of == Sigma::Of::input) v = zrow[e] * P * zrow[e].transpose();
    if (sig_[i].of == Sigma::Of::rate) v = zdrow[e] * P * zdrow[e].transpose();
    if (sig_[i].of == Sigma::Of::moment) {
      const int r = im + static_cast<int>(std::find(aux_.begin(), aux_.end(), sig_[i].element) - aux_.begin());
      v = P(r, r);
    }
    out(static_cast<int>(i)) = std::sqrt(std::max(v, 0.0));
  }
  return out;
}

RandomResponse::Solution RandomResponse::solve(bool freq, bool substitution, double tol, int max_iter) const {
  auto sigmas = [&](const VectorXd& s) -> VectorXd { return freq ? frequency(s) : lyapunov(s); };
  Solution r;
  // Start from the linear model (every element's linear_gain), by the frequency-domain integrals.
  VectorXd x = frequency(VectorXd()).array().log().matrix();
  for (int i = 0; i < x.size(); ++i)
    if (!std::isfinite(x(i))) x(i) = 0.0;
  const int k = static_cast<int>(x.size());
  // At most a factor e^kMaxLogStep on any sigma per step: far from the fixed point the local
  // model in log sigma can point anywhere (a start with the friction stuck).
  constexpr double kMaxLogStep = 3.0;
  // A friction element that stays stuck has no finite fixed point: its Gaussian gain grows as its
  // sigma shrinks, and the sigma it yields stays a fixed fraction of the one assumed. Such a sigma
  // is held at a floor, far below its start, while computed <= assumed holds there.
  const VectorXd floor = x.array() + std::log(held_fraction(freq));
  std::vector<bool> held(static_cast<std::size_t>(k), false);
  if (stuck_start_)  // every friction element starts stuck: its rate sigma at the floor
    for (int i = 0; i < k; ++i)
      if (sig_[static_cast<std::size_t>(i)].of == Sigma::Of::rate &&
          m_.elements[static_cast<std::size_t>(sig_[static_cast<std::size_t>(i)].element)].element->coulomb_level() > 0.0)
        x(i) = floor(i), held[static_cast<std::size_t>(i)] = true;
  auto F = [&](const VectorXd& xx) -> VectorXd {
    const VectorXd s = xx.array().exp().matrix();
    if (!(s.allFinite() && s.minCoeff() > 0.0)) return VectorXd::Constant(k, std::numeric_limits<double>::quiet_NaN());
    return sigmas(s).array().log().matrix() - xx;
  };
  auto residual = [&](const VectorXd& f) {
    double m = 0.0;
    for (int i = 0; i < k; ++i) {
      if (std::isnan(f(i))) return std::numeric_limits<double>::infinity();
      m = std::max(m, held[static_cast<std::size_t>(i)] ? std::max(f(i), 0.0) : std::fabs(f(i)));
    }
    return m;
  };
  // Holds the sigmas below their floor, and those whose computed value vanished (no motion at all:
  // the state-space covariance of a stuck link's relative motion is lost to cancellation).
  auto hold = [&](VectorXd& xx) {
    for (int i = 0; i < k; ++i)
      if (xx(i) < floor(i)) xx(i) = floor(i), held[static_cast<std::size_t>(i)] = true;
    VectorXd ff = F(xx);
    bool again = false;
    for (int i = 0; i < k; ++i)
      if (ff(i) == -std::numeric_limits<double>::infinity() && !held[static_cast<std::size_t>(i)])
        xx(i) = floor(i), held[static_cast<std::size_t>(i)] = again = true;
    return again ? F(xx) : ff;
  };
  // One step of the seed's substitution on the free sigmas: each moves to the value it yields
  // (by at most e^kMaxLogStep).
  auto substitute = [&](const std::vector<int>& free, const VectorXd& fx, VectorXd& xx) {
    for (int i : free) xx(i) += std::clamp(fx(i), -kMaxLogStep, kMaxLogStep);
    return hold(xx);
  };
  if (stuck_start_) {  // the other sigmas from the model with the friction stuck, not the unstable linear one
    const VectorXd f0 = F(x);
    for (int i = 0; i < k; ++i)
      if (!held[static_cast<std::size_t>(i)] && std::isfinite(f0(i))) x(i) += f0(i);
  }
  VectorXd f = hold(x);
  // Newton that stalls (the residual not halved in kStall iterations: a friction element on the
  // edge of sticking, where the map is nearly neutral in its sigma and not smooth) hands over to
  // substitution, which contracts there; its iterations are each one evaluation, not one per
  // unknown, so it is given kSubstitution times Newton's budget.
  constexpr int kStall = 8, kSubstitution = 10;
  std::vector<double> history;
  for (r.iterations = 0; r.iterations < max_iter; ++r.iterations) {
    for (int i = 0; i < k; ++i)  // a held sigma that now yields more than its floor is free again
      if (held[static_cast<std::size_t>(i)] && f(i) > 0.0) held[static_cast<std::size_t>(i)] = false;
    r.residual = residual(f);
    if (on_iteration_) on_iteration_(r.iterations, r.residual);
    if (!std::isfinite(r.residual)) {
      r.why = "a standard deviation became zero or not finite";
      break;
    }
    if (r.residual < tol) {
      r.converged = true;
      break;
    }
    history.push_back(r.residual);
    if (!substitution && history.size() > kStall && !(r.residual < 0.5 * history[history.size() - 1 - kStall])) {
      substitution = true;
      r.substitution_from = r.iterations;
      max_iter = r.iterations + kSubstitution * max_iter;
    }
    if (substitution) {
      x += f.cwiseMax(floor - x);  // the seed's scheme: assume what was computed
      f = hold(x);
      continue;
    }
    std::vector<int> free;
    for (int i = 0; i < k; ++i)
      if (!held[static_cast<std::size_t>(i)]) free.push_back(i);
    const int nf = static_cast<int>(free.size());
    MatrixXd J(nf, nf);
    VectorXd ff(nf);
    for (int c = 0; c < nf; ++c) {
      const int j = free[static_cast<std::size_t>(c)];
      ff(c) = f(j);
      VectorXd xp = x;
      // Forward differences of integrals known to rel_tol_: a smaller step differences noise.
      const double h = std::max(1e-7, std::sqrt(rel_tol_)) * std::max(1.0, std::fabs(x(j)));
      xp(j) += h;
      const VectorXd fp = F(xp);
      for (int rr = 0; rr < nf; ++rr) J(rr, c) = (fp(free[static_cast<std::size_t>(rr)]) - f(free[static_cast<std::size_t>(rr)])) / h;
    }
    // A sigma that yields a fixed fraction (< 1) of itself, whatever it is (d f_i / d x_i = 0), is
    // a stuck element on its way to zero, which Newton in log sigma would never reach: hold it.
    bool stuck = false;
    for (int c = 0; c < nf; ++c)
      if (ff(c) < -1e-3 && std::fabs(J(c, c)) < 0.05) {
        const int j = free[static_cast<std::size_t>(c)];
        x(j) = floor(j), held[static_cast<std::size_t>(j)] = stuck = true;
      }
    if (stuck) {
      f = hold(x);
      continue;
    }
    // One that yields a fixed multiple (> 1) of itself is slipping far more than assumed (a start
    // with the friction stuck): Newton in log sigma cannot see how far; substitution moves it there.
    bool slipping = false;
    for (int c = 0; c < nf; ++c) slipping = slipping || (ff(c) > 0.1 && std::fabs(J(c, c)) < 0.05);
    if (slipping) {
      f = substitute(free, VectorXd(f), x);
      continue;
    }
    const VectorXd dfree = -J.fullPivLu().solve(ff);
    VectorXd dx = VectorXd::Zero(k);
    for (int c = 0; c < nf; ++c) dx(free[static_cast<std::size_t>(c)]) = dfree(c);
    // (Only rises are capped: a fall is bounded by the floor.)
    if (const double big = dx.maxCoeff(); big > kMaxLogStep) dx *= kMaxLogStep / big;
    const std::vector<bool> held_before = held;
    double t = 1.0;
    auto trial = [&](double tt, VectorXd& xn) {
      held = held_before;
      xn = x + tt * dx;
      return hold(xn);
    };
    VectorXd xn, fn = trial(t, xn);
    while (!(residual(fn) < r.residual) && t > 1e-4) fn = trial(t *= 0.5, xn);
    if (!(residual(fn) < r.residual)) {
      // Newton's direction is no use this far out: one step of the seed's substitution instead,
      // which moves every free sigma to the value it yields (at most by e^kMaxLogStep).
      held = held_before;
      xn = x;
      fn = substitute(free, f, xn);
    }
    x = xn, f = fn;
  }
  if (!r.converged && r.why.empty()) r.why = "no convergence in " + std::to_string(max_iter) + " iterations";
  for (int i = 0; i < k; ++i)
    if (held[static_cast<std::size_t>(i)]) r.held.push_back(static_cast<int>(i));
  r.sigma = x.array().exp().matrix();
  return r;
}

RandomResponse::Stats RandomResponse::statistics(const VectorXd& s, double w_lo, double w_hi) const {
  const VectorXd v = integrate(s, 1, w_lo, w_hi);
  const int n = m_.n(), ne = static_cast<int>(m_.elements.size());
  return {v.head(n), v.segment(n, n), integrate(s, 2, w_lo, w_hi), v.tail(ne)};
}

MatrixXd RandomResponse::psd(const VectorXd& s, const std::vector<double>& w) const {
  const int n = m_.n(), ne = static_cast<int>(m_.elements.size());
  MatrixXd out(static_cast<int>(w.size()), 2 * n + ne);
  for (std::size_t i = 0; i < w.size(); ++i) {
    VectorXcd q, z;
    transfer(s, w[i], q, z);
    const double S = in_.spectrum(w[i], p_), w4 = std::pow(w[i], 4);
    for (int j = 0; j < n; ++j) out(static_cast<int>(i), j) = S * std::norm(q(j)), out(static_cast<int>(i), n + j) = S * w4 * std::norm(q(j));
    for (int e = 0; e < ne; ++e) out(static_cast<int>(i), 2 * n + e) = S * std::norm(z(e));
  }
  return out;
}

}  // namespace dfcont::problems
