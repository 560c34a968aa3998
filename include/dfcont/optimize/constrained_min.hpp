#pragma once
// Ipopt over a problem's solution set: extremum of one unknown subject to F(x) = 0, bounds on
// chosen unknowns and inequalities lo <= c(x) <= hi. For a limit-cycle problem, min of the speed
// is the nonlinear critical speed (the lowest fold), found without tracing; on a fold surface
// in design parameters, max of the speed is the best design. Generic: knows only core::Problem.
#include <functional>
#include <string>
#include <vector>

#include "dfcont/core/continuation.hpp"

namespace dfcont::optimize {

struct Iterate {
  int iteration = 0;
  double objective = 0.0, primal_infeasibility = 0.0, dual_infeasibility = 0.0;
  core::VectorXd x;  // the iterate, unscaled
};
struct MinimizeOptions {
  double tol = 1e-10;          // Ipopt's tol (scaled NLP)
  double constraint_tol = 1e-10;  // largest |F| accepted at the optimum
  int max_iter = 300;
  bool maximize = false;
  std::function<void(const Iterate&)> on_iterate;  // after each iteration (progress); empty: nothing
};

// lo <= value(x) <= hi (either side may be infinite); value throws dfcont::Error where it
// cannot be evaluated, which makes Ipopt step back.
struct Inequality {
  std::string name;
  std::function<double(const core::VectorXd& x)> value;
  double lo, hi;
};

// First-order optimality at the returned point, recomputed from its multipliers in Ipopt's
// scaled unknowns (max norms): gradient of the Lagrangian, constraint and bound violation,
// complementarity of bounds and inequalities, and multipliers of the wrong sign.
struct Kkt {
  double stationarity = 0.0, feasibility = 0.0, complementarity = 0.0, sign = 0.0;
  double worst() const;
};

struct MinimizeResult {
  bool ok = false;
  core::VectorXd x;
  int iterations = 0;
  double residual = 0.0;  // max |F(x)| at the returned point
  std::string status;     // Ipopt's status, or why the result was rejected
  core::VectorXd lambda;  // multipliers of F (scaled NLP), then of the inequalities
  core::VectorXd inequality_values;
  std::vector<std::string> active;  // bounds and inequalities active at the optimum ("K_y upper bound")
  Kkt kkt;
  double ipopt_kkt_error = 0.0;  // Ipopt's own overall NLP error at the end (scaled)
  std::vector<Iterate> iterates;
};

// Min (or max) of x[index] subject to F(x) = 0, the bounds and the inequalities, from x0 (which
// need not solve F).
MinimizeResult extremum(const core::Problem& p, const core::VectorXd& x0, int index,
                        const std::vector<core::Bound>& bounds, const MinimizeOptions& o = {},
                        const std::vector<Inequality>& inequalities = {});

}  // namespace dfcont::optimize
