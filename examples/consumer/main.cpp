// Loads a case, traces its hunting locus and prints the nonlinear critical speed.
#include <cstdio>

#include "dfcont/dfcont.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return std::fprintf(stderr, "usage: critical_speed CASE.ini\n"), 2;
  auto c = dfcont::analysis::load_hunting_case(argv[1]);
  c.options.quiet = true;
  const auto locus = dfcont::analysis::trace_hunting(c.model, c.options);
  std::printf("%.10g\n", locus.number("nonlinear_critical_speed"));
}
