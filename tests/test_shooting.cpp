// Exact periodic orbits by shooting: published periods, closed-form orbits, Floquet multipliers
// from Liouville's formula, the two monodromy methods against each other, and the wheelset's
// exact fold bracketed by fixed-speed simulations.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>
#include <numbers>

#include <nlohmann/json.hpp>

#include "dfcont/analysis/case.hpp"
#include "dfcont/analysis/shooting.hpp"
#include "dfcont/models/builtin_models.hpp"
#include "dfcont/problems/periodic_orbit.hpp"
#include "test_util.hpp"

using namespace dfcont;
using std::numbers::pi;

namespace {

// x'' - mu (1 - x^2) x' + x = 0; a root on x = 0 records the times of upward crossings.
class VanDerPol : public simulation::HybridSystem {
 public:
  double mu = 1.0;
  std::vector<double> crossings;
  int size() const override { return 2; }
  int nroots() const override { return 1; }
  void rhs(double, const double* y, double* dy) override {
    dy[0] = y[1];
    dy[1] = mu * (1 - y[0] * y[0]) * y[1] - y[0];
  }
  void roots(double, const double* y, double* g) override { g[0] = y[0]; }
  void update_modes(double t, double* y, const int* found) override {
    if (found && found[0] != 0 && y[1] > 0) crossings.push_back(t);
  }
  double continued() const override { return mu; }
  void set_continued(double p) override { mu = p; }
};

problems::ShootingSetup vdp_setup(simulation::Derivatives d, double rtol) {
  problems::ShootingSetup s;
  s.section = 0;
  s.flow.derivatives = d;
  s.flow.integrator.rtol = rtol;
  s.flow.integrator.atol = 1e-14;
  s.states = {"x", "v"};
  s.recorded = 1;
  s.parameter = "mu";
  return s;
}

core::Options tight() {
  core::Options o = core::Options::steps(0.05, 0.5, 1e-11, 50);
  o.max_newton = 30;
  return o;
}

// Liouville: the product of the multipliers is exp(integral of the trace of df/dy), here
// mu (1 - x^2) over the orbit (rectangle rule on a period: spectrally accurate).
double liouville(const problems::PeriodicOrbit& po, const core::VectorXd& x, double mu) {
  const auto pts = po.orbit(x, 4000);
  double s = 0.0;
  for (const auto& y : pts) s += mu * (1 - y[0] * y[0]);
  return std::exp(s * po.period(x) / static_cast<double>(pts.size()));
}

}  // namespace

TEST(Shooting, VanDerPolPeriodAndMultipliersMu1) {
  // Published high-precision period of the mu = 1 cycle: T = 6.663286859323 (e.g. Amore 2021,
  // arXiv:2111.12198); started from the harmonic guess x = 2 cos t.
  VanDerPol v;
  problems::PeriodicOrbit po(v, vdp_setup(simulation::Derivatives::sensitivities, 1e-12));
  po.set_state_scale({2.0, 2.0});
  po.set_scales(2 * pi, 1.0);
  const core::VectorXd x0 = po.pack({{0.0, 2.0}}, 2 * pi, 1.0);
  const core::Correction c = core::correct(po, x0, po.ip(), tight());
  ASSERT_TRUE(c.ok);
  EXPECT_NEAR(po.period(c.x), 6.663286859323, 2e-9);
  const core::Spectrum s = problems::floquet_spectrum(po.monodromy(c.x), true);
  ASSERT_EQ(s.values.size(), 1u);
  EXPECT_TRUE(test::near_rel(s.values[0].real(), liouville(po, c.x, 1.0), 1e-6));
  EXPECT_LT(s.diagnostics[1].second, 1e-7);  // trivial multiplier within 1e-7 of 1
  EXPECT_TRUE(s.stable());
  // The same period from a forward run's upward crossings (no shooting involved).
  simulation::Integrator in(v, 0.0, {0.5, 0.0}, {1e-12, 1e-14});
  in.advance(60 * 6.7);
  ASSERT_GT(v.crossings.size(), 20u);
  EXPECT_NEAR(v.crossings.back() - v.crossings[v.crossings.size() - 2], po.period(c.x), 1e-8);
}

// A branch point's recorded amplitudes come from the samples of the sensitivity run its
// monodromy took (FlowOptions::samples); they match those of a separate plain sampled run, and
// the integration's stops at the samples leave the monodromy as it is without them.
TEST(Shooting, ARecordedOrbitIsSampledByItsSensitivityRun) {
  VanDerPol v;
  problems::ShootingSetup sampled = vdp_setup(simulation::Derivatives::sensitivities, 1e-12);
  sampled.sample_sensitivity_runs = true;
  problems::PeriodicOrbit po(v, sampled);
  po.set_state_scale({2.0, 2.0});
  po.set_scales(2 * pi, 1.0);
  const core::Correction c = core::correct(po, po.pack({{0.0, 2.0}}, 2 * pi, 1.0), po.ip(), tight());
  ASSERT_TRUE(c.ok);
  const core::MatrixXd P = po.monodromy(c.x);  // a sampled sensitivity run: record() reuses it
  std::vector<double> from_sensitivities, from_plain;
  po.record(c.x, from_sensitivities);
  problems::PeriodicOrbit fresh(v, vdp_setup(simulation::Derivatives::sensitivities, 1e-12));
  fresh.set_state_scale({2.0, 2.0});
  fresh.record(c.x, from_plain);  // no flows at c.x yet: a plain sampled run of its own
  ASSERT_EQ(from_sensitivities.size(), from_plain.size());
  for (std::size_t i = 0; i < from_plain.size(); ++i)
    EXPECT_TRUE(test::near_rel(from_sensitivities[i], from_plain[i], 1e-9)) << "column " << i;
  // The cycle's amplitude, x_max = 2.00861986087484 (published high-precision value), to the
  // 256 samples' resolution of the peak (1e-4).
  EXPECT_TRUE(test::near_rel(from_plain[3], 2.00861986087484, 1e-4));
  simulation::FlowOptions o = po.setup().flow;
  v.set_continued(1.0);
  const simulation::Flow plain = simulation::flow(v, 0.0, po.segment_start(c.x, 0), po.period(c.x), o);
  EXPECT_LT((plain.Phi - P).cwiseAbs().maxCoeff(), 1e-8 * P.cwiseAbs().maxCoeff());
}

TEST(Shooting, VanDerPolStiffMu5ContinuedFromMu1) {
  // Continued in mu from 1 to 5 (the relaxation regime): the period at mu = 5 is the tabulated
  // 11.6122 (4 decimals in the literature) and equals a forward run's crossing interval to 1e-7.
  VanDerPol v;
  problems::PeriodicOrbit po(v, vdp_setup(simulation::Derivatives::sensitivities, 1e-11));
  po.set_state_scale({2.0, 4.0});
  po.set_scales(2 * pi, 1.0);
  core::Options o = core::Options::steps(0.05, 0.5, 1e-9, 200);
  o.monitors = {core::bound_monitor(po.ip(), 0.5, 5.0, "mu")};
  o.stability = nullptr;
  core::VectorXd dir = core::VectorXd::Zero(po.dim());
  dir(po.ip()) = 1;
  const core::Branch b = core::trace(po, po.pack({{0.0, 2.0}}, 2 * pi, 1.0), dir, o, po.ip());
  ASSERT_FALSE(b.points.empty());
  const core::VectorXd& end = b.points.back().x;
  ASSERT_NEAR(end(po.ip()), 5.0, 1e-9) << b.stop_reason;
  EXPECT_NEAR(po.period(end), 11.6122, 6e-5);
  v.mu = 5.0;
  v.crossings.clear();
  simulation::Integrator in(v, 0.0, {0.5, 0.0}, {1e-11, 1e-14});
  in.advance(25 * 11.7);
  ASSERT_GT(v.crossings.size(), 10u);
  EXPECT_NEAR(v.crossings.back() - v.crossings[v.crossings.size() - 2], po.period(end), 1e-7);
  // Liouville puts the other multiplier near exp(-87) (below the resolution of a double next
  // to the trivial 1): the cycle must come out strongly stable.
  const core::Spectrum s = problems::floquet_spectrum(po.monodromy(end), true);
  EXPECT_LT(liouville(po, end, 5.0), 1e-30);
  EXPECT_LT(std::abs(s.values[0]), 1e-9);
}

namespace {
model::Model coulomb_oscillator(double f) {
  io::CaseConfig cfg("", {"model.type=matrix", "model.V=1", "matrix.dofs=x", "matrix.M=1", "matrix.K=1",
                          "matrix.inputs=P", "matrix.B=1", "element.f.kind=coulomb", "element.f.c=1",
                          "element.f.b=1", "element.f.F0=" + fmt(f)});
  auto m = models::build_model(cfg);
  cfg.finish();
  return m;
}
}  // namespace

TEST(Shooting, DenHartogCoulombForcedOrbit) {
  // x'' + x + f sgn(x') = P cos(w t): Den Hartog's (1931) steady motion without stops has
  // X = P/|1 - w^2| sqrt(1 - S^2), S = f (1 - w^2) tan(pi/(2w)) / (P w) (derived for k = m = 1).
  const double f = 0.3, P = 1.0, w = 1.5;
  const double S = f * (1 - w * w) * std::tan(pi / (2 * w)) / (P * w);
  const double X = P / std::fabs(1 - w * w) * std::sqrt(1 - S * S);
  const model::Model m = coulomb_oscillator(f);
  const simulation::Input in{w, P, {}, nullptr};
  analysis::ShootOptions so;
  so.rtol = 1e-12;
  analysis::Shooter sh(m, so, &in, simulation::HybridOde::Continued::amplitude);
  model::VectorXcd X0(1);
  X0(0) = -X;  // above resonance the response is in anti-phase
  const auto x = sh.correct(sh.from_harmonic(X0, w, P));
  ASSERT_TRUE(x);
  std::vector<double> row;
  sh.orbit->record(*x, row);
  // Half peak-to-peak from 256 samples: the peak is found to (pi/256)^2/2 relative; the state at
  // the reversal is exact, so compare the largest |x| over a finely sampled period instead.
  double peak = 0.0;
  for (const auto& y : sh.orbit->orbit(*x, 20000)) peak = std::max(peak, std::fabs(y[0]));
  EXPECT_NEAR(peak, X, 1e-8);
  EXPECT_EQ(sh.ode.stuck_count(), 0);
  EXPECT_GE(sh.orbit->events_last(), 2);
}

TEST(Shooting, SensitivitiesAndDifferencesAgreeThroughEvents) {
  // The monodromy of the Table 2-1 wheelset's flange cycle at 140 ft/s (flange contact, lateral
  // stick-slip and yaw slider events every period) by CVODES sensitivities with saltation
  // matrices and by central differences of the flow: equal to 5e-6 of the largest entry.
  // Measured 1.4e-6 here, 2.5e-6 at 139.2 ft/s and below 1e-6 at 139.198: a floor that
  // difference steps from 1e-4 to 3e-6 do not lower, so not the differences' truncation.
  auto c = analysis::load_case(std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini");
  c.hunting->quiet = true;
  const auto df = analysis::trace_hunting(c.model, *c.hunting);
  analysis::ShootOptions so;
  so.rtol = 1e-12;
  analysis::Shooter sh(c.model, so, nullptr, simulation::HybridOde::Continued::parameter);
  const problems::LimitCycle lc(c.model, 0);
  const core::Row* start = nullptr;
  for (const auto* r : df.points())
    if (r->spectrum.stable() && (!start || std::fabs(r->x(lc.ip()) - 140) < std::fabs(start->x(lc.ip()) - 140))) start = r;
  ASSERT_TRUE(start);
  const auto x = sh.correct(sh.from_harmonic(lc.X(start->x), start->x(lc.iw()), 140.0));
  ASSERT_TRUE(x);
  ASSERT_GE(sh.orbit->events_last(), 6);
  const core::MatrixXd Ps = sh.orbit->monodromy(*x);
  problems::ShootingSetup s = sh.orbit->setup();
  s.flow.derivatives = simulation::Derivatives::differences;
  s.flow.difference_step = 3e-5;
  problems::PeriodicOrbit fd(sh.ode, s);
  fd.set_state_scale(sh.orbit->state_scale());  // difference steps 3e-5 of each state's size
  const core::MatrixXd Pd = fd.monodromy(*x);
  EXPECT_LT((Ps - Pd).cwiseAbs().maxCoeff(), 5e-6 * Ps.cwiseAbs().maxCoeff()) << Ps << "\n\n" << Pd;
}

TEST(Shooting, AdamsAndBdfGiveTheSameFlangeCycle) {
  // [simulate] shoot_method = adams: the Table 2-1 wheelset's flange cycle at 140 ft/s by
  // CVODES's Adams method against BDF (two integrators): the same period to 1e-8, the same start
  // state to 1e-6 of its size and the same multipliers to 2e-5 (0.24520 against 0.24519; Adams's
  // trivial multiplier is the less accurate of the two at rtol 1e-10).
  auto c = analysis::load_case(std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini",
                               {"simulate.shoot_method=adams"});
  ASSERT_TRUE(c.sim.shoot_adams);
  c.hunting->quiet = true;
  const auto df = analysis::trace_hunting(c.model, *c.hunting);
  const problems::LimitCycle lc(c.model, 0);
  const core::Row* start = nullptr;
  for (const auto* r : df.points())
    if (r->spectrum.stable() && (!start || std::fabs(r->x(lc.ip()) - 140) < std::fabs(start->x(lc.ip()) - 140))) start = r;
  ASSERT_TRUE(start);
  core::VectorXd x[2];
  core::MatrixXd P[2];
  for (const bool adams : {false, true}) {
    analysis::ShootOptions so;
    so.adams = adams;
    analysis::Shooter sh(c.model, so, nullptr, simulation::HybridOde::Continued::parameter);
    const auto xc = sh.correct(sh.from_harmonic(lc.X(start->x), start->x(lc.iw()), 140.0));
    ASSERT_TRUE(xc) << (adams ? "adams" : "bdf");
    x[adams] = *xc;
    P[adams] = sh.orbit->monodromy(*xc);
  }
  const int iT = static_cast<int>(x[0].size()) - 2;  // unknowns: states, period, speed
  EXPECT_NEAR(x[1](iT), x[0](iT), 1e-8 * x[0](iT));
  EXPECT_LT((x[1] - x[0]).head(iT).cwiseAbs().maxCoeff(), 1e-6 * x[0].head(iT).cwiseAbs().maxCoeff());
  // The multipliers, sorted by modulus (the trivial one among them).
  std::vector<double> mod[2];
  for (int k = 0; k < 2; ++k) {
    const Eigen::VectorXcd ev = Eigen::EigenSolver<core::MatrixXd>(P[k], false).eigenvalues();
    for (int i = 0; i < ev.size(); ++i) mod[k].push_back(std::abs(ev(i)));
    std::sort(mod[k].begin(), mod[k].end());
  }
  for (std::size_t i = 0; i < mod[0].size(); ++i) EXPECT_NEAR(mod[1][i], mod[0][i], 2e-5) << i;  // 1.0e-5 measured
  EXPECT_NEAR(mod[1].back(), 1.0, 1e-5);  // the trivial multiplier: 4.7e-6 off (BDF 5.9e-7)
}

namespace {
// Largest |y_w| over the last two periods of a fixed-speed run of `seconds` from y0.
double late_amplitude(const model::Model& m, double V, const std::vector<double>& y0, double seconds, double T) {
  simulation::HybridOde ode(m);
  ode.set_parameter(V);
  simulation::Integrator in(ode, 0.0, y0, {1e-9, 1e-12});
  in.advance(seconds - 2 * T);
  double A = 0.0;
  for (int k = 1; k <= 200; ++k) {
    in.advance(seconds - 2 * T + k * 2 * T / 200);
    A = std::max(A, std::fabs(in.y()[0]));
  }
  return A;
}
}  // namespace

TEST(Validation, ShootWheelsetFoldBracketedBySimulation) {
  // The exact fold of the Table 2-1 wheelset's flange cycle (continuation of exact orbits)
  // against two event-driven fixed-speed runs 0.1 % either side, started on the fold orbit:
  // below it the motion leaves the flange (decays), above it stays on the flange cycle. Near the
  // fold the drift is slow, so the runs last 400 s.
  auto c = analysis::load_case(std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini");
  c.hunting->quiet = true;
  const auto df = analysis::trace_hunting(c.model, *c.hunting);
  analysis::HuntingOptions ho = *c.hunting;
  ho.A_min = 0.02, ho.A_max = 0.035;  // just the part of the branch around the fold
  analysis::ShootOptions so;
  so.quiet = true;
  const auto r = analysis::shoot_hunting(c.model, ho, df, so);
  const auto folds = r.rows_of(core::SpecialKind::fold);
  ASSERT_EQ(folds.size(), 1u);
  const double Vf = r.number("exact_critical_speed");
  EXPECT_EQ(folds[0]->values[0], Vf);
  analysis::Shooter sh(c.model, so, nullptr, simulation::HybridOde::Continued::parameter);
  const auto y0 = sh.orbit->segment_start(folds[0]->x, 0);
  const double T = folds[0]->values[1];
  const double below = late_amplitude(c.model, 0.999 * Vf, y0, 400.0, T);
  const double above = late_amplitude(c.model, 1.001 * Vf, y0, 400.0, T);
  const double delta_R = 0.03;  // flange clearance (ft)
  EXPECT_LT(below, 0.9 * delta_R) << "at " << 0.999 * Vf << " ft/s";
  EXPECT_GT(above, delta_R) << "at " << 1.001 * Vf << " ft/s";
  // The DF fold lies above the exact one (the DF's known bias for this case, about 1.8 %).
  EXPECT_GT(r.number("df_critical_speed"), Vf);
}

TEST(Shooting, MultipleShootingFindsTheSamePublishedPeriod) {
  // Four segments (the unknowns are four states on the orbit) converge to the published
  // mu = 1 period too, and the product of the segments' transition matrices has the same
  // Liouville multiplier.
  VanDerPol v;
  problems::ShootingSetup s = vdp_setup(simulation::Derivatives::sensitivities, 1e-12);
  s.segments = 4;
  problems::PeriodicOrbit po(v, s);
  po.set_state_scale({2.0, 2.0});
  po.set_scales(2 * pi, 1.0);
  std::vector<std::vector<double>> starts;
  for (int m = 0; m < 4; ++m) starts.push_back({2.0 * std::sin(m * pi / 2), 2.0 * std::cos(m * pi / 2)});  // x = 2 sin t
  const core::Correction c = core::correct(po, po.pack(starts, 2 * pi, 1.0), po.ip(), tight());
  ASSERT_TRUE(c.ok);
  EXPECT_NEAR(po.period(c.x), 6.663286859323, 2e-9);
  const core::Spectrum sp = problems::floquet_spectrum(po.monodromy(c.x), true);
  EXPECT_TRUE(test::near_rel(sp.values[0].real(), liouville(po, c.x, 1.0), 1e-6));
}

TEST(Shooting, ANonConvergingStartStopsTheBranchWithItsReason) {
  // A Van der Pol guess with a negative period cannot converge: the branch is empty and says why.
  VanDerPol v;
  problems::PeriodicOrbit po(v, vdp_setup(simulation::Derivatives::sensitivities, 1e-10));
  core::VectorXd dir = core::VectorXd::Zero(po.dim());
  dir(po.ip()) = 1;
  const core::Branch b = core::trace(po, po.pack({{0.0, 2.0}}, -1.0, 1.0), dir, tight(), po.ip());
  EXPECT_TRUE(b.points.empty());
  EXPECT_NE(b.stop_reason.find("did not converge"), std::string::npos) << b.stop_reason;
  EXPECT_NE(b.stop_reason.find("period"), std::string::npos) << b.stop_reason;
}

// The hardening Duffing oscillator's exact folds (shoot on its case) against an independent
// method, harmonic balance at H = 7 (test_harmonic_balance: 1.40359820 and 1.21644313, which
// H = 5 gives to 1e-8). A fold located from a quasi-Newton iterate that failed once stopped at
// the last converged one, 1.4e-6 off: every location iterate must converge.
TEST(Shooting, TheHardeningDuffingFoldsEqualHighOrderHarmonicBalance) {
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / ("dfcont_shoot_duffing_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string c = std::string(DFCONT_SOURCE_DIR) + "/cases/duffing_hardening.ini";
  ASSERT_EQ(dfcont::test::cli("shoot " + c + " --quiet --out " + out.string()), 0);
  std::ifstream in(out / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  std::vector<double> folds;
  for (const auto& s : summary.at("special_points"))
    if (s.at("kind") == "fold") folds.push_back(s.at("values").at("omega").get<double>());
  std::sort(folds.begin(), folds.end());
  ASSERT_EQ(folds.size(), 2u);
  EXPECT_NEAR(folds[0], 1.21644313, 1e-7);
  EXPECT_NEAR(folds[1], 1.40359820, 1e-7);
  fs::remove_all(out);
}

TEST(Shooting, CaseKeysSetTheToleranceAndBudgetOfTheExactOrbits) {
  // [simulate] shoot_rtol and shoot_max_points are what shoot (and validate) use unless the
  // command line says otherwise: a budget of 3 orbits gives a branch of at most 3 rows that says
  // it stopped on its budget; a tolerance out of range is refused, naming the key.
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / ("dfcont_shoot_keys_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string c = std::string(DFCONT_SOURCE_DIR) + "/cases/duffing_hardening.ini";
  ASSERT_EQ(dfcont::test::cli("shoot " + c + " --quiet --set simulate.shoot_max_points=3 --out " + out.string()), 0);
  std::ifstream in(out / "summary.json");
  std::stringstream json;
  json << in.rdbuf();
  EXPECT_NE(json.str().find("point budget reached (3 points)"), std::string::npos);
  std::string err;
  EXPECT_EQ(dfcont::test::cli("shoot " + c + " --set simulate.shoot_rtol=0.1 --out " + out.string() + "_bad", &err), 2);
  EXPECT_NE(err.find("simulate.shoot_rtol"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out.string() + "_bad"));
  for (const char* bad : {"--rtol 1", "--max-points 0"}) {
    EXPECT_EQ(dfcont::test::cli("shoot " + c + " " + bad + " --out " + out.string() + "_bad", &err), 2) << bad;
    EXPECT_NE(err.find(std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(out.string() + "_bad")) << bad << " left an output directory";
  }
  fs::remove_all(out);
}
