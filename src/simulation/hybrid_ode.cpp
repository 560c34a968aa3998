#include "dfcont/simulation/hybrid_ode.hpp"

#include <cmath>

#include "dfcont/error.hpp"

namespace dfcont::simulation {

namespace {
double sign(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }
}  // namespace

HybridOde::HybridOde(const model::Model& m, const OdeOptions& o) : m_(m), o_(o), n_(m.n()) {
  m.validate();
  for (int e = 0; e < static_cast<int>(m.elements.size()); ++e) {
    const auto& t = m.elements[static_cast<std::size_t>(e)];
    const auto& el = *t.element;
    const bool rate_law = el.uses_rate() || el.coulomb_level() > 0.0 || el.play_width() > 0.0;
    bool has_d = false;
    for (const auto& a : t.d) has_d = has_d || a.c0 != 0 || a.cp != 0 || a.cinv != 0;
    for (const auto& a : t.gd) has_d = has_d || a.c0 != 0 || a.cp != 0 || a.cinv != 0;
    if (rate_law && has_d)
      throw Error("simulation: " + el.label() + " uses the rate of an input that contains velocities (d or gd): "
                  "its rate would need accelerations; give it a position input");
    state_of_.push_back(el.state_size() > 0 ? ns_ : -1);
    if (el.play_width() > 0.0) plays_.push_back({e, ns_, el.play_width()});
    else if (el.state_size() > 0)
      throw Error("simulation: " + el.label() + " has internal states but is not a play operator");
    ns_ += el.state_size();
    if (el.coulomb_level() > 0.0 && !o_.regularised) {
      bool coupled = false;  // driven by DOFs: it can stick; driven only by inputs it cannot
      for (const auto& a : t.c) coupled = coupled || a.c0 != 0 || a.cp != 0 || a.cinv != 0;
      frictions_.push_back({e, el.coulomb_level(), 1, 0.0, coupled});
    }
    if (el.play_width() == 0.0 && el.state_size() == 0)
      for (double k : el.kinks()) kinks_.push_back({e, k});
  }
  p0_ = m.parameter_value();
  in_.shape.assign(static_cast<std::size_t>(m.ni()), 1.0);
}

void HybridOde::set_input(const Input& in) {
  in_ = in;
  if (in_.shape.empty()) in_.shape.assign(static_cast<std::size_t>(m_.ni()), 1.0);
  if (static_cast<int>(in_.shape.size()) != m_.ni())
    throw Error("simulation: " + std::to_string(in_.shape.size()) + " input weights for " +
                std::to_string(m_.ni()) + " model inputs");
}

int HybridOde::friction_of(int e) const {
  for (std::size_t i = 0; i < frictions_.size(); ++i)
    if (frictions_[i].e == e) return static_cast<int>(i);
  return -1;
}

void HybridOde::evaluate(double t, const double* y) {
  if (const double p = parameter(t); !(p == at_[static_cast<std::size_t>(cur_)].p)) {
    int hit = -1;
    for (int i = 0; i < static_cast<int>(at_.size()); ++i)
      if (at_[static_cast<std::size_t>(i)].p == p) hit = i;
    if (hit < 0) {  // computed once per parameter value, into the oldest slot
      hit = oldest_;
      oldest_ = (oldest_ + 1) % static_cast<int>(at_.size());
      AtParameter& a = at_[static_cast<std::size_t>(hit)];
      m_.at(p, a.mats);
      a.lu.compute(a.mats.M);
      a.p = p;
      a.stuck_valid = false;
    }
    cur_ = hit;
  }
  const int ni = m_.ni();
  u_.resize(ni), ud_.resize(ni), udd_.resize(ni);
  for (int k = 0; k < ni; ++k) {
    if (in_.signal) {
      const double sk = in_.shape[static_cast<std::size_t>(k)], tk = t - mats().lag(k);
      u_(k) = sk * in_.signal->value(tk);
      ud_(k) = sk * in_.signal->rate(tk);
      udd_(k) = 0.0;  // piecewise-linear path
      continue;
    }
    const double ph = in_.w * (t - mats().lag(k)), a = in_.AR * in_.shape[static_cast<std::size_t>(k)];
    u_(k) = a * std::cos(ph);
    ud_(k) = -a * in_.w * std::sin(ph);
    udd_(k) = -in_.w * in_.w * u_(k);
  }
  const Eigen::Map<const VectorXd> q(y, n_), v(y + n_, n_);
  const std::size_t ne = m_.elements.size();
  z_.resize(static_cast<int>(ne)), zd_.resize(static_cast<int>(ne));
  R_.noalias() = mats().Bu * u_;  // term by term: no temporaries on every right-hand side
  R_.noalias() += mats().Bd * ud_;
  R_.noalias() -= mats().C * v;
  R_.noalias() -= mats().K * q;
  for (std::size_t e = 0; e < ne; ++e) {
    const int ie = static_cast<int>(e);
    z_(ie) = mats().c[e].dot(q) + mats().d[e].dot(v) + mats().g[e].dot(u_) + mats().gd[e].dot(ud_);
    zd_(ie) = mats().c[e].dot(v) + mats().g[e].dot(ud_);  // d = gd = 0 for laws that use it
    const auto& el = *m_.elements[e].element;
    double f;
    if (const int fi = friction_of(ie); fi >= 0) {
      f = el.force(z_(ie), 0.0) + frictions_[static_cast<std::size_t>(fi)].F0 * frictions_[static_cast<std::size_t>(fi)].mode;
    } else if (el.coulomb_level() > 0.0) {  // regularised
      f = el.force(z_(ie), 0.0) + el.coulomb_level() * std::tanh(zd_(ie) / o_.eps);
    } else {
      f = el.force(z_(ie), zd_(ie), state_of_[e] >= 0 ? y + 2 * n_ + state_of_[e] : nullptr);
    }
    R_ -= f * mats().b[e];
  }

}

// Stuck Coulomb parts: constraints c_e.q'' + g_e.u'' = 0 with forces lambda_e along b_e:
// (C_S M^-1 B_S) lambda = C_S M^-1 R + G_S u''. (R excludes their friction: mode 0 adds nothing.)
const HybridOde::StuckSet& HybridOde::stuck_set() {
  thread_local std::vector<std::size_t> parts;
  parts.clear();
  for (std::size_t i = 0; i < frictions_.size(); ++i)
    if (frictions_[i].mode == 0) parts.push_back(i);
  AtParameter& slot = at_[static_cast<std::size_t>(cur_)];
  StuckSet& st = slot.stuck;
  if (slot.stuck_valid && parts == st.parts) return st;
  st.parts = parts;
  slot.stuck_valid = true;
  const int k = static_cast<int>(st.parts.size());
  if (k == 0) return st;
  MatrixXd Bs(n_, k);
  st.C.resize(k, n_);
  for (int j = 0; j < k; ++j) {
    const auto e = static_cast<std::size_t>(frictions_[st.parts[static_cast<std::size_t>(j)]].e);
    Bs.col(j) = mats().b[e];
    st.C.row(j) = mats().c[e].transpose();
  }
  st.B = Bs;
  st.MinvB = lu().solve(Bs);
  // Two stuck parts on the same relative motion (the freight car's two vertical frictions on
  // d phi_C) make C M^-1 B singular: the minimum-norm forces share the load and keep the motion.
  st.W.compute(st.C * st.MinvB);
  return st;
}

void HybridOde::solve_stuck() {
  const StuckSet& st = stuck_set();
  if (!st.parts.empty()) {
    VectorXd gs(static_cast<int>(st.parts.size()));
    for (std::size_t j = 0; j < st.parts.size(); ++j)
      gs(static_cast<int>(j)) = mats().g[static_cast<std::size_t>(frictions_[st.parts[j]].e)].dot(udd_);
    const VectorXd lam = st.W.solve(st.C * lu().solve(R_) + gs);
    for (std::size_t j = 0; j < st.parts.size(); ++j) frictions_[st.parts[j]].lambda = lam(static_cast<int>(j));
    R_ -= st.B * lam;
  }
  acc_ = lu().solve(R_);
}

void HybridOde::rhs(double t, const double* y, double* dy) {
  evaluate(t, y);
  solve_stuck();
  for (int i = 0; i < n_; ++i) dy[i] = y[n_ + i], dy[n_ + i] = acc_(i);
  for (const auto& pl : plays_) dy[2 * n_ + pl.state] = pl.mode != 0 ? zd_(pl.e) : 0.0;
}

namespace {
// Central difference of a scalar law, the step relative to the argument (floored).
template <class F>
double slope(F&& f, double x, double floor) {
  const double h = 1e-9 * std::max(std::fabs(x), floor);
  return (f(x + h) - f(x - h)) / (2 * h);
}
}  // namespace

bool HybridOde::jacobian(double t, const double* y, Eigen::MatrixXd& J) {
  evaluate(t, y);
  solve_stuck();
  const int N = size();
  MatrixXd dR = MatrixXd::Zero(n_, N);  // d(force sum R)/dy, stuck friction forces excluded
  dR.leftCols(n_) = -mats().K;
  dR.middleCols(n_, n_) = -mats().C;
  for (std::size_t e = 0; e < m_.elements.size(); ++e) {
    const int ie = static_cast<int>(e);
    const auto& el = *m_.elements[e].element;
    const double z = z_(ie), zd = zd_(ie), zf = 1.0 + std::fabs(z), zdf = 1.0 + std::fabs(zd);
    const double* st = state_of_[e] >= 0 ? y + 2 * n_ + state_of_[e] : nullptr;
    double fz, fzd = 0.0, fs = 0.0;
    if (friction_of(ie) >= 0 || el.coulomb_level() > 0.0) {
      fz = slope([&](double v) { return el.force(v, 0.0); }, z, zf);
      if (friction_of(ie) < 0) fzd = el.coulomb_level() / (o_.eps * std::pow(std::cosh(zd / o_.eps), 2));
    } else {
      fz = slope([&](double v) { return el.force(v, zd, st); }, z, zf);
      if (el.uses_rate()) fzd = slope([&](double v) { return el.force(z, v, st); }, zd, zdf);
      if (st) {
        double sv = *st;
        fs = slope([&](double v) { sv = v; return el.force(z, zd, &sv); }, *st, zf);
      }
    }
    const VectorXd& b = mats().b[e];
    dR.leftCols(n_) -= fz * b * mats().c[e].transpose();
    dR.middleCols(n_, n_) -= b * (fz * mats().d[e] + fzd * mats().c[e]).transpose();
    if (st) dR.col(2 * n_ + state_of_[e]) -= fs * b;
  }
  // Stuck parts: acc = M^-1 (R - B_S lambda(R)) is M^-1 (I - B_S W C_S M^-1) R + const.
  MatrixXd dacc = lu().solve(dR);
  if (const StuckSet& st = stuck_set(); !st.parts.empty()) dacc -= st.MinvB * st.W.solve(st.C * dacc);
  J = MatrixXd::Zero(N, N);
  J.block(0, n_, n_, n_).setIdentity();
  J.middleRows(n_, n_) = dacc;
  for (const auto& pl : plays_)
    if (pl.mode != 0) J.block(2 * n_ + pl.state, n_, 1, n_) = mats().c[static_cast<std::size_t>(pl.e)].transpose();
  return true;
}

void HybridOde::roots(double t, const double* y, double* g) {
  evaluate(t, y);
  solve_stuck();
  int k = 0;
  for (const auto& kk : kinks_) g[k++] = z_(kk.e) - kk.at;
  for (const auto& f : frictions_) g[k++] = f.mode != 0 ? zd_(f.e) : f.F0 - std::fabs(f.lambda);
  for (const auto& pl : plays_) {
    const double r = z_(pl.e) - y[2 * n_ + pl.state];
    if (pl.mode == 0) g[k++] = r - pl.width, g[k++] = r + pl.width;
    else g[k++] = zd_(pl.e), g[k++] = 1.0;
  }
}

void HybridOde::update_modes(double t, double* y, const int* found) {
  const int base_f = static_cast<int>(kinks_.size()), base_p = base_f + static_cast<int>(frictions_.size());
  evaluate(t, y);
  std::vector<bool> was_stuck(frictions_.size());
  for (std::size_t i = 0; i < frictions_.size(); ++i) was_stuck[i] = frictions_[i].mode == 0;
  // Coulomb parts whose rate reached zero (or all at rest at the start) try to stick.
  for (std::size_t i = 0; i < frictions_.size(); ++i) {
    auto& f = frictions_[i];
    const bool at_rest = found ? (f.mode != 0 && found[base_f + static_cast<int>(i)] != 0) : zd_(f.e) == 0.0;
    if (!found && !at_rest) f.mode = static_cast<int>(sign(zd_(f.e)));
    if (at_rest) f.mode = f.can_stick ? 0 : -f.mode;  // a prescribed input just reverses
  }
  // A stuck part whose holding force reached F0 (its root fired) breaks away, the way the force
  // pushes: at the root |lambda| = F0 to within the root tolerance, so no threshold test could
  // be trusted to see it, and the root would not fire again.
  if (found) {
    solve_stuck();
    for (std::size_t i = 0; i < frictions_.size(); ++i) {
      auto& f = frictions_[i];
      if (was_stuck[i] && found[base_f + static_cast<int>(i)] != 0 && std::fabs(f.lambda) > 0.5 * f.F0)
        f.mode = static_cast<int>(sign(f.lambda));
    }
  }
  // Release stuck parts whose holding force exceeds F0, the worst first, until consistent.
  for (std::size_t pass = 0; pass <= frictions_.size(); ++pass) {
    evaluate(t, y);
    solve_stuck();
    int worst = -1;
    double excess = 0.0;
    for (std::size_t i = 0; i < frictions_.size(); ++i) {
      const auto& f = frictions_[i];
      const double x = std::fabs(f.lambda) - f.F0;
      if (f.mode == 0 && x > excess * (1 + 1e-12) + 1e-12 * f.F0) excess = x, worst = static_cast<int>(i);
    }
    if (worst < 0) break;
    auto& f = frictions_[static_cast<std::size_t>(worst)];
    f.mode = static_cast<int>(sign(f.lambda));  // it slips the way the held force pushes
  }
  // Play operators: yield when the spring reaches the slider's range moving outward, unload when
  // z' turns back. "Moving" looks a little ahead (z' + z'' tau): at a turning point on the yield
  // surface z' is zero to within the root tolerance and the acceleration decides; deciding on the
  // sign of z' alone lets the switching function graze zero forever.
  evaluate(t, y);
  solve_stuck();
  for (std::size_t i = 0; i < plays_.size(); ++i) {
    auto& pl = plays_[i];
    double& s = y[2 * n_ + pl.state];
    const auto e = static_cast<std::size_t>(pl.e);
    const double r = z_(pl.e) - s;
    const double zdd = mats().c[e].dot(acc_) + mats().g[e].dot(udd_);
    const double tau = 1e-7 * (1.0 + std::fabs(t)), ahead = zd_(pl.e) + zdd * tau;
    if (pl.mode != 0) {
      if (found && found[base_p + 2 * static_cast<int>(i)] != 0 && ahead * pl.mode <= 0.0) pl.mode = 0;
      continue;
    }
    // Yielding: put the slider exactly on its surface (remove the root's tolerance). Staying
    // elastic: leave the state alone, or the switching function is reset to zero every event.
    if (std::fabs(r) >= pl.width * (1 - 1e-9) && ahead * r > 0.0) {
      s = z_(pl.e) - sign(r) * pl.width;
      pl.mode = static_cast<int>(sign(r));
    }
  }
}

std::vector<double> HybridOde::initial_state(const VectorXd& q, const VectorXd& v) const {
  std::vector<double> y(static_cast<std::size_t>(size()), 0.0);
  for (int i = 0; i < n_; ++i) y[static_cast<std::size_t>(i)] = q(i), y[static_cast<std::size_t>(n_ + i)] = v(i);
  const model::Matrices mats = m_.at(p0_);
  for (const auto& pl : plays_) y[static_cast<std::size_t>(2 * n_ + pl.state)] = mats.c[static_cast<std::size_t>(pl.e)].dot(q);
  return y;
}

double HybridOde::element_input(int e, double t, const double* y) {
  evaluate(t, y);
  return z_(e);
}

double HybridOde::element_force(int e, double t, const double* y) {
  evaluate(t, y);
  solve_stuck();
  const auto& el = *m_.elements[static_cast<std::size_t>(e)].element;
  if (const int fi = friction_of(e); fi >= 0) {
    const auto& f = frictions_[static_cast<std::size_t>(fi)];
    return el.force(z_(e), 0.0) + (f.mode != 0 ? f.F0 * f.mode : f.lambda);
  }
  if (el.coulomb_level() > 0.0) return el.force(z_(e), 0.0) + el.coulomb_level() * std::tanh(zd_(e) / o_.eps);
  return el.force(z_(e), zd_(e), state_of_[static_cast<std::size_t>(e)] >= 0 ? y + 2 * n_ + state_of_[static_cast<std::size_t>(e)] : nullptr);
}

int HybridOde::stuck_count() const {
  int k = 0;
  for (const auto& f : frictions_) k += f.mode == 0;
  return k;
}

}  // namespace dfcont::simulation

namespace dfcont::simulation {

void HybridOde::reset_modes() {
  for (auto& f : frictions_) f.mode = 1, f.lambda = 0.0;
  for (auto& pl : plays_) pl.mode = 0;
}

std::vector<int> HybridOde::slider_states() const {
  std::vector<int> s;
  for (const auto& pl : plays_) s.push_back(2 * n_ + pl.state);
  return s;
}

double HybridOde::continued() const {
  switch (continued_) {
    case Continued::frequency: return in_.w;
    case Continued::amplitude: return in_.AR;
    case Continued::parameter: break;
  }
  return p0_;
}

void HybridOde::set_continued(double p) {
  switch (continued_) {
    case Continued::frequency: in_.w = p; return;
    case Continued::amplitude: in_.AR = p; return;
    case Continued::parameter: break;
  }
  p0_ = p, rate_ = 0.0;
}

// A play operator driven by z = Re(Z e^{jwt}) with |Z| > width follows z - width on the way up
// from its minimum (after taking up the 2 width of play) and z + width on the way down.
std::vector<double> HybridOde::harmonic_state(const model::VectorXcd& X, double w, double t) const {
  const model::cplx e(std::cos(w * t), std::sin(w * t)), jw(0.0, w);
  const VectorXd q = (X * e).real(), v = (jw * X * e).real();
  std::vector<double> y = initial_state(q, v);
  const model::Matrices mats = m_.at(p0_);
  model::VectorXcd U(m_.ni());
  for (int k = 0; k < m_.ni(); ++k)
    U(k) = in_.AR * in_.shape[static_cast<std::size_t>(k)] * std::exp(model::cplx(0.0, -in_.w * mats.lag(k)));
  for (const auto& pl : plays_) {
    const auto ie = static_cast<std::size_t>(pl.e);
    model::cplx Z = mats.c[ie].cast<model::cplx>().dot(X);
    if (m_.ni() > 0) Z += mats.g[ie].cast<model::cplx>().dot(U);
    const double A = std::abs(Z), z = (Z * e).real(), zd = (jw * Z * e).real();
    double& s = y[static_cast<std::size_t>(2 * n_ + pl.state)];
    if (A <= pl.width) s = 0.0;
    else s = zd >= 0.0 ? std::max(-A + pl.width, z - pl.width) : std::min(A - pl.width, z + pl.width);
  }
  return y;
}

}  // namespace dfcont::simulation
