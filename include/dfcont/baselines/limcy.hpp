#pragma once
// Baseline: the seed's LIMCY (section 4.2.1). At a fixed reference amplitude A, a Hooke-Jeeves
// pattern search over (the other DOF amplitudes, w, p) minimises
//   OBJ = |Re det(jw I - N)| + |Im det(jw I - N)|              (seed 4-4)
// with N the quasi-linear state matrix; the eigenvector check (4-6) accepts the result or
// restarts the search from the eigenvector's amplitudes (the seed's SETPT). Kept for benchmarks and comparison only: continuation is the product.
// Like the seed, it needs every element driven by one DOF (the DF sees that DOF's amplitude).
#include <string>
#include <vector>

#include "dfcont/model/model.hpp"

namespace dfcont::baselines {

struct LimcyOptions {
  double step0 = 0.05;     // initial relative step of every unknown
  double step_min = 1e-9;  // stop when the relative step is below this
  int max_evals = 200000;
  int max_restarts = 200;  // SETPT restarts from the eigenvector amplitudes
  double accept = 1e-6;    // (4-6): largest relative mismatch of eigenvector amplitudes
};

struct LimcyResult {
  bool ok = false;
  double p = 0.0, w = 0.0;
  std::vector<double> amplitudes;  // every DOF, in DOF order
  double obj = 0.0, mismatch = 0.0;
  int evaluations = 0, restarts = 0;
  std::string why;
};

// Starts from p0, w0 and DOF amplitudes amps0 (amps0[ref] = A is held fixed).
LimcyResult limcy(const model::Model& m, int ref, double A, double p0, double w0, std::vector<double> amps0,
                  const LimcyOptions& o = {});

}  // namespace dfcont::baselines
