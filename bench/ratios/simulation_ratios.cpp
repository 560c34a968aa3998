// One run: the nonlinear critical speed of wheelset_deadband four ways: the DF locus
// (continuation, the lowest fold), the exact periodic-orbit branch (shooting, its lowest fold),
// simulated speed ramp-downs (rate -> 0 limit), and a brute-force grid of fixed-speed simulations
// x initial amplitudes. Prints CPU times and their ratios (issue 11 asks <= 2 s for the exact branch).
#include <chrono>
#include <cmath>
#include <cstdio>

#include <ctime>
#include <string>

#include "dfcont/analysis/validation.hpp"

using namespace dfcont;

namespace {
double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int main() {
  auto c = analysis::load_case(std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini");
  c.hunting->quiet = c.sim.quiet = true;
  auto t0 = std::chrono::steady_clock::now();
  core::BranchRecord df;
  for (int i = 0; i < 10; ++i) df = analysis::trace_hunting(c.model, *c.hunting);
  const double df_ms = ms_since(t0) / 10;

  // The exact branch as the case configures it ([simulate] shoot_method), then by the other method.
  analysis::ShootOptions shoot;
  shoot.quiet = true;
  shoot.rtol = c.sim.shoot_rtol;
  shoot.adams = c.sim.shoot_adams;
  const std::clock_t c0 = std::clock();
  const auto exact = analysis::shoot_hunting(c.model, *c.hunting, df, shoot);
  const double shoot_ms = 1000.0 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const double exact_critical = exact.number("exact_critical_speed");
  shoot.adams = !shoot.adams;
  const std::clock_t c1 = std::clock();
  const auto exact_other = analysis::shoot_hunting(c.model, *c.hunting, df, shoot);
  const double other_ms = 1000.0 * static_cast<double>(std::clock() - c1) / CLOCKS_PER_SEC;
  const char* method = c.sim.shoot_adams ? "Adams" : "BDF";
  const char* other = c.sim.shoot_adams ? "BDF" : "Adams";

  c.sim.ramp_rates = {0.5, 0.25, 0.125};
  t0 = std::chrono::steady_clock::now();
  const double ramp_critical =
      analysis::ramp_limit(analysis::ramp_downs(c.model, *c.hunting, df, 1.1 * exact_critical, c.sim));
  const double ramp_ms = ms_since(t0);

  // Grid: speeds 100..160 ft/s step 2, initial lateral amplitudes 1, 3, 10, 20, 40 mm-ish (ft).
  t0 = std::chrono::steady_clock::now();
  double grid_critical = NAN;
  int runs = 0;
  for (double V = 100; V <= 160 + 1e-9; V += 2) {
    bool hunts = false;
    for (double A : {0.003, 0.01, 0.02, 0.035, 0.05}) {
      auto m = c.model;
      m.set_parameter_value(V);
      simulation::HybridOde ode(m, c.sim.ode);
      simulation::SteadyOptions so;
      so.period = 2 * M_PI / 14.0;
      so.max_periods = 150;
      Eigen::VectorXd q(2), vel(2);
      q << A, 0.0;
      vel << 0.0, 0.0;
      const auto s = simulation::run_to_steady(ode, 0.0, ode.initial_state(q, vel), so);
      ++runs;
      if (s.outcome == "periodic" && s.amplitude[0] > 0.02) hunts = true;
      if (hunts) break;
    }
    if (hunts) {
      grid_critical = V;
      break;
    }
  }
  const double grid_ms = ms_since(t0);
  std::printf("nonlinear critical speed of wheelset_deadband (ft/s) and CPU cost, measured in one run\n");
  std::printf("%-44s %12s %12s %10s\n", "method", "speed", "ms", "ratio");
  std::printf("%-44s %12.3f %12.2f %10.1f\n", "DF locus (continuation, lowest fold)", df.number("nonlinear_critical_speed"), df_ms, 1.0);
  const std::string label = std::string("exact orbits (shooting, lowest fold), ") + method;
  const std::string other_label = std::string("exact orbits, ") + other;
  std::printf("%-44s %12.3f %12.2f %10.1f  (%zu orbits, CPU)\n", label.c_str(), exact_critical, shoot_ms,
              shoot_ms / df_ms, exact.points().size());
  std::printf("%-44s %12.3f %12.2f %10.1f  (%zu orbits, CPU)\n", other_label.c_str(),
              exact_other.number("exact_critical_speed"), other_ms, other_ms / df_ms, exact_other.points().size());
  std::printf("%-44s %12.3f %12.2f %10.1f  (bias %+.3f %%)\n", "simulated ramp-down, 3 rates, rate -> 0", ramp_critical,
              ramp_ms, ramp_ms / df_ms, 100.0 * (ramp_critical / exact_critical - 1.0));
  std::printf("%-44s %12.3f %12.2f %10.1f\n", "simulated grid, 2 ft/s steps x 5 amplitudes", grid_critical, grid_ms,
              grid_ms / df_ms);
  std::printf("exact branch CPU %.2f s (%s, the case's shoot_method), %.2f s (%s) against the issue's target of 2 s\n",
              shoot_ms / 1000.0, method, other_ms / 1000.0, other);
  std::printf("(grid: %d fixed-speed runs until the first speed that hunts from some start; it stops scanning\n"
              " there, so a full grid over the speed range would cost more)\n", runs);
  return 0;
}
