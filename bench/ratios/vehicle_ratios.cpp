// One run: the vehicle language's costs.
// 1. Parse and assemble the 9-DOF freight car (target 1 ms): case file read, expressions
//    compiled, five assemblies fitted to c0 + c1 V + c2/V.
// 2. Re-assembly alone (the builder at another parameter value, as fold curves and studies do).
// 3. The Table 2-1 wheelset locus through the language against the built-in C++ model (target:
//    no slower), and the freight car's hunting locus (target 20 ms for 200 points with folds).
#include <cstdio>
#include <ctime>

#include "timing.hpp"

#include "dfcont/analysis/case.hpp"
#include "dfcont/analysis/hunting.hpp"

using namespace dfcont;

namespace {
using bench::cpu_ms;
std::string path(const char* c) { return std::string(DFCONT_SOURCE_DIR) + "/cases/" + c; }

void locus(const char* name, int repeats) {
  auto c = analysis::load_hunting_case(path(name));
  c.options.quiet = true;
  core::BranchRecord r;
  const double ms = cpu_ms(repeats, [&] { r = analysis::trace_hunting(c.model, c.options); });
  const int points = static_cast<int>(r.rows.size());
  int folds = 0;
  for (const auto& s : r.specials) folds += s.kind == core::SpecialKind::fold;
  std::printf("  %-28s %8.2f ms  %4d points  %2d folds  %6.1f us/point\n", name, ms, points, folds, 1e3 * ms / points);
}
}  // namespace

int main() {
  std::printf("vehicle language (CPU, best of repeats)\n");
  model::Model m("x", {"y"}, "V", "");
  const double parse = cpu_ms(20, [&] { m = analysis::load_case(path("freight_car_light.ini")).model; });
  std::printf("  freight car parse + assemble  %8.3f ms (target 1 ms)\n", parse);
  const double rebuild = cpu_ms(20, [&] { (void)m.with("K_xs", 2.5e4); });
  std::printf("  freight car rebuild           %8.3f ms (another K_xs: five assemblies and the fit)\n", rebuild);
  std::printf("hunting loci\n");
  locus("wheelset_deadband.ini", 10);
  locus("vehicle_wheelset.ini", 10);
  locus("freight_car_light.ini", 5);
  locus("freight_car_loaded.ini", 5);
  return 0;
}
