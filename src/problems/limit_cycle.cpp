#include "dfcont/problems/limit_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dfcont/error.hpp"

namespace dfcont::problems {

LimitCycle::LimitCycle(const model::Model& m, int ref_dof) : m_(&m), n_(m.n()), ref_(ref_dof) {
  if (ref_ < 0 || ref_ >= n_) throw Error("limit cycle: reference DOF index out of range");
  scale_ = VectorXd::Ones(dim());
  row_scale_ = VectorXd::Ones(n_);
}

VectorXcd LimitCycle::X(const VectorXd& x) const {
  VectorXcd X(n_);
  int k = 0;
  for (int j = 0; j < n_; ++j) {
    if (j == ref_) {
      X(j) = x(iA());
      continue;
    }
    X(j) = cplx(x(2 * k), x(2 * k + 1));
    ++k;
  }
  return X;
}

void LimitCycle::X(const VectorXd& x, VectorXd& re, VectorXd& im) const {
  re.resize(n_), im.resize(n_);
  int k = 0;
  for (int j = 0; j < n_; ++j) {
    if (j == ref_) {
      re(j) = x(iA()), im(j) = 0.0;
      continue;
    }
    re(j) = x(2 * k), im(j) = x(2 * k + 1);
    ++k;
  }
}

VectorXd LimitCycle::pack(const VectorXcd& Xin, double w, double p) const {
  const cplx rot = std::abs(Xin(ref_)) > 0 ? std::conj(Xin(ref_)) / std::abs(Xin(ref_)) : cplx(1.0);
  const VectorXcd X = Xin * rot;
  VectorXd x(dim());
  int k = 0;
  for (int j = 0; j < n_; ++j) {
    if (j == ref_) continue;
    x(2 * k) = X(j).real();
    x(2 * k + 1) = X(j).imag();
    ++k;
  }
  x(iw()) = w;
  x(ip()) = p;
  x(iA()) = std::abs(X(ref_));
  return x;
}

std::vector<cplx> LimitCycle::gains(const model::Matrices& mats, const VectorXcd& X, double w) const {
  const VectorXcd z = model::element_inputs(mats, X, w);
  std::vector<cplx> g(m_->elements.size());
  for (std::size_t e = 0; e < g.size(); ++e) g[e] = m_->elements[e].element->sidf(std::abs(z(static_cast<int>(e))), w);
  return g;
}

const model::Matrices& LimitCycle::matrices(double p) const {
  if (!(p == work_p_)) {
    m_->at(p, work_, false);
    work_p_ = p;
  }
  return work_;
}

void LimitCycle::residual(const VectorXd& x, VectorXd& F) const {
  const double w = x(iw()), p = x(ip());
  // Scratch per thread: the residual runs at every Newton iterate.
  thread_local VectorXd Xr, Xi, rr, ri;
  thread_local VectorXcd z;
  thread_local MatrixXd Kd;
  X(x, Xr, Xi);
  matrices(p);
  // r = (K - w^2 M + jw C) X + sum_e N_e Z_e b_e, without forming the dynamic matrix.
  model::element_inputs(work_, Xr, Xi, w, z);
  // In real arithmetic, r = rr + j ri. Coefficient-wise products: for these few DOFs the
  // general matrix-vector kernel's set-up costs more than the product.
  Kd = work_.K - w * w * work_.M;
  rr.noalias() = Kd.lazyProduct(Xr);
  rr.noalias() -= w * work_.C.lazyProduct(Xi);
  ri.noalias() = Kd.lazyProduct(Xi);
  ri.noalias() += w * work_.C.lazyProduct(Xr);
  for (std::size_t e = 0; e < m_->elements.size(); ++e) {
    const cplx ze = z(static_cast<int>(e));
    const cplx f = m_->elements[e].element->sidf(std::abs(ze), w) * ze;
    rr += f.real() * work_.b[e], ri += f.imag() * work_.b[e];
  }
  F.resize(2 * n_);
  for (int i = 0; i < n_; ++i) {
    const double s = row_scale_(i) * std::max(std::fabs(scale_(iA())), 1e-300);
    F(2 * i) = rr(i) / s;
    F(2 * i + 1) = ri(i) / s;
  }
}

void LimitCycle::put_column(MatrixXd& J, int col, const VectorXd& re, const VectorXd& im) const {
  const double inv = 1.0 / std::max(std::fabs(scale_(iA())), 1e-300);
  for (int i = 0; i < n_; ++i) {
    const double s = inv / row_scale_(i);
    J(2 * i, col) = re(i) * s;
    J(2 * i + 1, col) = im(i) * s;
  }
}

void LimitCycle::dof_columns(const model::MatrixXcd& D, const VectorXcd& z, const std::vector<cplx>& g, double w,
                             MatrixXd& J) const {
  // dr/dRe X_j = D e_j + sum_e g_e Re(conj(Z_e) a_e(j)) b_e and dr/dIm X_j = j D e_j -
  // sum_e g_e Im(conj(Z_e) a_e(j)) b_e, a_e = c_e + jw d_e: with P = [g_e b_e] and W(e, j) =
  // conj(Z_e) a_e(j) over the elements whose gain moves, two real products P W for all columns.
  const std::size_t ne = g.size();
  int k = 0;
  for (std::size_t e = 0; e < ne; ++e) k += g[e] != 0.0;
  // Sized for every element once, used for the k that move (k changes from call to call).
  thread_local MatrixXd Pr, Pi, Wr, Wi, GR, GI, HR, HI;
  const Eigen::Index cap = static_cast<Eigen::Index>(ne);
  if (Pr.rows() != n_ || Pr.cols() != cap) Pr.resize(n_, cap), Pi.resize(n_, cap), Wr.resize(cap, n_), Wi.resize(cap, n_);
  const int moving = k;
  k = 0;
  for (std::size_t e = 0; e < ne; ++e) {
    if (g[e] == 0.0) continue;
    const double zr = z(static_cast<int>(e)).real(), zi = z(static_cast<int>(e)).imag();
    Pr.col(k) = g[e].real() * work_.b[e];
    Pi.col(k) = g[e].imag() * work_.b[e];
    Wr.row(k) = (zr * work_.c[e] + (zi * w) * work_.d[e]).transpose();
    Wi.row(k) = ((zr * w) * work_.d[e] - zi * work_.c[e]).transpose();
    ++k;
  }
  const auto pr = Pr.leftCols(moving), pi = Pi.leftCols(moving);
  const auto wr = Wr.topRows(moving), wi = Wi.topRows(moving);
  GR.noalias() = pr * wr, GI.noalias() = pi * wr, HR.noalias() = pr * wi, HI.noalias() = pi * wi;
  const double inv = 1.0 / std::max(std::fabs(scale_(iA())), 1e-300);
  int col = 0;
  for (int j = 0; j < n_; ++j) {
    const int re = j == ref_ ? iA() : col++;
    const int im = j == ref_ ? -1 : col++;
    for (int i = 0; i < n_; ++i) {
      const double s = inv / row_scale_(i);
      const cplx d = D(i, j);
      J(2 * i, re) = (d.real() + GR(i, j)) * s;
      J(2 * i + 1, re) = (d.imag() + GI(i, j)) * s;
      if (im < 0) continue;
      J(2 * i, im) = (-d.imag() - HR(i, j)) * s;
      J(2 * i + 1, im) = (d.real() - HI(i, j)) * s;
    }
  }
}

bool LimitCycle::jacobian(const VectorXd& x, MatrixXd& J) const {
  // r = D(w, p, N(|Z|)) X with Z_e = a_e.X, a_e = c_e + jw d_e. For an unknown t:
  // dr/dt = D dX/dt + (dD/dt at fixed N) X + sum_e N'_e d|Z_e|/dt b_e Z_e.
  const double w = x(iw()), p = x(ip());
  thread_local VectorXd Xr, Xi;
  thread_local VectorXcd z;
  X(x, Xr, Xi);
  matrices(p);
  if (!(p == dwork_p_)) {
    m_->dp(p, dwork_, false);
    dwork_p_ = p;
  }
  const std::size_t ne = m_->elements.size();
  model::element_inputs(work_, Xr, Xi, w, z);
  // Per-thread scratch: the Jacobian is formed at every Newton step. g_e = N'_e Z_e / |Z_e|, so
  // that a column's gain term is g_e Re(conj(Z_e) dZ_e) b_e: one real product per element.
  thread_local std::vector<cplx> N, dN, dNw, g;
  N.resize(ne), dN.resize(ne), dNw.resize(ne), g.resize(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    const double a = std::abs(z(static_cast<int>(e)));
    const auto& el = *m_->elements[e].element;
    N[e] = el.sidf(a, w);
    dN[e] = a > 0.0 ? el.sidf_dA(a, w) : 0.0;
    dNw[e] = el.sidf_dw(a, w);
    g[e] = a > 0.0 ? dN[e] * z(static_cast<int>(e)) / a : 0.0;
  }
  model::dynamic_matrix(work_, w, N, D_);
  const model::MatrixXcd& D = D_;
  J.resize(2 * n_, dim());
  dof_columns(D, z, g, w, J);
  // The frequency and parameter columns in real arithmetic (t = tr + j ti): t starts as the part
  // of dr/dt at fixed gains, then gets the gains' amplitude derivatives through dz = dZ_e/dt.
  thread_local VectorXd tr, ti;
  thread_local VectorXcd dz;
  dz.resize(static_cast<Eigen::Index>(ne));
  auto add = [&](cplx k, const VectorXd& v) { tr += k.real() * v, ti += k.imag() * v; };
  auto column = [&](int col) {
    for (std::size_t e = 0; e < ne; ++e) {
      const int ie = static_cast<int>(e);
      if (g[e] == 0.0) continue;
      add(g[e] * (z(ie).real() * dz(ie).real() + z(ie).imag() * dz(ie).imag()), work_.b[e]);  // Re(conj(Z) dZ)
    }
    put_column(J, col, tr, ti);
  };
  // Frequency: d/dw of (K - w^2 M + jw C) X is (-2w M + j C) X; dZ_e = j d_e.X.
  tr.noalias() = (-2.0 * w) * work_.M.lazyProduct(Xr);
  tr.noalias() -= work_.C.lazyProduct(Xi);
  ti.noalias() = (-2.0 * w) * work_.M.lazyProduct(Xi);
  ti.noalias() += work_.C.lazyProduct(Xr);
  for (std::size_t e = 0; e < ne; ++e) {
    const int ie = static_cast<int>(e);
    dz(ie) = cplx(-work_.d[e].dot(Xi), work_.d[e].dot(Xr));
    add(N[e] * dz(ie) + dNw[e] * z(ie), work_.b[e]);
  }
  column(iw());
  // Parameter: every affine entry.
  thread_local MatrixXd Kp;
  Kp = dwork_.K - w * w * dwork_.M;
  tr.noalias() = Kp.lazyProduct(Xr);
  tr.noalias() -= w * dwork_.C.lazyProduct(Xi);
  ti.noalias() = Kp.lazyProduct(Xi);
  ti.noalias() += w * dwork_.C.lazyProduct(Xr);
  for (std::size_t e = 0; e < ne; ++e) {
    const int ie = static_cast<int>(e);
    const VectorXd &dc = dwork_.c[e], &dd = dwork_.d[e];
    dz(ie) = cplx(dc.dot(Xr) - w * dd.dot(Xi), dc.dot(Xi) + w * dd.dot(Xr));
    add(N[e] * z(ie), dwork_.b[e]);
    add(N[e] * dz(ie), work_.b[e]);
  }
  column(ip());
  return true;
}

bool LimitCycle::rescale(const VectorXd& x, const VectorXd& current, VectorXd& next) const {
  const VectorXcd Xv = X(x);
  const double A = std::fabs(x(iA()));
  next = current;
  bool changed = false;
  // Never below the start's scales: towards A = 0 (the linear part of a locus) every unknown
  // shrinks with A, and scales following it would shrink the steps geometrically.
  auto set = [&](int i, double s) {
    s = std::max(s, scale_(i));
    if (s > 2.0 * current(i) || s < 0.5 * current(i)) changed = true;
    next(i) = s;
  };
  int k = 0;
  for (int j = 0; j < n_; ++j) {
    if (j == ref_) continue;
    const double mag = std::max(std::abs(Xv(j)), 1e-6 * A);
    set(2 * k, mag), set(2 * k + 1, mag);
    ++k;
  }
  set(iA(), A);
  return changed;
}

std::string LimitCycle::invalid(const VectorXd& x) const {
  if (!(x(iA()) > 0.0)) return "amplitude reached zero";
  if (!(x(iw()) > 0.0)) return "frequency reached zero";
  if (!(x(ip()) > 0.0)) return m_->parameter() + " reached zero";
  return {};
}

void LimitCycle::set_reference(const VectorXd& x) {
  const VectorXcd Xv = X(x);
  const double A = std::fabs(x(iA()));
  int k = 0;
  for (int j = 0; j < n_; ++j) {
    if (j == ref_) continue;
    const double mag = std::max(std::abs(Xv(j)), 1e-6 * A);
    scale_(2 * k) = scale_(2 * k + 1) = mag;
    ++k;
  }
  scale_(iw()) = std::fabs(x(iw()));
  scale_(ip()) = std::fabs(x(ip()));
  scale_(iA()) = A;
  // Equation rows in units of the linear dynamic stiffness times the DOF amplitudes.
  const model::Matrices mats = m_->at(x(ip()));
  const double w = x(iw());
  for (int i = 0; i < n_; ++i) {
    double s = 0.0;
    for (int j = 0; j < n_; ++j)
      s += (std::fabs(mats.K(i, j)) + w * std::fabs(mats.C(i, j)) + w * w * std::fabs(mats.M(i, j))) *
           std::abs(Xv(j)) / std::max(A, 1e-300);
    row_scale_(i) = s > 0.0 ? s : 1.0;
  }
}

core::Layout LimitCycle::layout() const {
  core::Layout l;
  for (int j = 0; j < n_; ++j) {
    if (j == ref_) continue;
    l.add("Re_" + m_->dofs()[static_cast<std::size_t>(j)], "");
    l.add("Im_" + m_->dofs()[static_cast<std::size_t>(j)], "");
  }
  l.add("omega", "rad/s");
  l.add(m_->parameter(), m_->parameters().has(m_->parameter()) ? m_->parameters().at(m_->parameter()).unit : "");
  l.add("amplitude", "");
  return l;
}

std::vector<std::string> LimitCycle::parameters() const {
  std::vector<std::string> names;
  for (const auto& p : m_->parameters().all())
    if (p.name != m_->parameter()) names.push_back(p.name);
  return names;
}

double LimitCycle::parameter(const std::string& name) const {
  if (name == m_->parameter()) throw Error("limit cycle: '" + name + "' is an unknown of the problem, not a fixed parameter");
  return m_->parameters().get(name);
}

void LimitCycle::set_parameter(const std::string& name, double value) {
  if (parameter(name) == value) return;
  model::Model next = m_->with(name, value);
  moved_ = std::move(next);
  m_ = &*moved_;
  work_p_ = dwork_p_ = std::numeric_limits<double>::quiet_NaN();  // cached matrices belong to the old model
}

std::vector<core::Column> LimitCycle::columns() const {
  const core::Layout l = layout();
  std::vector<core::Column> c = {
      {m_->parameter(), l[ip()].unit}, {"amplitude", m_->dof_unit(ref_)}, {"frequency_hz", "Hz"}, {"omega", "rad/s"}};
  for (int j = 0; j < n_; ++j) {
    const std::string& d = m_->dofs()[static_cast<std::size_t>(j)];
    c.push_back({"amp_" + d, m_->dof_unit(j)}), c.push_back({"phase_deg_" + d, "deg"});
  }
  return c;
}

void LimitCycle::record(const VectorXd& x, std::vector<double>& row) const {
  const VectorXcd Xv = X(x);
  row = {x(ip()), x(iA()), x(iw()) / (2.0 * std::numbers::pi), x(iw())};
  for (int j = 0; j < n_; ++j) row.push_back(std::abs(Xv(j))), row.push_back(std::arg(Xv(j)) * 180.0 / std::numbers::pi);
}

namespace {
// Eigenvalues of the quasi-linear state matrix and the index of the one closest to j*w.
struct Critical {
  std::vector<cplx> ev;
  std::size_t best = 0;
};
Critical critical(const MatrixXd& state, double w) {
  Critical c;
  c.ev = model::eigenvalues(state);
  for (std::size_t i = 1; i < c.ev.size(); ++i)
    if (std::norm(c.ev[i] - cplx(0, w)) < std::norm(c.ev[c.best] - cplx(0, w))) c.best = i;
  return c;
}
}  // namespace

// The critical eigenvalue of the pencil: the one nearest jw, found by inverse iteration from jw
// on the cycle's own mode v = [X; jw X] (at the cycle's amplitude it is exactly jw with that
// mode; a perturbation of the amplitude moves it by O(xi)). A few n x n complex solves instead of
// a QR; a rival eigenvalue nearly as close falls back to the full spectrum. Both perturbations
// take the same path, so that where they do not differ (a linear locus: a neutral family)
// neither do their margins.
cplx critical_eigenvalue(const model::Pencil& p, double w, const VectorXcd& v) {
  if (const std::optional<cplx> near = model::eigenvalue_near(p, cplx(0.0, w), v)) return *near;
  const Critical c = critical(model::state_matrix(p), w);
  return c.ev[c.best];
}

Stability table41_stability(const LimitCycle& lc, const VectorXd& x, double xi) {
  const double w = x(lc.iw());
  const model::Matrices& mats = lc.matrices(x(lc.ip()));
  const VectorXcd X = lc.X(x);
  VectorXcd v(2 * X.size());
  v << X, cplx(0.0, w) * X;
  Stability s;
  thread_local model::Pencil plus, minus;
  model::pencil(mats, w, lc.gains(mats, X * (1 + xi), w), plus);
  model::pencil(mats, w, lc.gains(mats, X * (1 - xi), w), minus);
  s.re_plus = critical_eigenvalue(plus, w, v).real();
  s.re_minus = critical_eigenvalue(minus, w, v).real();
  // The other eigenvalues move by O(xi) with the perturbation: read them off the A(1 + xi) spectrum.
  const Critical all = critical(model::state_matrix(plus), w);
  const cplx c = all.ev[all.best];
  s.eigenvalues = all.ev;
  s.other_max_re = -1e300;
  for (std::size_t i = 0; i < all.ev.size(); ++i) {
    if (i == all.best || std::abs(all.ev[i] - std::conj(c)) < 1e-9 * (1 + std::abs(c))) continue;
    s.others.push_back(all.ev[i]);
    s.other_max_re = std::max(s.other_max_re, all.ev[i].real());
  }
  const bool cycle_stable = s.re_plus < 0.0 && s.re_minus > 0.0;
  s.stable = cycle_stable && s.other_max_re < 0.0;
  s.verdict = s.stable ? "stable" : (cycle_stable ? "unstable (other mode)" : "unstable");
  return s;
}

core::Spectrum Table41::operator()(const VectorXd& x) const {
  const problems::Stability s = table41_stability(lc_, x, xi_);
  std::vector<double> margins = {s.re_plus, -s.re_minus};
  for (const cplx& e : s.others) margins.push_back(e.real());
  core::Spectrum sp = core::make_spectrum(core::Spectrum::Kind::eigenvalues, s.eigenvalues, std::move(margins));
  sp.diagnostics = {{"re_lambda_plus", s.re_plus}, {"re_lambda_minus", s.re_minus}};
  // Eigenvalues are as accurate as eps times the spectrum's size (QR and the inverse iteration's floor).
  double size = 0.0;
  for (const cplx& e : s.eigenvalues) size = std::max(size, std::abs(e));
  sp.resolution = 16.0 * std::numeric_limits<double>::epsilon() * size;
  return sp;
}

EigenStart eigen_method(const LimitCycle& lc, double A, VectorXcd X, double w, double p, double plo, double phi,
                        double tol, int max_iter) {
  EigenStart r;
  const int n = lc.model().n(), ref = lc.ref();
  auto least = [&](double pp, const std::vector<cplx>& g, double ww, Eigen::VectorXcd* vec) {
    const model::Matrices mats = lc.model().at(pp);
    Eigen::EigenSolver<MatrixXd> es(model::state_matrix(mats, ww, g), vec != nullptr);
    int best = -1;
    for (int i = 0; i < es.eigenvalues().size(); ++i) {
      if (es.eigenvalues()(i).imag() <= 0.0) continue;
      if (best < 0 || es.eigenvalues()(i).real() > es.eigenvalues()(best).real()) best = i;
    }
    if (best < 0) return cplx(std::nan(""), 0.0);
    if (vec) *vec = es.eigenvectors().col(best).head(n);
    return es.eigenvalues()(best);
  };
  X *= A / std::abs(X(ref));
  for (int it = 0; it < max_iter; ++it) {
    const std::vector<cplx> g = lc.gains(lc.model().at(p), X, w);
    // Move the parameter until the least damped pair is undamped (bisection after a bracket scan).
    double a = plo, b = phi, fa = least(a, g, w, nullptr).real(), fb = least(b, g, w, nullptr).real();
    if (!std::isfinite(fa) || !std::isfinite(fb) || (fa < 0) == (fb < 0)) {
      r.why = "no parameter in [" + fmt(plo) + ", " + fmt(phi) + "] makes the least damped mode undamped at A = " +
              fmt(A);
      return r;
    }
    // Illinois regula falsi: Re(lambda) is smooth in the parameter, so this needs a handful of
    // eigenvalue solves where bisection needs dozens.
    int side = 0;
    for (int k = 0; k < 100 && b - a > 1e-3 * tol * std::fabs(b); ++k) {
      const double c = (a * fb - b * fa) / (fb - fa), fc = least(c, g, w, nullptr).real();
      if (!std::isfinite(fc)) break;
      if ((fc < 0) == (fa < 0)) {
        a = c, fa = fc;
        if (side == -1) fb *= 0.5;
        side = -1;
      } else {
        b = c, fb = fc;
        if (side == +1) fa *= 0.5;
        side = +1;
      }
      if (fc == 0.0) a = b = c;
    }
    const double pn = 0.5 * (a + b);
    Eigen::VectorXcd v;
    const cplx lam = least(pn, g, w, &v);
    VectorXcd Xn = v * (A / std::abs(v(ref)));
    Xn *= std::conj(Xn(ref)) / std::abs(Xn(ref));
    const double change = (Xn - X).norm() / X.norm() + std::fabs(lam.imag() - w) / w + std::fabs(pn - p) / p;
    X = 0.5 * (X + Xn);  // relaxation: the DF gains depend on X
    X *= A / std::abs(X(ref));
    w = 0.5 * (w + lam.imag());
    p = pn;
    r.iterations = it + 1;
    if (change < tol) {
      r.ok = true;
      r.x = lc.pack(X, w, p);
      return r;
    }
  }
  r.why = "eigenvalue/eigenvector iteration did not settle in " + std::to_string(max_iter) + " iterations";
  r.x = lc.pack(X, w, p);
  return r;
}

}  // namespace dfcont::problems
