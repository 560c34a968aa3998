#pragma once
// Periodic orbits of a hybrid ODE as a boundary-value problem, solved by (multiple) shooting
// and continued by the core like any other problem. With M segments of duration T/M starting
// at t_m = m T/M, unknowns x = [y_0 (autonomous: without the section component), y_1 .. y_{M-1},
// T (autonomous only), p] and equations
//   phi(t_m + T/M; t_m, y_m, p) - y_{(m+1) mod M} = 0,   m = 0 .. M-1,
// each row scaled by its state's typical size. Autonomous orbits are pinned by a Poincare
// section (state `section` held at `section_value`); forced ones have the forcing period
// (2 pi / p when continued in the frequency). The Jacobian comes from the flow's derivatives.
#include <algorithm>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "dfcont/core/continuation.hpp"
#include "dfcont/simulation/flow.hpp"

namespace dfcont::problems {

using core::MatrixXd;
using core::VectorXd;

struct ShootingSetup {
  bool autonomous = true;
  int section = 0;             // state index on the section (autonomous)
  double section_value = 0.0;  // its value there
  int segments = 1;
  double period = 0.0;                 // forced: the fixed forcing period ...
  bool period_from_parameter = false;  // ... or 2 pi / p (continued in the forcing frequency)
  simulation::FlowOptions flow;
  std::vector<std::string> states;   // a name per state (layout, messages)
  std::vector<std::string> state_units;  // a unit per state ("" or missing: none given)
  int recorded = 0;                  // the first `recorded` states get amplitude columns (DOFs)
  bool sample_sensitivity_runs = false;  // record() reads the samples of a point's sensitivity run
  std::string parameter = "p", parameter_unit, time_unit = "s";
};

class PeriodicOrbit : public core::Problem {
 public:
  PeriodicOrbit(simulation::HybridSystem& sys, ShootingSetup s);
  int dim() const override { return M_ * N_ + 1; }
  void residual(const VectorXd& x, VectorXd& F) const override;
  bool jacobian(const VectorXd& x, MatrixXd& J) const override;
  VectorXd scale() const override;
  std::string invalid(const VectorXd& x) const override;
  core::Layout layout() const override;
  // parameter, period, frequency_hz, and per recorded state half peak-to-peak (amp_) and
  // first-harmonic amplitude (h1_) over one period.
  std::vector<core::Column> columns() const override;
  void record(const VectorXd& x, std::vector<double>& row) const override;

  int ip() const { return M_ * N_; }
  int iT() const { return M_ * N_ - 1; }  // autonomous only
  double period(const VectorXd& x) const;
  double parameter_of(const VectorXd& x) const { return x(ip()); }
  // Unknowns from segment starts spread along a guessed orbit y(t), t in [0, T).
  VectorXd pack(const std::vector<std::vector<double>>& starts, double T, double p) const;
  std::vector<double> segment_start(const VectorXd& x, int m) const;
  // Typical size of each state, from an orbit (row scaling and unknown scaling).
  void set_state_scale(const std::vector<double>& s);
  const std::vector<double>& state_scale() const { return state_scale_; }
  // Typical sizes of the period and the parameter (the core works in x / scale).
  void set_scales(double T, double p) { T_scale_ = T, p_scale_ = p; }
  // Values sliders are pinned at while they do not move (default 0).
  void set_pins(const std::vector<double>& start_state);
  // Monodromy matrix at x (product of the segments' transition matrices).
  MatrixXd monodromy(const VectorXd& x) const;
  // Sliders that do not move on the orbit at x (each gives an exact multiplier 1 of the family).
  std::vector<int> still_sliders(const VectorXd& x) const;
  // One period sampled at `samples` points per segment (derivatives not needed).
  std::vector<std::vector<double>> orbit(const VectorXd& x, int samples_per_segment) const;
  const ShootingSetup& setup() const { return s_; }
  simulation::HybridSystem& system() const { return sys_; }
  long events_last() const { return events_; }
  long grazing_last() const { return grazing_; }

 private:
  std::string unit(int state) const;
  int record_samples() const { return std::max(8, 256 / M_); }  // per segment, for record()
  simulation::HybridSystem& sys_;
  ShootingSetup s_;
  int N_, M_;
  std::vector<double> state_scale_, pins_;
  std::vector<int> sliders_;
  double T_scale_ = 1.0, p_scale_ = 1.0;
  // The flows of the last evaluation: residual and Jacobian at one x share one integration.
  mutable VectorXd cached_x_;
  mutable std::vector<simulation::Flow> cached_;
  mutable bool cached_derivatives_ = false;
  // record() by x: each costs an integration, and the monitors (both ends of every step) and the
  // branch table ask for the same orbits again.
  mutable std::map<std::vector<double>, std::vector<double>> recorded_;
  mutable long events_ = 0, grazing_ = 0;
  int var(int m, int i) const;  // unknown index of state i of segment m, -1 on the section
  bool still(const VectorXd& x, const std::vector<simulation::Flow>& fl, int i) const;
  const std::vector<simulation::Flow>& flows(const VectorXd& x, bool derivatives) const;
};

// Floquet multipliers of the orbit at a point: eigenvalues of the monodromy. Autonomous orbits
// have a trivial multiplier 1 (the orbit's own direction): the one nearest 1 is set apart and
// its distance from 1 reported (diagnostic trivial_error); margins |mu| - 1 of the others.
// A slider that does not move contributes an exact 1 (a neutral family, not an instability):
// its row and column are left out. Diagnostics: max_multiplier (largest modulus of the
// non-trivial ones), trivial_error, neutral (the sliders left out), grazing (events of the
// orbit without a derivative: its multipliers are then one-sided and uncertain).
class Floquet : public core::Stability {
 public:
  explicit Floquet(const PeriodicOrbit& po) : po_(po) {}
  std::string name() const override { return "floquet"; }
  core::Spectrum operator()(const VectorXd& x) const override;

 private:
  const PeriodicOrbit& po_;
};
core::Spectrum floquet_spectrum(const MatrixXd& monodromy, bool autonomous, const std::vector<int>& neutral = {});

// What a stability change of an orbit is, from the multiplier nearest the unit circle:
// "fold" (through +1), "period_doubling" (through -1), "neimark_sacker" (a complex pair).
std::string classify_multiplier_crossing(const core::Spectrum& s);

}  // namespace dfcont::problems
