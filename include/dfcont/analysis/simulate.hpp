#pragma once
// Forward simulation of a case's exact equations (its hybrid ODE, the equations shooting and
// validation use) sampled at even times: what `dfcont simulate` writes and the Python module
// returns. No I/O here.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "dfcont/analysis/case.hpp"

namespace dfcont::analysis {

struct SimulateOptions {
  double t_end = 10.0;         // s
  int samples = 4000;          // output intervals (samples + 1 rows)
  std::vector<double> y0;      // n positions or 2n positions and velocities; empty: the case's start
  double frequency = 0.0;      // rad/s of the input, with amplitude (0: unforced)
  double amplitude = 0.0;      // input amplitude A_R, in the input units
  bool quiet = false;
  bool force_large = false;    // more than kMaxValues output values
  static constexpr double kMaxValues = 5e7;
  bool cli = true;             // errors name options as --t-end (CLI) or t_end (Python)
  // Errors name the option, its value and the range allowed.
  void check(const model::Model& m) const;
};

struct TimeHistory {
  std::vector<double> t;
  Eigen::MatrixXd y;  // one row per sample: n positions, then n velocities
  long events = 0, steps = 0;
};

// Starts from y0 (or the [hunting] start amplitude on the reference DOF, else rest).
TimeHistory simulate_case(const Case& c, const SimulateOptions& o);

}  // namespace dfcont::analysis
