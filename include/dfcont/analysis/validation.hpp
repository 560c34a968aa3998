#pragma once
// Cross-validation of DF results against simulation of the same model's exact equations:
// points picked along a DF branch are simulated from their DF state, the simulated steady
// state and stability (Floquet) compared with the DF amplitude, frequency and verdict; for
// hunting also the speed ramp-down (simulated nonlinear critical speed, several ramp rates),
// for forced response stepped frequency sweeps up and down (simulated jumps). No I/O here.
#include <cstdint>
#include <string>
#include <vector>

#include "dfcont/analysis/forced.hpp"
#include "dfcont/analysis/hunting.hpp"
#include "dfcont/io/case_file.hpp"
#include "dfcont/analysis/case.hpp"
#include "dfcont/simulation/steady_state.hpp"

namespace dfcont::analysis {


struct ValidationPoint {
  double p = 0.0;         // speed (hunting) or frequency (forced)
  double df_amplitude = 0.0, df_frequency = 0.0;
  double sim_amplitude = 0.0, sim_frequency = 0.0;
  double amplitude_error = 0.0, frequency_error = 0.0;  // relative; NaN when not comparable
  std::string df_verdict, sim_verdict, outcome;
  double floquet_max = 0.0;  // NaN when not computed
  bool agree = false;
  long events = 0;
  double cpu_ms = 0.0;
};

struct RampResult {
  double rate = 0.0, stop = 0.0;  // speed where hunting stopped (NaN if it did not)
  double cpu_ms = 0.0;
  std::vector<std::pair<double, double>> trace;  // (speed, amplitude) per period
};

struct Validation {
  std::vector<ValidationPoint> points;
  double max_amplitude_error = 0.0, median_amplitude_error = 0.0;
  double max_frequency_error = 0.0, median_frequency_error = 0.0;
  int agreements = 0;
  // Hunting.
  double df_critical = 0.0;
  std::vector<RampResult> ramps;
  // Rate -> 0 limit of the stop speed: Aitken extrapolation of the three slowest ramps (rates
  // halving, the stop speed converging geometrically); NaN when that does not hold.
  double sim_critical = 0.0;
  // Forced.
  std::vector<double> df_jumps, sim_jumps;
  std::vector<std::pair<double, double>> sweep_up, sweep_down;  // (frequency, amplitude)
};

// Indices of n points spread along a branch, with the points next to each fold included.
std::vector<std::size_t> pick_points(std::size_t count, const std::vector<std::size_t>& near_folds, int n);

Validation validate_hunting(const model::Model& m, const HuntingOptions& ho, const core::BranchRecord& df,
                            const SimSettings& s, int n);
Validation validate_forced(const model::Model& m, const ForcedOptions& fo, const core::BranchRecord& df,
                           const SimSettings& s, int n);

// Monte Carlo of a random case: sample paths of the input (seeded), CVODE runs of the exact
// equations, time-averaged mean squares per path, ensemble mean with a 95 % confidence interval,
// against the statistical linearization of the same model.
struct MonteCarloRow {
  std::string label;
  double linearized = 0.0, simulated = 0.0, ci95 = 0.0;  // rms values; ci95: absolute half-width on the rms
};
struct MonteCarlo {
  std::vector<MonteCarloRow> rows;
  int samples = 0;
  double duration = 0.0, step = 0.0, cpu_ms = 0.0;
  std::uint64_t seed = 0;
};
MonteCarlo monte_carlo(const model::Model& m, const RandomOptions& o, const RandomResult& sl, const SimSettings& s,
                       int samples, double duration, double step, std::uint64_t seed);

// One simulation from a DF state q = Re X, q' = Re(jw X) at parameter p (input per `input`).
struct SimRun {
  simulation::SteadyState steady;
  double floquet_max = 0.0;
  bool floquet_stable = false;
};
SimRun simulate_from(const model::Model& m, double p, const model::VectorXcd& X, double w, bool forced,
                     const simulation::Input& input, const SimSettings& s, int ref);

}  // namespace dfcont::analysis
