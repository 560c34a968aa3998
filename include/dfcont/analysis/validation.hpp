#pragma once
// Cross-validation of DF results against the exact equations of the same model: the exact
// periodic-orbit branch (shooting) is the reference for every DF point, stable and unstable;
// for hunting also the speed ramp-down of forward simulation (the industry procedure, its bias
// against the exact fold reported), for forced response stepped frequency sweeps up and down
// (jumps seen by forward simulation in each direction). No I/O here.
#include <cstdint>
#include <string>
#include <vector>

#include "dfcont/analysis/forced.hpp"
#include "dfcont/analysis/hunting.hpp"
#include "dfcont/io/case_file.hpp"
#include "dfcont/io/output.hpp"
#include "dfcont/analysis/case.hpp"
#include "dfcont/analysis/shooting.hpp"
#include "dfcont/simulation/steady_state.hpp"

namespace dfcont::analysis {


// One DF point against the exact periodic orbit (shooting) at the same parameter on the same
// part of the branch (the same number of folds from the branch's small-amplitude or
// low-frequency end). The verdict is "agrees" (same stability, amplitude and frequency within
// kAgree), "disagrees" (reason names what differs, with the error) or "not comparable" (no
// exact orbit there; reason says why). Stability of the exact orbit comes from its own Floquet
// multipliers.
struct ValidationPoint {
  double p = 0.0;                               // speed (hunting) or frequency (forced)
  double df_amplitude = 0.0, df_frequency = 0.0;  // first harmonic of the reference/output DOF; rad/s
  double exact_amplitude = 0.0, exact_p2p = 0.0, exact_frequency = 0.0;  // NaN when not comparable
  double amplitude_error = 0.0, frequency_error = 0.0;  // relative (exact / DF - 1); NaN when not compared
  bool df_stable = false, exact_stable = false;
  // The DF point is a located fold or change of stability: its critical eigenvalue is zero
  // there, so its verdict is rounding and stability is not compared (amplitude and frequency are).
  bool df_marginal = false;
  double max_multiplier = 0.0;  // of the exact orbit (NaN when not comparable)
  int grazing = 0;              // events of the exact orbit without a derivative (multipliers one-sided)
  std::string verdict, reason;
  double cpu_ms = 0.0;
};
// The DF verdict as written: "stable", "unstable" or, at a located fold or stability change, "marginal".
inline std::string df_stability(const ValidationPoint& p) {
  return p.df_marginal ? "marginal" : p.df_stable ? "stable" : "unstable";
}
constexpr double kAgree = 0.10;  // relative amplitude and frequency error still called agreement

struct RampResult {
  double rate = 0.0, stop = 0.0;  // speed where hunting stopped (NaN if it did not)
  double cpu_ms = 0.0;
  std::vector<std::pair<double, double>> trace;  // (speed, amplitude) per period
};

struct Validation {
  std::vector<ValidationPoint> points;
  double max_amplitude_error = 0.0, median_amplitude_error = 0.0;
  double max_frequency_error = 0.0, median_frequency_error = 0.0;
  int agreements = 0, comparable = 0;
  core::BranchRecord exact;  // the exact branch (shooting) the points were compared with
  double exact_cpu_ms = 0.0;
  // Hunting.
  double df_critical = 0.0;
  double exact_critical = 0.0;  // lowest exact fold (NaN when the exact branch has none there)
  std::vector<RampResult> ramps;
  // Rate -> 0 limit of the stop speed: Aitken extrapolation of the three slowest ramps (rates
  // halving, the stop speed converging geometrically); NaN when that does not hold. Its bias is
  // measured against the exact fold.
  double ramp_critical = 0.0, ramp_bias = 0.0;
  // Forced.
  std::vector<double> df_jumps, exact_folds, jumps_up, jumps_down;
  std::vector<std::pair<double, double>> sweep_up, sweep_down;  // (frequency, amplitude)
};

// What validate writes to summary.json (and the Python module returns): the points with their
// verdicts, the error statistics, the exact folds and, for hunting, the ramp-downs.
io::Json validation_summary(const model::Model& m, const std::string& analysis, const Validation& v);

// Indices of n points spread along a branch, with the points next to each fold included.
std::vector<std::size_t> pick_points(std::size_t count, const std::vector<std::size_t>& near_folds, int n);

// Speed ramp-downs of forward simulation at each of s.ramp_rates, from the stable DF cycle whose
// speed is nearest `aim`; and their rate -> 0 limit (NaN unless the stop speeds converge).
std::vector<RampResult> ramp_downs(const model::Model& m, const HuntingOptions& ho, const core::BranchRecord& df,
                                   double aim, const SimSettings& s);
double ramp_limit(const std::vector<RampResult>& ramps);

Validation validate_hunting(const model::Model& m, const HuntingOptions& ho, const core::BranchRecord& df,
                            const SimSettings& s, int n);
Validation validate_forced(const model::Model& m, const ForcedOptions& fo, const core::BranchRecord& df,
                           const SimSettings& s, int n);

// Harmonic balance of order H against the exact periodic orbits' folds (v.exact): per H (0: the
// DF) and branch, the located folds (hunting: parameter; forced: frequency) beside the exact ones,
// the peak first-harmonic amplitude of the output DOF (forced), the largest lift fraction of any
// contact, and the CPU time of the branch.
struct HarmonicRow {
  int H = 0, N = 0, branch = 0;
  std::vector<double> folds, exact;  // ascending
  double peak = 0.0, lift = 0.0;
  double cpu_ms = 0.0;
  std::string note;  // why there is no fold (the branch's stop reason)
};
std::vector<HarmonicRow> harmonic_hunting(const model::Model& m, const HuntingOptions& ho, const Validation& v,
                                          const std::vector<int>& orders);
std::vector<HarmonicRow> harmonic_forced(const model::Model& m, const ForcedOptions& fo, const Validation& v,
                                         const std::vector<int>& orders);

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

// What validate --analysis random writes to summary.json (and the Python module returns).
io::Json monte_carlo_summary(const model::Model& m, const MonteCarlo& mc);

// One simulation from a DF state q = Re X, q' = Re(jw X) at parameter p (input per `input`).
struct SimRun {
  simulation::SteadyState steady;
  double floquet_max = 0.0;
  bool floquet_stable = false;
};
SimRun simulate_from(const model::Model& m, double p, const model::VectorXcd& X, double w, bool forced,
                     const simulation::Input& input, const SimSettings& s, int ref);

}  // namespace dfcont::analysis
