#pragma once
// Baselines: the seed's forced-response iterations (section 6.2) at one (w, A_R), stepped in
// frequency from the previous solution as the seed did. Both re-solve the quasi-linear system
// with the DFs frozen at an estimate of the response:
//  - direct substitution with extrapolation (6-5): A^E_{k+1} = A^C_{k+1} + p (A^C_k - A^C_{k-1}),
//    the same for the phases;
//  - approximate Newton (6-12): a secant step on f(A^E) - A^E for each amplitude and phase
//    separately, p halved every 10 iterations (table after 6-12), at most 50 iterations.
// Kept for benchmarks and comparison only: continuation is the product.
#include <string>
#include <vector>

#include "dfcont/problems/forced_response.hpp"

namespace dfcont::baselines {

enum class SeedForced { direct_substitution, approximate_newton };

struct SeedForcedResult {
  bool ok = false;
  model::VectorXcd X;
  int iterations = 0;
  std::string why;
};

// One frequency: iterates from the estimate X0 until the relative change is below tol.
SeedForcedResult seed_forced(const problems::ForcedResponse& fr, double w, double AR, model::VectorXcd X0,
                             SeedForced method, double p = 0.5, double tol = 1e-8, int max_iter = 50);

struct SeedSweep {
  std::vector<double> w;              // every frequency tried
  std::vector<SeedForcedResult> at;   // its result
  int converged = 0, iterations = 0;
};
// Steps over the frequency grid, each start from the last converged response.
SeedSweep seed_sweep(const problems::ForcedResponse& fr, const std::vector<double>& grid, double AR,
                     SeedForced method, double p = 0.5);

}  // namespace dfcont::baselines
