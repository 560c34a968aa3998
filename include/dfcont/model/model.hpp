#pragma once
// One model, two faces:  M q'' + C(p) q' + K(p) q + sum_e b_e f_e(z_e) = Bu u + Bd u',
// z_e = c_e.q + d_e.q' + g_e.u + gd_e.u', with inputs u_k(t) = u_k0(t - lag_k(p)) (track
// alignment at each axle: lag = L_k / V). Entries are affine in p and 1/p, p being the model's
// continuation parameter (speed V for a vehicle). From this one definition come
// the quasi-linear DF matrices (limit cycles, forced and random response) and the
// exact nonlinear ODE (time integration).
#include <Eigen/Dense>
#include <complex>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dfcont/core/parameters.hpp"
#include "dfcont/elements/element.hpp"

namespace dfcont::model {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXcd;
using Eigen::VectorXd;
using cplx = std::complex<double>;

// c0 + cp p + cinv / p.
struct Affine {
  double c0 = 0.0, cp = 0.0, cinv = 0.0;
  Affine() = default;
  Affine(double v) : c0(v) {}
  Affine(double a, double b, double c) : c0(a), cp(b), cinv(c) {}
  double at(double p) const { return c0 + cp * p + (cinv != 0.0 ? cinv / p : 0.0); }
  double dp(double p) const { return cp - (cinv != 0.0 ? cinv / (p * p) : 0.0); }
  bool is_zero() const { return c0 == 0.0 && cp == 0.0 && cinv == 0.0; }
};

using AffineMatrix = std::vector<std::vector<Affine>>;
using AffineVector = std::vector<Affine>;

struct ElementTerm {
  elements::ElementPtr element;
  AffineVector c, d;  // input z = c.q + d.q'
  AffineVector b;     // where the output force enters the equations
  AffineVector g, gd;  // input part of z: g.u + gd.u' (empty: none)
};

// Matrices of the model at one parameter value.
struct Matrices {
  MatrixXd M, C, K;
  std::vector<VectorXd> c, d, b;  // per element
  MatrixXd Bu, Bd;                // n x inputs
  VectorXd lag;                   // per input
  std::vector<VectorXd> g, gd;    // per element, size inputs
};

class Model;
// Builds a model from its named parameters (a built-in model's or, later, a case's own
// definition); the same builder gives the model at any other parameter values.
using Builder = std::function<Model(const core::ParameterSet&)>;

class Model {
 public:
  Model(std::string name, std::vector<std::string> dofs, std::string parameter, std::string units);
  const std::string& name() const { return name_; }
  const std::vector<std::string>& dofs() const { return dofs_; }
  int n() const { return static_cast<int>(dofs_.size()); }
  const std::string& parameter() const { return parameter_; }
  const std::string& units() const { return units_; }
  double parameter_value() const { return p0_; }
  void set_parameter_value(double p);
  // Named parameters the model was built from (its continuation parameter among them).
  const core::ParameterSet& parameters() const { return params_; }
  void set_source(core::ParameterSet params, std::shared_ptr<const Builder> builder);
  // The model at another value of one named parameter: the continuation parameter just moves;
  // any other is rebuilt from the builder (an error names the parameter when it cannot be).
  Model with(const std::string& name, double value) const;

  AffineMatrix M, C, K;
  std::vector<ElementTerm> elements;
  std::vector<std::string> data_files;  // resolved paths of the tables the model reads (provenance)
  // Inputs: names; Bu, Bd are n x inputs; lag has one entry per input.
  std::vector<std::string> inputs;
  // Units of each DOF and input ("ft", "rad"; "" when the case does not say): column headers
  // and plot axes carry them.
  std::vector<std::string> dof_units, input_units;
  AffineMatrix Bu, Bd;
  AffineVector lag;
  void set_inputs(std::vector<std::string> names);
  int ni() const { return static_cast<int>(inputs.size()); }
  const std::string& dof_unit(int j) const { return dof_units[static_cast<std::size_t>(j)]; }
  // The unit shared by the inputs ("" when they have none or differ).
  std::string input_unit() const;

  // Checks sizes, finiteness and a symmetric positive-definite mass matrix.
  void validate() const;
  Matrices at(double p) const;
  // Same, into existing storage (no allocation once sized): for residuals in hot loops.
  // `with_inputs` false leaves the input terms (Bu, Bd, lag, g, gd) as they were: an autonomous
  // problem (a limit cycle) never reads them.
  void at(double p, Matrices& out, bool with_inputs = true) const;
  // Derivatives of every entry with respect to the parameter (analytic Jacobians).
  void dp(double p, Matrices& out, bool with_inputs = true) const;

 private:
  std::string name_, units_, parameter_;
  std::vector<std::string> dofs_;
  double p0_ = 0.0;
  core::ParameterSet params_;
  std::shared_ptr<const Builder> builder_;
};

// Complex amplitude of each element input for q = Re(X e^{jwt}).
VectorXcd element_inputs(const Matrices& m, const VectorXcd& X, double w);
// Same from X = Xr + j Xi, into existing storage (hot loops).
void element_inputs(const Matrices& m, const VectorXd& Xr, const VectorXd& Xi, double w, VectorXcd& z);

// Dynamic stiffness -w^2 M + jw C + K + sum_e N_e b_e (c_e + jw d_e)^T.
MatrixXcd dynamic_matrix(const Matrices& m, double w, const std::vector<cplx>& gains);
// Same, into existing storage (hot loops).
void dynamic_matrix(const Matrices& m, double w, const std::vector<cplx>& gains, MatrixXcd& D);

// The quasi-linear system with frozen gains N_e at frequency w as a second-order pencil
// M q'' + C q' + K q = 0 (an element's N_q/w acts as damping on its input).
struct Pencil {
  MatrixXd M, C, K;
  MatrixXd S;  // -M^-1 [K C]: the state matrix's last n rows
};
void pencil(const Matrices& m, double w, const std::vector<cplx>& gains, Pencil& out);
// Its first-order state matrix [0 I; -M^-1 K  -M^-1 C].
MatrixXd state_matrix(const Pencil& p);
MatrixXd state_matrix(const Matrices& m, double w, const std::vector<cplx>& gains);

// Gains of the small-amplitude linear model (each element's linear_gain()).
std::vector<cplx> linear_gains(const Model& model);

// Eigenvalues of a state matrix, sorted by decreasing real part.
std::vector<cplx> eigenvalues(const MatrixXd& A);

// The eigenvalue of the pencil's state matrix A nearest the shift, by inverse iteration from
// `start` (a guess of its eigenvector, a state vector [q; q']): a few complex solves instead of
// a full QR when a good shift is known (an eigenvalue moved by a small perturbation). Each solve
// with A - shift reduces to one with the n x n K + shift C + shift^2 M, A never formed. Empty
// when the iteration does not converge fast, i.e. when another eigenvalue lies nearly as close
// to the shift: the caller must then solve.
std::optional<cplx> eigenvalue_near(const Pencil& p, cplx shift, const VectorXcd& start);

// Linear critical parameter: where the least damped eigenvalue of the linear model
// crosses the imaginary axis, by bisection in [lo, hi] after a scan of `scan` points.
struct HopfPoint {
  bool found = false;
  double p = 0.0, w = 0.0;
  std::string why;  // when not found
};
HopfPoint linear_hopf(const Model& model, double lo, double hi, int scan = 64);

}  // namespace dfcont::model
