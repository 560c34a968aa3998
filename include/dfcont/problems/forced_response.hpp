#pragma once
// Forced sinusoidal response of the SIDF quasi-linear system (seed 6-4) as a continuation problem:
//   [-w^2 M + jw C + K] X + sum_e N_e(|Z_e|) b_e Z_e = (Bu + jw Bd) U,
//   Z_e = (c_e + jw d_e).X + (g_e + jw gd_e).U,   U_k = A_R s_k exp(-j w lag_k),
// each element's DF at the amplitude of its own input. Unknowns: Re X_j, Im X_j for every DOF,
// then the free one of (w, A_R); the other is held at a given value.
#include <string>
#include <vector>

#include "dfcont/continuation/continuation.hpp"
#include "dfcont/model/model.hpp"

namespace dfcont::problems {

using continuation::MatrixXd;
using continuation::VectorXd;
using model::cplx;
using model::VectorXcd;

enum class Sweep { frequency, amplitude };

class ForcedResponse : public continuation::Problem {
 public:
  // `shape`: complex weight of each input (unit amplitude A_R); `fixed`: the value of the
  // parameter that is not swept (A_R for a frequency sweep, w for an amplitude sweep).
  ForcedResponse(const model::Model& m, VectorXcd shape, Sweep sweep, double fixed);
  int dim() const override { return 2 * n_ + 1; }
  void residual(const VectorXd& x, VectorXd& F) const override;
  VectorXd scale() const override { return scale_; }
  std::string invalid(const VectorXd& x) const override;
  // Follows the response magnitude of each DOF (it grows by orders of magnitude at resonance).
  bool rescale(const VectorXd& x, const VectorXd& current, VectorXd& next) const override;

  int ifree() const { return 2 * n_; }
  double w(const VectorXd& x) const { return sweep_ == Sweep::frequency ? x(ifree()) : fixed_; }
  double AR(const VectorXd& x) const { return sweep_ == Sweep::amplitude ? x(ifree()) : fixed_; }
  VectorXcd X(const VectorXd& x) const;
  VectorXd pack(const VectorXcd& X, double free_value) const;
  Sweep sweep() const { return sweep_; }
  void set_fixed(double v) { fixed_ = v; }
  double fixed() const { return fixed_; }
  const model::Model& model() const { return m_; }
  const VectorXcd& shape() const { return shape_; }

  // Complex residual r(X; w, A_R), unscaled.
  VectorXcd complex_residual(const VectorXcd& X, double w, double AR) const;
  // Real Jacobian of the unscaled residual with respect to (Re X_j, Im X_j), by central differences.
  MatrixXd jacobian_X(const VectorXcd& X, double w, double AR) const;
  // Response of the small-amplitude linear model (every element's linear_gain()).
  VectorXcd linear_response(double w, double AR) const;
  void set_reference(const VectorXd& x);

 private:
  const model::Model& m_;
  int n_;
  VectorXcd shape_;
  Sweep sweep_;
  double fixed_;
  VectorXd scale_;
  double row_scale_ = 1.0;
  mutable model::Matrices work_;
};

// First-harmonic slow flow: with x = Re(X(t) e^{jwt}) and X slowly varying,
// (2jw M + C + sum_e N_e b_e d_e^T) dX/dt = -r(X). Stable when every eigenvalue of its
// linearisation has negative real part.
struct ForcedStability {
  bool stable = false;
  double max_re = 0.0;  // largest real part of the slow-flow eigenvalues
};
ForcedStability slow_flow_stability(const ForcedResponse& fr, const VectorXd& x);

// Fold curve in (w, A_R): the forced equations plus det(dr/dX) = 0 (scaled). Unknowns
// [Re X, Im X, w, A_R]: a curve of jump points; its turning point in A_R is the cusp.
class FoldCurve : public continuation::Problem {
 public:
  FoldCurve(const model::Model& m, VectorXcd shape);
  int dim() const override { return 2 * n_ + 2; }
  void residual(const VectorXd& x, VectorXd& F) const override;
  VectorXd scale() const override { return scale_; }
  std::string invalid(const VectorXd& x) const override;
  // Central differences with a step suited to the determinant row (itself from differences).
  bool jacobian(const VectorXd& x, MatrixXd& J) const override;
  int iw() const { return 2 * n_; }
  int iAR() const { return 2 * n_ + 1; }
  void set_reference(const VectorXd& x);

 private:
  mutable ForcedResponse fr_;
  int n_;
  VectorXd scale_;
  double det_scale_ = 1.0;
};

}  // namespace dfcont::problems
