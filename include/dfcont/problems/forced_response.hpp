#pragma once
// Forced sinusoidal response of the SIDF quasi-linear system (seed 6-4) as a continuation problem:
//   [-w^2 M + jw C + K] X + sum_e N_e(|Z_e|) b_e Z_e = (Bu + jw Bd) U,
//   Z_e = (c_e + jw d_e).X + (g_e + jw gd_e).U,   U_k = A_R s_k exp(-j w lag_k),
// each element's DF at the amplitude of its own input. Unknowns: Re X_j, Im X_j for every DOF,
// then the free one of (w, A_R); the other is held at a given value.
#include <string>
#include <vector>

#include "dfcont/core/continuation.hpp"
#include "dfcont/model/model.hpp"

namespace dfcont::problems {

using core::MatrixXd;
using core::VectorXd;
using model::cplx;
using model::VectorXcd;

enum class Sweep { frequency, amplitude };

class ForcedResponse : public core::Problem {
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
  core::Layout layout() const override;
  // The parameter not swept: "input_amplitude" (frequency sweep) or "omega" (amplitude sweep).
  std::vector<std::string> parameters() const override { return {fixed_name()}; }
  double parameter(const std::string& name) const override;
  void set_parameter(const std::string& name, double value) override;
  // omega, frequency_hz, input_amplitude, amplitude (of the output DOF), amp_/phase_deg_ per DOF.
  std::vector<core::Column> columns() const override;
  void record(const VectorXd& x, std::vector<double>& row) const override;
  void set_output(int dof) { out_ = dof; }

  int ifree() const { return 2 * n_; }
  double w(const VectorXd& x) const { return sweep_ == Sweep::frequency ? x(ifree()) : fixed_; }
  double AR(const VectorXd& x) const { return sweep_ == Sweep::amplitude ? x(ifree()) : fixed_; }
  VectorXcd X(const VectorXd& x) const;
  VectorXd pack(const VectorXcd& X, double free_value) const;
  Sweep sweep() const { return sweep_; }
  void set_fixed(double v) { fixed_ = v; }
  std::string fixed_name() const { return sweep_ == Sweep::frequency ? "input_amplitude" : "omega"; }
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
  int out_ = 0;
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
  std::vector<cplx> eigenvalues;
};
ForcedStability slow_flow_stability(const ForcedResponse& fr, const VectorXd& x);

// The slow flow behind the core's stability interface: its eigenvalues; diagnostic slow_flow_max_re.
class SlowFlow : public core::Stability {
 public:
  explicit SlowFlow(const ForcedResponse& fr) : fr_(fr) {}
  std::string name() const override { return "slow flow"; }
  core::Spectrum operator()(const VectorXd& x) const override;

 private:
  const ForcedResponse& fr_;
};

}  // namespace dfcont::problems
