// One run: the best nonlinear critical speed over K_psi and K_y for the Table 2-1 wheelset
// (cases/wheelset_deadband.ini, its [optimize]: a deflection and a frequency limit) by Ipopt on the
// fold surface, against the best feasible point of a grid of whole loci over the same box, at
// grid sizes 11 x 11 and 26 x 26: the CPU cost of each and how far each grid's best is below
// Ipopt's optimum.
#include <cstdio>
#include <limits>

#include "timing.hpp"
#include "dfcont/analysis/case.hpp"
#include "dfcont/analysis/design.hpp"

using namespace dfcont;
using dfcont::bench::cpu_ms;

namespace {

// The best feasible nonlinear critical speed over an n x n grid of the design box.
double grid_best(const analysis::Case& c, const analysis::DesignOptions& d, int n) {
  const auto& kpsi = d.vary[0], &ky = d.vary[1];
  double best = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double a = kpsi.lo + (kpsi.hi - kpsi.lo) * i / (n - 1), b = ky.lo + (ky.hi - ky.lo) * j / (n - 1);
      if (0.1 * c.model.parameters().get("W") / b > 0.2) continue;  // the deflection limit
      const model::Model m = c.model.with(kpsi.name, a).with(ky.name, b);
      const core::BranchRecord r = analysis::trace_hunting(m, *c.hunting);
      const core::Row* fold = analysis::lowest_fold(r, m);
      if (!fold || fold->values[static_cast<std::size_t>(r.column("frequency_hz"))] > 3.0) continue;  // the frequency limit
      best = std::max(best, r.number("nonlinear_critical_speed"));
    }
  return best;
}

}  // namespace

int main() {
  analysis::Case c = analysis::load_case(std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini", {"A_max=0.05"});
  c.hunting->quiet = true;
  analysis::DesignOptions d = *c.design;
  d.quiet = true;
  double V = 0.0;
  const double opt_ms = cpu_ms(3, [&] { V = analysis::optimize_design(c.model, *c.hunting, d).number("nonlinear_critical_speed"); });
  std::printf("design: max nonlinear critical speed over %s, %s (CPU)\n", d.vary[0].name.c_str(), d.vary[1].name.c_str());
  std::printf("  %-28s %10.1f ms  V = %.4f ft/s\n", "Ipopt on the fold surface", opt_ms, V);
  for (int n : {11, 26}) {
    double g = 0.0;
    const double ms = cpu_ms(1, [&] { g = grid_best(c, d, n); });
    std::printf("  grid %2d x %-2d of whole loci %10.1f ms  V = %.4f ft/s (%.3f %% below; %.0fx Ipopt's cost)\n", n, n, ms, g,
                100.0 * (V - g) / V, ms / opt_ms);
  }
  return 0;
}
