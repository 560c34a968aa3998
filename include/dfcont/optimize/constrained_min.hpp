#pragma once
// Ipopt over a continuation problem: extremum of one unknown on the solution set
// F(x) = 0, with bounds on chosen unknowns. For a limit-cycle problem, min of the
// speed is the nonlinear critical speed (the lowest fold), found without tracing.
// Generic: knows only core::Problem.
#include <string>
#include <vector>

#include "dfcont/core/continuation.hpp"

namespace dfcont::optimize {

struct MinimizeOptions {
  double tol = 1e-10;          // Ipopt's tol (scaled NLP)
  double constraint_tol = 1e-10;  // largest |F| accepted at the optimum
  int max_iter = 300;
  bool maximize = false;
};

struct MinimizeResult {
  bool ok = false;
  core::VectorXd x;
  int iterations = 0;
  double residual = 0.0;  // max |F(x)| at the returned point
  std::string status;     // Ipopt's status, or why the result was rejected
};

// Min (or max) of x[index] subject to F(x) = 0 and the bounds, from x0 (which need not solve F).
MinimizeResult extremum(const core::Problem& p, const core::VectorXd& x0, int index,
                        const std::vector<core::Bound>& bounds, const MinimizeOptions& o = {});

}  // namespace dfcont::optimize
