#pragma once
// Hunting loci: limit-cycle branches of the DF system versus the model parameter
// (speed), from the linear Hopf point or from chosen amplitudes, with folds and
// the seed's Table 4-1 stability at every point. No I/O here.
#include <string>
#include <vector>

#include "dfcont/continuation/continuation.hpp"
#include "dfcont/io/case_file.hpp"
#include "dfcont/model/model.hpp"
#include "dfcont/problems/limit_cycle.hpp"

namespace dfcont::analysis {

struct HuntingOptions {
  double p_min = 1.0, p_max = 1000.0;  // parameter range (also the Hopf search range)
  double A_max = 1.0;                  // largest reference amplitude traced
  double A_min = 0.0;                  // smallest (0: until the branch ends)
  std::vector<double> A_start;         // start amplitudes (empty: just above the Hopf point)
  double p_start = 0.0;                // > 0: start at this parameter instead (A_start[0] is the guess)
  int ref_dof = 0;
  int max_points = 400;
  double h0 = 0.05, hmax = 0.25, tol = 1e-12, xi = 1e-4;
  bool quiet = false;
  static HuntingOptions read(io::CaseConfig& cfg, const std::string& section);
};

struct LocusPoint {
  int branch = 0;
  continuation::VectorXd x;  // limit-cycle unknowns
  double p = 0.0, A = 0.0, w = 0.0, residual = 0.0;
  model::VectorXcd X;
  problems::Stability stability;
};

struct FoldPoint {
  double p, A, w;
};

struct BranchInfo {
  int points = 0;
  std::string direction, stop_reason;
  double start_amplitude = 0.0;
};

struct HuntingResult {
  model::HopfPoint linear;          // linear model's critical parameter and frequency
  std::vector<LocusPoint> points;   // all converged points, branch by branch
  std::vector<FoldPoint> folds;
  std::vector<BranchInfo> branches;
  double nonlinear_critical = 0.0;  // lowest parameter over all limit cycles found
  bool any = false;
  int residual_evals = 0, newton_total = 0;
};

HuntingResult trace_hunting(const model::Model& m, const HuntingOptions& o);

// The seed's eigenvalue/eigenvector method (section 4.3) stepped over `steps` amplitudes from
// A_start[0] to A_max: one branch parameterised by amplitude; folds in the parameter are
// reported where its increments change sign (to the resolution of the amplitude grid).
HuntingResult eigen_hunting(const model::Model& m, const HuntingOptions& o, int steps);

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

// A hunting case file read whole: model, [hunting] options, every key checked.
struct HuntingCase {
  model::Model model;
  HuntingOptions options;
};
HuntingCase load_hunting_case(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace dfcont::analysis
