// DF results against CVODE simulation of the same models (issue 5): the numbers asserted come
// from the simulations, compared with the DF branch and with published or closed-form values.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <unistd.h>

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

TEST(Validation, RayleighDfIsExactForSmallZetaAndOffByAboutSeventeenPercentAtOne) {
  // Seed 3.1: the DF period of the Rayleigh cycle is 2 pi for every zeta; the exact orbit's
  // frequency falls as zeta grows (about 17 % low near zeta = 1), while small zeta agrees.
  auto c = load("rayleigh.ini");
  const auto df = analysis::trace_hunting(c.model, *c.hunting);
  const auto v = analysis::validate_hunting(c.model, *c.hunting, df, c.sim, 6);
  EXPECT_EQ(v.comparable, static_cast<int>(v.points.size()));
  for (const auto& p : v.points) {
    EXPECT_TRUE(p.exact_stable) << p.p;
    if (p.p < 0.1) { EXPECT_LT(std::fabs(p.frequency_error), 0.005) << p.p; }
    if (p.p > 0.9) {
      EXPECT_GT(-p.frequency_error, 0.14) << p.p;
      EXPECT_LT(-p.frequency_error, 0.19) << p.p;
      EXPECT_EQ(p.verdict, "disagrees") << p.p;
    }
  }
}

TEST(Validation, DuffingExactFoldsMatchTheSweepsAndUnstablePointsAreComparedWithUnstableOrbits) {
  // The exact folds (shooting) lie within one frequency step of the jumps of forward-simulated
  // stepped sweeps, up and down separately (hysteresis: the two directions jump at different
  // frequencies). DF-unstable points are compared with exact orbits whose own multipliers lie
  // outside the unit circle (no agreement by construction), and stable amplitudes agree to 3 %.
  auto c = load("duffing_hardening.ini");
  const auto df = analysis::trace_forced(c.model, *c.forced);
  const auto v = analysis::validate_forced(c.model, *c.forced, df, c.sim, 10);
  const double step = (c.forced->w_max - c.forced->w_min) / (c.sim.sweep_points - 1);
  ASSERT_EQ(v.exact_folds.size(), 2u);
  ASSERT_EQ(v.jumps_up.size(), 1u);
  ASSERT_EQ(v.jumps_down.size(), 1u);
  const double hi = std::max(v.exact_folds[0], v.exact_folds[1]), lo = std::min(v.exact_folds[0], v.exact_folds[1]);
  EXPECT_LT(std::fabs(v.jumps_up[0] - hi), step);
  EXPECT_LT(std::fabs(v.jumps_down[0] - lo), step);
  EXPECT_GT(v.jumps_up[0] - v.jumps_down[0], 5 * step);
  int unstable = 0;
  for (const auto& p : v.points) {
    if (p.verdict == "not comparable") continue;
    if (!p.df_stable) {
      ++unstable;
      EXPECT_FALSE(p.exact_stable) << p.p;
      EXPECT_GT(p.max_multiplier, 1.0) << p.p;
    } else {
      EXPECT_LT(std::fabs(p.amplitude_error), 0.03) << p.p;
    }
  }
  EXPECT_GE(unstable, 2);
}

TEST(Validation, WheelsetRampDownEstimateAgainstTheExactFold) {
  // Ramp-down from hunting at halving rates: the stop speeds rise as the rate falls, and their
  // rate -> 0 limit lies within 2 % of the exact fold from shooting (an independent value: the
  // fold of the exact periodic orbits, not the DF's); the bias is reported, not hidden. The
  // limit depends on where the ramps start: -1.7 % from the DF cycle at 1.1 times the exact fold,
  // -0.15 % from the locus point at 144.5 ft/s that the ramps started from before.
  auto c = load("wheelset_deadband.ini", {"simulate.ramp_rates=0.5, 0.25, 0.125"});
  const auto df = analysis::trace_hunting(c.model, *c.hunting);
  const auto v = analysis::validate_hunting(c.model, *c.hunting, df, c.sim, 3);
  ASSERT_EQ(v.ramps.size(), 3u);
  EXPECT_LT(v.ramps[0].stop, v.ramps[1].stop);
  EXPECT_LT(v.ramps[1].stop, v.ramps[2].stop);
  ASSERT_TRUE(std::isfinite(v.exact_critical));
  EXPECT_TRUE(test::near_rel(v.ramp_critical, v.exact_critical, 0.02)) << v.ramp_critical << " vs " << v.exact_critical;
  EXPECT_NEAR(v.ramp_bias, v.ramp_critical / v.exact_critical - 1.0, 1e-15);
  for (const auto& p : v.points) EXPECT_NE(p.verdict, "") << p.p;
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

TEST(Validation, ALinearVerticalLocusIsNotComparedWithTheEquilibrium) {
  // The freight car with viscous damping is linear below flange contact: its DF limit cycles
  // stand on a vertical line at the linear critical speed (seed Fig. 4-5), and exact orbits of
  // that neutral family have no isolated orbit to continue (they collapse onto the equilibrium
  // or wander off the DF's speed, by rounding). No row may count as compared. Steps down to 1e-6
  // only: the locus stops where flange contact begins, so every DF point is on the vertical line.
  auto c = load("freight_car_light.ini", {"hunting.hmin=1e-6"});
  const auto df = analysis::trace_hunting(c.model, *c.hunting);
  const auto v = analysis::validate_hunting(c.model, *c.hunting, df, c.sim, 4);
  ASSERT_FALSE(v.points.empty());
  EXPECT_EQ(v.comparable, 0);
  for (const auto& p : v.points) {
    EXPECT_EQ(p.verdict, "not comparable");
    EXPECT_FALSE(p.reason.empty());
  }
}

TEST(Validation, CommittedReportMatchesTheCodeOnItsQuickCases) {
  // validation/REPORT.md is regenerated by validation/run.sh (about 40 minutes, not in CI); here
  // two of its cases are recomputed and every number of their committed validation/out tables must
  // agree (1e-6 relative): a change that moves the report's numbers fails until it is regenerated.
  namespace fs = std::filesystem;
  for (const char* stem : {"rayleigh", "duffing_softening"}) {
    const fs::path out = fs::temp_directory_path() / ("dfcont_report_" + std::to_string(::getpid()) + "_" + stem);
    fs::remove_all(out);
    const std::string src = DFCONT_SOURCE_DIR;
    ASSERT_EQ(dfcont::test::cli("validate " + src + "/cases/" + stem + ".ini --quiet --out " + out.string()), 0) << stem;
    const auto now = dfcont::test::csv_rows(out / "validation.csv");
    const auto committed = dfcont::test::csv_rows(fs::path(src) / "validation" / "out" / stem / "validation.csv");
    ASSERT_EQ(now.size(), committed.size()) << stem << ": rerun validation/run.sh";
    for (std::size_t i = 0; i < now.size(); ++i)
      for (const auto& [k, v] : committed[i]) {
        if (k == "cpu_ms") continue;  // timing, not a result
        ASSERT_TRUE(now[i].count(k)) << stem << ": column " << k << " is gone; rerun validation/run.sh";
        const double a = std::stod(now[i].at(k)), b = std::stod(v);
        if (std::isnan(a) || std::isnan(b)) {
          EXPECT_EQ(std::isnan(a), std::isnan(b)) << stem << " row " << i << " " << k;
          continue;
        }
        EXPECT_TRUE(dfcont::test::near_rel(a, b, 1e-6, 1e-12)) << stem << " row " << i << " " << k << ": " << a << " vs committed " << b
                                                               << "; rerun validation/run.sh";
      }
    fs::remove_all(out);
  }
}

TEST(Validation, AStabilityChangeOfTheDfIsMarginalAndItsStabilityNotCompared) {
  // At a located jump or change of stability the DF's critical (slow-flow) eigenvalue crosses
  // zero: its sign there is rounding (the softening Duffing jump gave -7.8e-12, "stable", and a
  // change of the fold's location in the 12th digit made it +, "unstable"). Such a point is
  // "marginal": amplitudes are still compared, stability is not.
  auto c = load("duffing_softening.ini");
  const auto df = analysis::trace_forced(c.model, *c.forced);
  const auto v = analysis::validate_forced(c.model, *c.forced, df, c.sim, 10);
  const int w = df.column("omega");
  int marginal = 0, compared = 0;
  for (const auto& p : v.points) {
    const core::Row* at = nullptr;
    for (const auto& r : df.rows)
      if (!r.label.empty() && r.label != "bound" && r.values[static_cast<std::size_t>(w)] == p.p) at = &r;
    EXPECT_EQ(p.df_marginal, at != nullptr) << p.p;
    if (!at) continue;
    ++marginal;
    const auto& mg = at->spectrum.margins;  // the slow flow's eigenvalues' real parts
    ASSERT_FALSE(mg.empty());
    EXPECT_LT(std::fabs(*std::max_element(mg.begin(), mg.end())), 1e-9) << "not a zero crossing at " << p.p;
    EXPECT_EQ(analysis::df_stability(p), "marginal");
    if (p.verdict == "not comparable") continue;  // no exact orbit there: nothing was compared
    ++compared;
    EXPECT_NE(p.reason.find("stability not compared"), std::string::npos) << p.reason;
  }
  EXPECT_GE(marginal, 2);  // the picks include both jumps
  EXPECT_GE(compared, 1);  // and the jump up at 0.8925 rad/s has an exact orbit
}
