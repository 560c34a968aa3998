#include "dfcont/model/model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <boost/math/tools/toms748_solve.hpp>

#include "dfcont/error.hpp"

namespace dfcont::model {

Model::Model(std::string name, std::vector<std::string> dofs, std::string parameter, std::string units)
    : name_(std::move(name)), units_(std::move(units)), parameter_(std::move(parameter)), dofs_(std::move(dofs)) {
  const std::size_t n = dofs_.size();
  M.assign(n, AffineVector(n));
  C.assign(n, AffineVector(n));
  K.assign(n, AffineVector(n));
  Bu.assign(n, AffineVector());
  Bd.assign(n, AffineVector());
  dof_units.assign(n, "");
}

namespace {
double value(const Affine& a, double p, bool derivative) { return derivative ? a.dp(p) : a.at(p); }
void eval(const AffineMatrix& a, double p, MatrixXd& m, bool derivative) {
  const int n = static_cast<int>(a.size());
  m.resize(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) m(i, j) = value(a[i][j], p, derivative);
}
void eval(const AffineVector& a, double p, VectorXd& v, bool derivative) {
  v.resize(static_cast<int>(a.size()));
  for (int i = 0; i < v.size(); ++i) v(i) = value(a[i], p, derivative);
}
void eval_rect(const AffineMatrix& a, int rows, int cols, double p, MatrixXd& m, bool derivative) {
  m.resize(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) m(i, j) = value(a[i][j], p, derivative);
}
void eval_or_zero(const AffineVector& a, int size, double p, VectorXd& v, bool derivative) {
  if (a.empty()) v.setZero(size);
  else eval(a, p, v, derivative);
}
void eval_inputs(const Model& model, double p, Matrices& m, bool derivative) {
  const int n = model.n(), ni = model.ni();
  eval_rect(model.Bu, n, ni, p, m.Bu, derivative);
  eval_rect(model.Bd, n, ni, p, m.Bd, derivative);
  eval_or_zero(model.lag, ni, p, m.lag, derivative);
  m.g.resize(model.elements.size());
  m.gd.resize(model.elements.size());
  for (std::size_t e = 0; e < model.elements.size(); ++e) {
    eval_or_zero(model.elements[e].g, ni, p, m.g[e], derivative);
    eval_or_zero(model.elements[e].gd, ni, p, m.gd[e], derivative);
  }
}
void eval_all(const Model& model, double p, Matrices& m, bool derivative, bool with_inputs) {
  if (with_inputs) eval_inputs(model, p, m, derivative);
  eval(model.M, p, m.M, derivative);
  eval(model.C, p, m.C, derivative);
  eval(model.K, p, m.K, derivative);
  const std::size_t ne = model.elements.size();
  m.c.resize(ne);
  m.d.resize(ne);
  m.b.resize(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    eval(model.elements[e].c, p, m.c[e], derivative);
    eval(model.elements[e].d, p, m.d[e], derivative);
    eval(model.elements[e].b, p, m.b[e], derivative);
  }
}
}  // namespace

void Model::set_inputs(std::vector<std::string> names) {
  inputs = std::move(names);
  Bu.assign(dofs_.size(), AffineVector(inputs.size()));
  Bd.assign(dofs_.size(), AffineVector(inputs.size()));
  lag.assign(inputs.size(), Affine());
  input_units.assign(inputs.size(), "");
}

std::string Model::input_unit() const {
  if (input_units.empty()) return "";
  for (const auto& u : input_units)
    if (u != input_units.front()) return "";
  return input_units.front();
}

void Model::validate() const {
  const std::size_t n = dofs_.size(), ni = inputs.size();
  if (n == 0) throw Error("model '" + name_ + "': no degrees of freedom");
  if (dof_units.size() != n || input_units.size() != ni)
    throw Error("model '" + name_ + "': units for " + std::to_string(dof_units.size()) + " DOFs and " +
                std::to_string(input_units.size()) + " inputs, but it has " + std::to_string(n) + " and " +
                std::to_string(ni));
  for (const auto& e : elements) {
    if (e.c.size() != n || e.d.size() != n || e.b.size() != n)
      throw Error("model '" + name_ + "': " + e.element->label() + " has input/output vectors of the wrong size");
    if ((!e.g.empty() && e.g.size() != ni) || (!e.gd.empty() && e.gd.size() != ni))
      throw Error("model '" + name_ + "': " + e.element->label() + " has " + std::to_string(e.g.size()) +
                  " input weights for " + std::to_string(ni) + " inputs");
  }
  bool sized = Bu.size() == n && Bd.size() == n && lag.size() == ni;
  for (std::size_t i = 0; sized && i < n; ++i) sized = Bu[i].size() == ni && Bd[i].size() == ni;
  if (!sized)
    throw Error("model '" + name_ + "': input matrices do not match its " + std::to_string(ni) + " inputs");
  const Matrices m = at(p0_);
  auto finite = [&](const MatrixXd& a, const char* what) {
    for (int i = 0; i < a.rows(); ++i)
      for (int j = 0; j < a.cols(); ++j)
        if (!std::isfinite(a(i, j)))
          throw Error("model '" + name_ + "': " + what + "(" + std::to_string(i + 1) + "," + std::to_string(j + 1) +
                      ") = " + fmt(a(i, j)) + " is not finite at " + parameter_ + " = " + fmt(p0_));
  };
  finite(m.M, "M");
  finite(m.C, "C");
  finite(m.K, "K");
  for (int i = 0; i < m.M.rows(); ++i)
    if (!(m.M(i, i) > 0.0))
      throw Error("model '" + name_ + "': mass M(" + std::to_string(i + 1) + "," + std::to_string(i + 1) + ") = " +
                  fmt(m.M(i, i)) + " for '" + dofs_[static_cast<std::size_t>(i)] + "' must be > 0");
  if ((m.M - m.M.transpose()).norm() > 1e-12 * m.M.norm())
    throw Error("model '" + name_ + "': mass matrix is not symmetric");
  Eigen::LLT<MatrixXd> llt(m.M);
  if (llt.info() != Eigen::Success) throw Error("model '" + name_ + "': mass matrix is not positive definite");
}

void Model::set_parameter_value(double p) {
  p0_ = p;
  if (params_.has(parameter_)) params_.set(parameter_, p);
}

void Model::set_source(core::ParameterSet params, std::shared_ptr<const Builder> builder) {
  params_ = std::move(params);
  builder_ = std::move(builder);
  if (params_.has(parameter_)) p0_ = params_.get(parameter_);
}

Model Model::with(const std::string& name, double value) const {
  if (name == parameter_) {
    Model m = *this;
    m.set_parameter_value(value);
    return m;
  }
  if (!params_.has(name))
    throw Error("model '" + name_ + "' has no parameter '" + name + "' (parameters: " + params_.names() + ")");
  if (!builder_) throw Error("model '" + name_ + "' cannot be rebuilt at another value of '" + name + "'");
  core::ParameterSet p = params_;
  p.set(name, value);
  p.set(parameter_, p0_);
  Model m = (*builder_)(p);
  m.set_source(std::move(p), builder_);
  m.set_parameter_value(p0_);
  m.validate();
  return m;
}

Matrices Model::at(double p) const {
  Matrices m;
  at(p, m);
  return m;
}

void Model::at(double p, Matrices& m, bool with_inputs) const { eval_all(*this, p, m, false, with_inputs); }

void Model::dp(double p, Matrices& m, bool with_inputs) const { eval_all(*this, p, m, true, with_inputs); }

VectorXcd element_inputs(const Matrices& m, const VectorXcd& X, double w) {
  VectorXcd z;
  element_inputs(m, X.real(), X.imag(), w, z);
  return z;
}

void element_inputs(const Matrices& m, const VectorXd& Xr, const VectorXd& Xi, double w, VectorXcd& z) {
  // Z_e = c.X + jw d.X in real arithmetic.
  z.resize(static_cast<int>(m.c.size()));
  for (std::size_t e = 0; e < m.c.size(); ++e)
    z(static_cast<int>(e)) = cplx(m.c[e].dot(Xr) - w * m.d[e].dot(Xi), m.c[e].dot(Xi) + w * m.d[e].dot(Xr));
}

MatrixXcd dynamic_matrix(const Matrices& m, double w, const std::vector<cplx>& gains) {
  MatrixXcd D;
  dynamic_matrix(m, w, gains, D);
  return D;
}

void dynamic_matrix(const Matrices& m, double w, const std::vector<cplx>& gains, MatrixXcd& D) {
  const Eigen::Index n = m.M.rows();
  D.resize(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) D(i, j) = cplx(m.K(i, j) - w * w * m.M(i, j), w * m.C(i, j));
  for (std::size_t e = 0; e < gains.size(); ++e)
    for (Eigen::Index j = 0; j < n; ++j) {
      const cplx a = gains[e] * cplx(m.c[e](j), w * m.d[e](j));
      if (a == 0.0) continue;
      for (Eigen::Index i = 0; i < n; ++i) D(i, j) += a * m.b[e](i);
    }
}

void pencil(const Matrices& m, double w, const std::vector<cplx>& gains, Pencil& out) {
  // Element output N_p z + (N_q/w) z', z = c.q + d.q', enters as mass, damping and stiffness.
  const int n = static_cast<int>(m.M.rows());
  out.M = m.M;
  out.C = m.C;
  out.K = m.K;
  // Rank-one updates only where they add something: most elements have no velocity input
  // (d = 0), and friction at zero force has no gain.
  for (std::size_t e = 0; e < gains.size(); ++e) {
    const double np = gains[e].real(), nqw = w > 0.0 ? gains[e].imag() / w : 0.0;
    const bool has_d = !m.d[e].isZero();
    if (nqw != 0.0) {
      if (has_d) out.M.noalias() += (nqw * m.b[e]) * m.d[e].transpose();
      out.C.noalias() += (nqw * m.b[e]) * m.c[e].transpose();
    }
    if (np != 0.0) {
      if (has_d) out.C.noalias() += (np * m.b[e]) * m.d[e].transpose();
      out.K.noalias() += (np * m.b[e]) * m.c[e].transpose();
    }
  }
  // [K C] in one block, so that one solve gives both halves of the last block row.
  thread_local MatrixXd KC;
  KC.resize(n, 2 * n);
  KC.leftCols(n) = out.K;
  KC.rightCols(n) = out.C;
  thread_local Eigen::PartialPivLU<MatrixXd> lu;
  lu.compute(out.M);
  out.S.noalias() = lu.solve(KC);
  out.S = -out.S;
}

MatrixXd state_matrix(const Pencil& p) {
  const Eigen::Index n = p.M.rows();
  MatrixXd A(2 * n, 2 * n);
  A.topLeftCorner(n, n).setZero();
  A.topRightCorner(n, n).setIdentity();
  A.bottomRows(n) = p.S;
  return A;
}

MatrixXd state_matrix(const Matrices& m, double w, const std::vector<cplx>& gains) {
  thread_local Pencil p;
  pencil(m, w, gains, p);
  return state_matrix(p);
}

std::vector<cplx> linear_gains(const Model& model) {
  std::vector<cplx> g;
  for (const auto& e : model.elements) g.emplace_back(e.element->linear_gain(), 0.0);
  return g;
}

std::vector<cplx> eigenvalues(const MatrixXd& A) {
  // One solver per thread keeps its workspace between calls (stability verdicts call this at
  // every branch point).
  thread_local Eigen::EigenSolver<MatrixXd> es;
  es.compute(A, false);
  if (es.info() != Eigen::Success) throw Error("eigenvalues: the QR iteration did not converge");
  std::vector<cplx> v(es.eigenvalues().data(), es.eigenvalues().data() + es.eigenvalues().size());
  std::sort(v.begin(), v.end(), [](cplx a, cplx b) { return a.real() != b.real() ? a.real() > b.real() : a.imag() > b.imag(); });
  return v;
}

namespace {
// Inverse iteration from `start` with `solve(v, w)`: w = (A - shift)^-1 v. v^H w -> 1 / (lambda -
// shift), each step dividing the error by |lambda' - shift| / |lambda - shift| (lambda' the next
// nearest eigenvalue). `floor` is QR's own accuracy, eps ||A||: below it the estimates only jitter.
template <class Solve>
std::optional<cplx> inverse_iteration(Solve&& solve, cplx shift, const VectorXcd& start, Eigen::Index n, double floor) {
  thread_local VectorXcd v, w;
  v = start;
  v /= v.norm();
  if (!(v.allFinite() && v.size() == n)) return std::nullopt;
  cplx lam(std::nan(""), 0.0);
  double prev_change = 0.0;
  for (int it = 0; it < 12; ++it) {
    solve(v, w);
    const cplx mu = v.dot(w);
    if (!w.allFinite() || mu == 0.0) return std::nullopt;
    const cplx next = shift + 1.0 / mu;
    // |.| as sqrt(norm): hypot's care for overflow is not needed for a stopping test.
    const double change = std::sqrt(std::norm(next - lam));
    lam = next;
    v = w / w.norm();
    if (it > 0 && change <= 1e-14 * std::sqrt(std::norm(lam)) + floor) return lam;
    if (it > 1 && change > 1e-2 * prev_change) return std::nullopt;  // slow: a rival eigenvalue
    prev_change = change;
  }
  return std::nullopt;
}
}  // namespace

std::optional<cplx> eigenvalue_near(const Pencil& p, cplx shift, const VectorXcd& start) {
  // (A - s)[x; y] = [r1; r2] with A = [0 I; -M^-1 K  -M^-1 C]: y = r1 + s x and
  // (K + s C + s^2 M) x = -M r2 - (C + s M) r1. Scratch per thread: this runs twice per point.
  const Eigen::Index n = p.M.rows();
  thread_local Eigen::PartialPivLU<MatrixXcd> lu;
  thread_local MatrixXcd Q;
  thread_local VectorXd ur, ui, vr, vi;
  thread_local VectorXcd rhs;
  Q.resize(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) Q(i, j) = p.K(i, j) + shift * (p.C(i, j) + shift * p.M(i, j));
  lu.compute(Q);
  thread_local VectorXcd t, x;
  auto solve = [&](const VectorXcd& v, VectorXcd& out) {
    const auto r1 = v.head(n), r2 = v.tail(n);
    // -(M (r2 + s r1) + C r1) in real arithmetic.
    t = r2 + shift * r1;
    ur = t.real(), ui = t.imag(), vr = r1.real(), vi = r1.imag();
    rhs.resize(n);
    rhs.real().noalias() = -p.M.lazyProduct(ur);
    rhs.real().noalias() -= p.C.lazyProduct(vr);
    rhs.imag().noalias() = -p.M.lazyProduct(ui);
    rhs.imag().noalias() -= p.C.lazyProduct(vi);
    x = lu.solve(rhs);
    out.resize(2 * n);
    out.head(n) = x;
    out.tail(n) = r1 + shift * x;
  };
  // The state matrix's rows: n of one identity entry, n of S.
  const double norm = std::max(1.0, p.S.cwiseAbs().rowwise().sum().maxCoeff());
  return inverse_iteration(solve, shift, start, 2 * n, 16.0 * std::numeric_limits<double>::epsilon() * norm);
}

HopfPoint linear_hopf(const Model& model, double lo, double hi, int scan) {
  const auto gains = linear_gains(model);
  auto least = [&](double p) { return eigenvalues(state_matrix(model.at(p), 0.0, gains)).front(); };
  double prev_p = lo, prev_re = least(lo).real();
  for (int i = 1; i <= scan; ++i) {
    const double p = lo + (hi - lo) * i / scan;
    const double re = least(p).real();
    if ((prev_re < 0.0) != (re < 0.0)) {
      // TOMS 748 (Boost.Math): Re(lambda) is smooth in the parameter, so a dozen eigenvalue
      // problems bracket the crossing to 1e-13 where bisection took about forty.
      std::uintmax_t iters = 200;
      const auto [a, b] = boost::math::tools::toms748_solve(
          [&](double q) { return least(q).real(); }, prev_p, p, prev_re, re,
          [](double x, double y) { return std::fabs(y - x) <= 1e-13 * std::fabs(y); }, iters);
      const double pc = 0.5 * (a + b);
      return {true, pc, std::fabs(least(pc).imag()), ""};
    }
    prev_p = p;
    prev_re = re;
  }
  return {false, 0.0, 0.0,
          "the linear model has no eigenvalue crossing the imaginary axis for " + model.parameter() + " in [" +
              fmt(lo) + ", " + fmt(hi) + "]"};
}

}  // namespace dfcont::model
