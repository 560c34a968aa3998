#pragma once
// Design optimisation: the best nonlinear critical speed over named model parameters. Ipopt
// walks the fold surface of the hunting locus (the core's fold-augmented problem in several
// parameters) instead of re-tracing whole loci: unknowns are the fold's limit cycle and the
// design parameters, the objective is the fold's speed, and the constraints are the DF equations,
// the fold condition, the parameter bounds and user inequalities (muParser expressions of the
// parameters and of the fold's amplitude and frequency). No I/O here.
#include <string>
#include <vector>

#include "dfcont/analysis/hunting.hpp"
#include "dfcont/core/branch_record.hpp"
#include "dfcont/io/case_file.hpp"

namespace dfcont::analysis {

struct DesignVariable {
  std::string name;
  double lo = 0.0, hi = 0.0;
};

// lo <= expression <= hi, one side possibly infinite; `text` as the user wrote it.
struct DesignConstraint {
  std::string text, expression;
  double lo = 0.0, hi = 0.0;
};

struct DesignOptions {
  std::string objective = "nonlinear_critical_speed";
  bool maximize = true;
  std::vector<DesignVariable> vary;
  std::vector<DesignConstraint> constraints;
  double tol = 1e-8;  // Ipopt's tol
  int max_iter = 200;
  bool quiet = false;
  // [optimize] keys: maximize | minimize (the objective), vary (NAME=[LO,HI], comma separated),
  // constraints (semicolon separated), tol, max_iter.
  static DesignOptions read(io::CaseConfig& cfg);
};

// "K_psi=[50000,300000]" (brackets optional); `what` names the source in errors.
DesignVariable parse_vary(const std::string& text, const std::string& what);
// "EXPR <= 3", "EXPR >= 3", "1 <= EXPR <= 3" (and the mirrored forms).
DesignConstraint parse_constraint(const std::string& text, const std::string& what);
// A comma-separated list of NAME=[LO,HI] (commas inside brackets kept).
std::vector<DesignVariable> parse_vary_list(const std::string& text, const std::string& what);
std::vector<DesignConstraint> parse_constraint_list(const std::string& text, const std::string& what);

// Ipopt's optimum of the nonlinear critical speed of `m` over d.vary, started from the lowest
// fold of the locus traced at the case's values (clamped into the ranges). The record: one row per
// Ipopt iterate (iteration, infeasibilities, then the fold problem's columns: parameters, speed,
// amplitude, frequency...), the start and optimum as labelled rows. Results: the optimum and
// start speeds, each parameter's optimum, the retraced nonlinear critical speed (the locus traced
// again at the optimum: the check that Ipopt's fold is the lowest one), KKT residuals, status,
// active bounds and constraints.
core::BranchRecord optimize_design(const model::Model& m, const HuntingOptions& o, const DesignOptions& d);

}  // namespace dfcont::analysis
