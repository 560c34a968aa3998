// DF results against CVODE simulation of the same models (issue 5): the numbers asserted come
// from the simulations, compared with the DF branch and with published or closed-form values.
#include <cmath>

#include "dfcont/analysis/validation.hpp"
#include "test_util.hpp"

using namespace dfcont;

namespace {
analysis::Case load(const std::string& name, std::vector<std::string> sets = {}) {
  auto c = analysis::load_case(std::string(DFCONT_SOURCE_DIR) + "/cases/" + name, sets);
  c.sim.quiet = true;
  if (c.hunting) c.hunting->quiet = true;
  if (c.forced) c.forced->quiet = true;
  return c;
}
}  // namespace

TEST(Validation, RayleighDfIsExactForSmallZetaAndOffByAboutEighteenPercentAtOne) {
  // Seed 3.1: the DF period of the Rayleigh cycle is 2 pi for every zeta; the simulated frequency
  // falls as zeta grows (about 18 % low at zeta = 1, issue 5), while small zeta agrees.
  auto c = load("rayleigh.ini");
  const auto df = analysis::trace_hunting(c.model, *c.hunting);
  const auto v = analysis::validate_hunting(c.model, *c.hunting, df, c.sim, 6);
  for (const auto& p : v.points) {
    EXPECT_EQ(p.sim_verdict, "stable") << p.p;
    if (p.p < 0.1) { EXPECT_LT(std::fabs(p.frequency_error), 0.005) << p.p; }
    if (p.p > 0.95) {
      EXPECT_GT(-p.frequency_error, 0.15) << p.p;
      EXPECT_LT(-p.frequency_error, 0.20) << p.p;
    }
  }
}

TEST(Validation, DuffingSweepsJumpWhereTheDfFolds) {
  // Stepped sweeps up and down of the exact Duffing equation jump within one frequency step of
  // the DF folds (1.2161 and 1.4004 rad/s); the DF amplitudes of stable points agree to 3 %.
  auto c = load("duffing_hardening.ini");
  const auto df = analysis::trace_forced(c.model, *c.forced);
  const auto v = analysis::validate_forced(c.model, *c.forced, df, c.sim, 5);
  const double step = (c.forced->w_max - c.forced->w_min) / (c.sim.sweep_points - 1);
  ASSERT_EQ(v.sim_jumps.size(), 2u);
  for (double dfj : v.df_jumps) {
    double best = 1e9;
    for (double s : v.sim_jumps) best = std::min(best, std::fabs(s - dfj));
    EXPECT_LT(best, step) << "DF jump at " << dfj;
  }
  for (const auto& p : v.points) {
    EXPECT_TRUE(p.agree) << p.p;
    if (p.df_verdict == "stable") { EXPECT_LT(std::fabs(p.amplitude_error), 0.03) << p.p; }
  }
}

TEST(Validation, WheelsetRampDownConvergesToTheDfCriticalSpeed) {
  // Ramp-down from hunting at halving rates: the rate -> 0 limit of the speed where hunting stops
  // is the simulated nonlinear critical speed; for Table 2-1 it lies within 2 % of the DF fold
  // (131.47 ft/s), and the stop speeds rise monotonically as the rate falls.
  auto c = load("wheelset_deadband.ini", {"simulate.ramp_rates=0.5, 0.25, 0.125"});
  const auto df = analysis::trace_hunting(c.model, *c.hunting);
  const auto v = analysis::validate_hunting(c.model, *c.hunting, df, c.sim, 3);
  ASSERT_EQ(v.ramps.size(), 3u);
  EXPECT_LT(v.ramps[0].stop, v.ramps[1].stop);
  EXPECT_LT(v.ramps[1].stop, v.ramps[2].stop);
  EXPECT_TRUE(test::near_rel(v.sim_critical, df.number("nonlinear_critical_speed"), 0.02)) << v.sim_critical;
  for (const auto& p : v.points) EXPECT_TRUE(p.agree) << p.p;
}

TEST(Validation, FixedSpeedRunsShowTheBasin) {
  // Seed Figure 4-3: above the unstable cycle the motion grows to the stable (flange) cycle,
  // below it decays. At 200 ft/s the DF unstable cycle has A ~ 0.0026 ft; in simulation the
  // threshold lies lower, between 5e-4 and 1e-3 ft (friction stick-slip at small amplitude).
  auto c = load("wheelset_deadband.ini", {"V=200"});
  auto run = [&](double A) {
    simulation::HybridOde ode(c.model);
    simulation::SteadyOptions so;
    so.period = 2 * M_PI / 20.0;
    so.max_periods = 200;
    Eigen::VectorXd q(2), v(2);
    q << A, 0.0;
    v << 0.0, 0.0;
    return simulation::run_to_steady(ode, 0.0, ode.initial_state(q, v), so);
  };
  const auto below = run(0.0002), above = run(0.004);
  EXPECT_EQ(below.outcome, "decays");
  EXPECT_EQ(above.outcome, "periodic");
  EXPECT_GT(above.amplitude[0], 0.03);  // on the flange-contact branch
}
