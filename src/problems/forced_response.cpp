#include "dfcont/problems/forced_response.hpp"

#include <cmath>
#include <numbers>

#include "dfcont/error.hpp"

namespace dfcont::problems {

using model::MatrixXcd;

namespace {
// Real 2n x 2n form of a complex n x n matrix on interleaved (Re, Im) pairs.
MatrixXd real_form(const MatrixXcd& Z) {
  const int n = static_cast<int>(Z.rows());
  MatrixXd R(2 * n, 2 * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      R(2 * i, 2 * j) = Z(i, j).real();
      R(2 * i, 2 * j + 1) = -Z(i, j).imag();
      R(2 * i + 1, 2 * j) = Z(i, j).imag();
      R(2 * i + 1, 2 * j + 1) = Z(i, j).real();
    }
  return R;
}
}  // namespace

ForcedResponse::ForcedResponse(const model::Model& m, VectorXcd shape, Sweep sweep, double fixed)
    : m_(m), n_(m.n()), shape_(std::move(shape)), sweep_(sweep), fixed_(fixed) {
  if (shape_.size() != m.ni())
    throw Error("forced response: model '" + m.name() + "' has " + std::to_string(m.ni()) + " inputs, " +
                std::to_string(shape_.size()) + " input weights given");
  if (m.ni() == 0) throw Error("forced response: model '" + m.name() + "' has no inputs");
  scale_ = VectorXd::Ones(dim());
}

VectorXcd ForcedResponse::X(const VectorXd& x) const {
  VectorXcd X(n_);
  for (int j = 0; j < n_; ++j) X(j) = cplx(x(2 * j), x(2 * j + 1));
  return X;
}

VectorXd ForcedResponse::pack(const VectorXcd& X, double free_value) const {
  VectorXd x(dim());
  for (int j = 0; j < n_; ++j) x(2 * j) = X(j).real(), x(2 * j + 1) = X(j).imag();
  x(ifree()) = free_value;
  return x;
}

VectorXcd ForcedResponse::complex_residual(const VectorXcd& Xv, double w, double AR) const {
  m_.at(m_.parameter_value(), work_);
  const cplx jw(0.0, w);
  VectorXcd U(m_.ni());
  for (int k = 0; k < m_.ni(); ++k) U(k) = AR * shape_(k) * std::exp(-jw * work_.lag(k));
  VectorXcd r = ((-w * w) * work_.M + work_.K).cast<cplx>() * Xv + jw * (work_.C.cast<cplx>() * Xv) -
                (work_.Bu.cast<cplx>() * U + jw * (work_.Bd.cast<cplx>() * U));
  for (std::size_t e = 0; e < m_.elements.size(); ++e) {
    const cplx z = work_.c[e].cast<cplx>().dot(Xv) + jw * work_.d[e].cast<cplx>().dot(Xv) +
                   work_.g[e].cast<cplx>().dot(U) + jw * work_.gd[e].cast<cplx>().dot(U);
    r += m_.elements[e].element->sidf(std::abs(z), w) * z * work_.b[e].cast<cplx>();
  }
  return r;
}

void ForcedResponse::residual(const VectorXd& x, VectorXd& F) const {
  const VectorXcd r = complex_residual(X(x), w(x), AR(x));
  F.resize(2 * n_);
  for (int i = 0; i < n_; ++i) F(2 * i) = r(i).real() / row_scale_, F(2 * i + 1) = r(i).imag() / row_scale_;
}

MatrixXd ForcedResponse::jacobian_X(const VectorXcd& Xv, double w, double AR) const {
  MatrixXd J(2 * n_, 2 * n_);
  const double s = std::max(Xv.norm(), 1e-300);
  for (int j = 0; j < n_; ++j)
    for (const cplx unit : {cplx(1.0), cplx(0.0, 1.0)}) {
      const double h = 1e-6 * s;
      VectorXcd Xp = Xv, Xm = Xv;
      Xp(j) += h * unit;
      Xm(j) -= h * unit;
      const VectorXcd d = (complex_residual(Xp, w, AR) - complex_residual(Xm, w, AR)) / (2.0 * h);
      const int col = 2 * j + (unit.imag() != 0.0 ? 1 : 0);
      for (int i = 0; i < n_; ++i) J(2 * i, col) = d(i).real(), J(2 * i + 1, col) = d(i).imag();
    }
  return J;
}

VectorXcd ForcedResponse::linear_response(double w, double AR) const {
  const model::Matrices mats = m_.at(m_.parameter_value());
  const cplx jw(0.0, w);
  VectorXcd U(m_.ni());
  for (int k = 0; k < m_.ni(); ++k) U(k) = AR * shape_(k) * std::exp(-jw * mats.lag(k));
  const auto g = model::linear_gains(m_);
  MatrixXcd D = model::dynamic_matrix(mats, w, g);
  VectorXcd rhs = mats.Bu.cast<cplx>() * U + jw * (mats.Bd.cast<cplx>() * U);
  for (std::size_t e = 0; e < g.size(); ++e)
    rhs -= g[e] * (mats.g[e].cast<cplx>().dot(U) + jw * mats.gd[e].cast<cplx>().dot(U)) * mats.b[e].cast<cplx>();
  return D.partialPivLu().solve(rhs);
}

bool ForcedResponse::rescale(const VectorXd& x, const VectorXd& current, VectorXd& next) const {
  const VectorXcd Xv = X(x);
  const double mag = std::max(Xv.cwiseAbs().maxCoeff(), 1e-300);
  next = current;
  bool changed = false;
  for (int j = 0; j < n_; ++j) {
    const double s = std::max(std::abs(Xv(j)), 1e-6 * mag);
    if (s > 2.0 * current(2 * j) || s < 0.5 * current(2 * j)) changed = true;
    next(2 * j) = next(2 * j + 1) = s;
  }
  return changed;
}

std::string ForcedResponse::invalid(const VectorXd& x) const {
  if (!(w(x) > 0.0)) return "frequency reached zero";
  if (!(AR(x) > 0.0)) return "input amplitude reached zero";
  // An element whose DF grows without bound at zero amplitude (Coulomb friction) cannot be
  // followed to zero input: the physical motion there is stick, which a single sinusoid misses.
  const VectorXcd Xv = X(x);
  const double ww = w(x), mag = Xv.cwiseAbs().maxCoeff();
  m_.at(m_.parameter_value(), work_);
  VectorXcd U(m_.ni());
  for (int k = 0; k < m_.ni(); ++k) U(k) = AR(x) * shape_(k) * std::exp(cplx(0.0, -ww) * work_.lag(k));
  for (std::size_t e = 0; e < m_.elements.size(); ++e) {
    const cplx z = work_.c[e].cast<cplx>().dot(Xv) + cplx(0.0, ww) * work_.d[e].cast<cplx>().dot(Xv) +
                   work_.g[e].cast<cplx>().dot(U) + cplx(0.0, ww) * work_.gd[e].cast<cplx>().dot(U);
    const auto& el = *m_.elements[e].element;
    const double tiny = 1e-7 * std::max(mag, AR(x));
    if (std::abs(z) < tiny && std::abs(el.sidf(1e-3 * tiny, ww)) > 100.0 * std::abs(el.sidf(tiny, ww)) + 1e-300)
      return "the input amplitude of " + el.label() + " vanishes and its DF is singular there (stick of a friction element)";
  }
  return {};
}

void ForcedResponse::set_reference(const VectorXd& x) {
  const VectorXcd Xv = X(x);
  const double mag = std::max(Xv.cwiseAbs().maxCoeff(), 1e-300);
  for (int j = 0; j < n_; ++j) scale_(2 * j) = scale_(2 * j + 1) = std::max(std::abs(Xv(j)), 1e-6 * mag);
  scale_(ifree()) = std::fabs(x(ifree()));
  // Equations in units of the forcing: |(Bu + jw Bd) U| plus the linear restoring force.
  const model::Matrices mats = m_.at(m_.parameter_value());
  const double ww = w(x);
  const double f = (mats.Bu.cwiseAbs() + ww * mats.Bd.cwiseAbs()).sum() * AR(x) * shape_.cwiseAbs().maxCoeff();
  const double k = (mats.K.cwiseAbs() + ww * mats.C.cwiseAbs() + ww * ww * mats.M.cwiseAbs()).maxCoeff() * mag;
  row_scale_ = std::max({f, k, 1e-300});
}

ForcedStability slow_flow_stability(const ForcedResponse& fr, const VectorXd& x) {
  const double w = fr.w(x), AR = fr.AR(x);
  const VectorXcd Xv = fr.X(x);
  const model::Model& m = fr.model();
  const model::Matrices mats = m.at(m.parameter_value());
  MatrixXcd T = cplx(0.0, 2.0 * w) * mats.M.cast<cplx>() + mats.C.cast<cplx>();
  // Rate-input elements add their gain on dX/dt.
  for (std::size_t e = 0; e < m.elements.size(); ++e) {
    if (mats.d[e].isZero()) continue;
    const cplx z = mats.c[e].cast<cplx>().dot(Xv) + cplx(0.0, w) * mats.d[e].cast<cplx>().dot(Xv);
    T += m.elements[e].element->sidf(std::abs(z), w) * mats.b[e].cast<cplx>() * mats.d[e].cast<cplx>().transpose();
  }
  const MatrixXd A = -real_form(T).partialPivLu().solve(fr.jacobian_X(Xv, w, AR));
  const auto ev = model::eigenvalues(A);
  ForcedStability s;
  s.eigenvalues = ev;
  s.max_re = ev.front().real();
  s.stable = s.max_re < 0.0;
  return s;
}

core::Spectrum SlowFlow::operator()(const VectorXd& x) const {
  const ForcedStability f = slow_flow_stability(fr_, x);
  core::Spectrum sp = core::eigenvalue_spectrum(f.eigenvalues);
  sp.diagnostics = {{"slow_flow_max_re", f.max_re}};
  return sp;
}

core::Layout ForcedResponse::layout() const {
  core::Layout l;
  for (const auto& d : m_.dofs()) l.add("Re_" + d, ""), l.add("Im_" + d, "");
  l.add(sweep_ == Sweep::frequency ? "omega" : "input_amplitude", sweep_ == Sweep::frequency ? "rad/s" : "");
  return l;
}

double ForcedResponse::parameter(const std::string& name) const {
  if (name != fixed_name()) throw Error("forced response: no fixed parameter '" + name + "' (it has " + fixed_name() + ")");
  return fixed_;
}

void ForcedResponse::set_parameter(const std::string& name, double value) {
  parameter(name);
  fixed_ = value;
}

std::vector<core::Column> ForcedResponse::columns() const {
  std::vector<core::Column> c = {
      {"omega", "rad/s"}, {"frequency_hz", "Hz"}, {"input_amplitude", m_.input_unit()}, {"amplitude", m_.dof_unit(out_)}};
  for (int j = 0; j < n_; ++j) {
    const std::string& d = m_.dofs()[static_cast<std::size_t>(j)];
    c.push_back({"amp_" + d, m_.dof_unit(j)}), c.push_back({"phase_deg_" + d, "deg"});
  }
  return c;
}

void ForcedResponse::record(const VectorXd& x, std::vector<double>& row) const {
  const VectorXcd Xv = X(x);
  row = {w(x), w(x) / (2.0 * std::numbers::pi), AR(x), std::abs(Xv(out_))};
  for (int j = 0; j < n_; ++j) row.push_back(std::abs(Xv(j))), row.push_back(std::arg(Xv(j)) * 180.0 / std::numbers::pi);
}

}  // namespace dfcont::problems
