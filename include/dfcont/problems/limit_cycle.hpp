#pragma once
// Limit cycles of the SIDF quasi-linear system as a continuation problem:
//   [-w^2 M + jw C(p) + K(p) + sum_e N_e(|Z_e|, w) b_e (c_e + jw d_e)^T] X = 0,
// each element's DF taken at the amplitude of its own input Z_e (seed 4-11, 4-12).
// The reference DOF carries the phase and the amplitude: X_r = A, real.
// Unknowns x = [Re X_j, Im X_j for j != r, w, p, A].
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "dfcont/core/continuation.hpp"
#include "dfcont/model/model.hpp"

namespace dfcont::problems {

using core::MatrixXd;
using core::VectorXd;
using model::cplx;
using model::VectorXcd;

class LimitCycle : public core::Problem {
 public:
  LimitCycle(const model::Model& m, int ref_dof);
  int dim() const override { return 2 * n_ + 1; }
  void residual(const VectorXd& x, VectorXd& F) const override;
  // Analytic: DF amplitude derivatives through |Z_e|, parameter derivatives of the affine entries.
  bool jacobian(const VectorXd& x, MatrixXd& J) const override;
  VectorXd scale() const override { return scale_; }
  // The DOFs' and the amplitude's scales follow the branch: along a locus the mode shape can
  // change by orders of magnitude (a truck reaching its flange while the carbody's amplitude
  // grows), and a scale left at the start's tiny value makes arclength steps tiny in every other
  // unknown. Never below the start's scales; equation rows keep their scaling from set_reference.
  bool rescale(const VectorXd& x, const VectorXd& current, VectorXd& next) const override;
  std::string invalid(const VectorXd& x) const override;
  core::Layout layout() const override;
  // Every model parameter but the continuation parameter (an unknown); moving one rebuilds the model.
  std::vector<std::string> parameters() const override;
  double parameter(const std::string& name) const override;
  void set_parameter(const std::string& name, double value) override;
  // parameter, amplitude, frequency_hz, omega, amp_/phase_deg_ of every DOF.
  std::vector<core::Column> columns() const override;
  void record(const VectorXd& x, std::vector<double>& row) const override;

  int iw() const { return 2 * (n_ - 1); }
  int ip() const { return 2 * (n_ - 1) + 1; }
  int iA() const { return 2 * (n_ - 1) + 2; }
  VectorXcd X(const VectorXd& x) const;
  // Same, split into real and imaginary parts in existing storage (residuals, Jacobians).
  void X(const VectorXd& x, VectorXd& re, VectorXd& im) const;
  VectorXd pack(const VectorXcd& X, double w, double p) const;  // A = |X_r| after rotating X_r real
  std::vector<cplx> gains(const model::Matrices& mats, const VectorXcd& X, double w) const;
  // Sets typical magnitudes from a point (used for scaling the unknowns and the equations).
  void set_reference(const VectorXd& x);
  const model::Model& model() const { return *m_; }
  // The model's matrices at p, evaluated once per parameter value (residual, Jacobian and the
  // stability verdict at one point share them; the model must not change during a trace). Its
  // input terms (Bu, Bd, lag, g, gd) are not evaluated: a limit cycle is autonomous.
  const model::Matrices& matrices(double p) const;
  int ref() const { return ref_; }

 private:
  const model::Model* m_;
  std::optional<model::Model> moved_;  // the model rebuilt at other parameter values
  int n_, ref_;
  VectorXd scale_, row_scale_;
  mutable model::Matrices work_, dwork_;  // scratch: an adapter serves one trace at a time
  mutable double work_p_ = std::numeric_limits<double>::quiet_NaN(), dwork_p_ = std::numeric_limits<double>::quiet_NaN();
  mutable model::MatrixXcd D_;
  void put_column(MatrixXd& J, int col, const VectorXd& re, const VectorXd& im) const;
  // The columns of the DOF unknowns (Re, Im X_j and the amplitude) into J.
  void dof_columns(const model::MatrixXcd& D, const VectorXcd& z, const std::vector<cplx>& g, double w, MatrixXd& J) const;
};

// Seed Table 4-1 verdict (the amplitude-perturbation rule) from perturbing the amplitude by
// +-xi (relative): the critical eigenvalue must move left for a larger and right for a smaller
// amplitude, and every other eigenvalue be stable.
struct Stability {
  bool stable = false;
  double re_plus = 0.0, re_minus = 0.0;  // real part of the critical eigenvalue at A(1 +- xi)
  double other_max_re = 0.0;             // largest real part among the other eigenvalues
  std::vector<cplx> eigenvalues;         // all, at A(1 + xi)
  std::vector<cplx> others;              // without the critical pair
  std::string verdict;                   // "stable", "unstable", "unstable (other mode)"
};
Stability table41_stability(const LimitCycle& lc, const VectorXd& x, double xi = 1e-4);

// Table 4-1 behind the core's stability interface: margins re_plus, -re_minus and the real
// parts of the other eigenvalues; diagnostics re_lambda_plus, re_lambda_minus.
class Table41 : public core::Stability {
 public:
  Table41(const LimitCycle& lc, double xi) : lc_(lc), xi_(xi) {}
  std::string name() const override { return "table 4-1"; }
  core::Spectrum operator()(const VectorXd& x) const override;

 private:
  const LimitCycle& lc_;
  double xi_;
};

// The seed's eigenvalue/eigenvector method (section 4.3) at a fixed amplitude A:
// gains from the current eigenvector, parameter moved until the least damped pair
// is undamped, eigenvector and frequency updated until consistent.
struct EigenStart {
  bool ok = false;
  VectorXd x;
  int iterations = 0;
  std::string why;
};
// `tol` bounds the relative change of (X, w, p) between iterations at convergence; a start
// point for continuation needs only a loose one, since Newton polishes it.
EigenStart eigen_method(const LimitCycle& lc, double A, VectorXcd X, double w, double p, double plo, double phi,
                        double tol = 1e-9, int max_iter = 200);

}  // namespace dfcont::problems
