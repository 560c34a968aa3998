#pragma once
// Hunting loci: limit-cycle branches of the DF system versus the model parameter
// (speed), from the linear Hopf point or from chosen amplitudes, with folds and
// the seed's Table 4-1 stability at every point. No I/O here.
#include <optional>
#include <string>
#include <vector>

#include "dfcont/core/branch_record.hpp"
#include "dfcont/io/case_file.hpp"
#include "dfcont/model/model.hpp"
#include "dfcont/problems/harmonic_balance.hpp"
#include "dfcont/problems/limit_cycle.hpp"

namespace dfcont::analysis {

struct HuntingOptions {
  double p_min = 1.0, p_max = 1000.0;  // parameter range (also the Hopf search range)
  double A_max = 1.0;                  // largest reference amplitude traced
  double A_min = 0.0;                  // smallest (0: until the branch ends)
  std::vector<double> A_start;         // start amplitudes (empty: just above the Hopf point)
  double p_start = 0.0;                // > 0: start at this parameter instead (A_start[0] is the guess)
  // A saved point to restart from (--start): replaces A_start and p_start; one branch, corrected
  // at its amplitude and traced both ways.
  struct Start {
    model::VectorXcd X;
    double w = 0.0, p = 0.0;
    std::string from;  // where it came from, for the branch description
  };
  std::optional<Start> start;
  int ref_dof = 0;
  // h0, hmin, hmax, tol (scaled residual), max_points
  core::Options steps = core::Options::steps(0.05, 0.25, 1e-12, 400);
  double xi = 1e-4;  // Table 4-1 perturbation
  // Steps sized by the tangent's turn, and Newton given up once it stalls (core::Options
  // turn_steps, newton_stall): a DF gain's kink at a contact costs a few iterates, not dozens.
  // False ("fixed"): the halving and 1.5x factors, which reproduce earlier releases' points.
  bool turn_steps = true;
  // Set: harmonic balance with a bias and H harmonics and Hill stability, started from the DF locus.
  std::optional<problems::HarmonicSetup> harmonics;
  bool quiet = false;
  static HuntingOptions read(io::CaseConfig& cfg, const std::string& section, const model::Model& m);
};

// A hunting locus as a branch record: columns PARAMETER, amplitude, frequency_hz, omega,
// amp_/phase_deg_ per DOF; Table 4-1 spectrum per row; folds and stability changes as labelled
// rows; one branch per start amplitude (a start on a branch already traced adds none), traced
// both ways. Results: linear_critical_speed, linear_frequency (Hz), nonlinear_critical_speed
// (lowest parameter of any limit cycle found).
// With `harmonics`: harmonic balance from each DF branch's start point, the DF locus drawn in grey;
// columns gain bias_, h2_.. and peak_ per DOF; result df_critical_speed (the DF locus's lowest).
core::BranchRecord trace_hunting(const model::Model& m, const HuntingOptions& o);

// The seed's eigenvalue/eigenvector method (section 4.3) stepped over `steps` amplitudes from
// A_start[0] to A_max: one branch parameterised by amplitude; folds in the parameter are
// reported where its increments change sign (to the resolution of the amplitude grid).
core::BranchRecord eigen_hunting(const model::Model& m, const HuntingOptions& o, int steps);

// Nonlinear critical speed without tracing: Ipopt minimises the parameter over the DF
// limit-cycle equations with the amplitude free in [max(A_min, 1e-3 A_max), A_max] (issue 3).
// Started from the seed's eigenvalue method at A_start[0] (or 0.1 A_max).
struct CriticalPoint {
  bool ok = false;
  double p = 0.0, A = 0.0, w = 0.0, residual = 0.0;
  int iterations = 0;
  bool at_amplitude_bound = false;  // the minimum lies on an amplitude bound, not at a fold
  std::string status;
};
CriticalPoint ipopt_critical(const model::Model& m, const HuntingOptions& o);

// The nonlinear critical speed (the lowest fold of the hunting locus) continued in a second
// model parameter `name` over [lo, hi], by the core's fold-augmented problem. Columns: `name`,
// then the locus columns at the fold. Results: start_fold_speed, start_value.
core::BranchRecord hunting_fold_curve(const model::Model& m, const HuntingOptions& o, const std::string& name,
                                      double lo, double hi);
// The lowest located fold of a hunting record (its row), or nullptr when the locus has none.
const core::Row* lowest_fold(const core::BranchRecord& r, const model::Model& m);

// A hunting case file read whole: model, [hunting] options, every key checked.
struct HuntingCase {
  model::Model model;
  HuntingOptions options;
};
HuntingCase load_hunting_case(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace dfcont::analysis
