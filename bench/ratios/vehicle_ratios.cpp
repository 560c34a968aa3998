// One run: the vehicle language's costs.
// 1. Parse and assemble the 9-DOF freight car (target 1 ms): case file read, expressions
//    compiled, five assemblies fitted to c0 + c1 V + c2/V.
// 2. Re-assembly alone (the builder at another parameter value, as fold curves and studies do).
// 3. The Table 2-1 wheelset locus through the language against the built-in C++ model (target:
//    no slower), and the freight car's hunting locus (target 20 ms for 200 points with folds:
//    the light car's, with the coarsest steps that keep 200 points and its folds).
#include <cstdio>
#include <ctime>
#include <string>

#include "timing.hpp"

#include "dfcont/analysis/case.hpp"
#include "dfcont/analysis/hunting.hpp"

using namespace dfcont;

namespace {
using bench::cpu_ms;
std::string path(const char* c) { return std::string(DFCONT_SOURCE_DIR) + "/cases/" + c; }

int folds(const core::BranchRecord& r) {
  int n = 0;
  for (const auto& s : r.specials) n += s.kind == core::SpecialKind::fold;
  return n;
}

void print(const std::string& name, double ms, const core::BranchRecord& r) {
  const int points = static_cast<int>(r.rows.size());
  std::printf("  %-28s %8.2f ms  %4d points  %2d folds  %6.1f us/point\n", name.c_str(), ms, points, folds(r),
              1e3 * ms / points);
}

void locus(const char* name, int repeats) {
  auto c = analysis::load_hunting_case(path(name));
  c.options.quiet = true;
  core::BranchRecord r;
  const double ms = cpu_ms(repeats, [&] { r = analysis::trace_hunting(c.model, c.options); });
  print(name, ms, r);
}

// The target's locus: the case traced with hmax raised in 10 % steps for as long as it keeps at
// least 200 points and every fold of the case's own locus.
void target_locus(const char* name, int repeats) {
  auto c = analysis::load_hunting_case(path(name));
  c.options.quiet = true;
  const int want = folds(analysis::trace_hunting(c.model, c.options));
  analysis::HuntingOptions o = c.options, next = o;
  for (int k = 0; k < 20; ++k) {
    next.steps.hmax *= 1.1;
    const core::BranchRecord r = analysis::trace_hunting(c.model, next);
    if (r.rows.size() < 200 || folds(r) != want) break;
    o = next;
  }
  core::BranchRecord r;
  const double ms = cpu_ms(repeats, [&] { r = analysis::trace_hunting(c.model, o); });
  char label[64];
  std::snprintf(label, sizeof label, "%s hmax %.3g", name, o.steps.hmax);
  print(label, ms, r);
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
  std::printf("the target's locus (>= 200 points with every fold; target 20 ms)\n");
  target_locus("freight_car_light.ini", 5);
  return 0;
}
