// Forced-response branches: Duffing folds (issue 4 reference values from the DF amplitude
// equation 3-57), slow-flow stability against the fold rule, the cusp against its closed form.
#include <cmath>

#include "dfcont/analysis/forced.hpp"
#include "dfcont/models/builtin_models.hpp"
#include "test_util.hpp"

using namespace dfcont;

namespace {
analysis::ForcedCase load(const std::string& name, std::vector<std::string> sets = {}) {
  auto fc = analysis::load_forced_case(std::string(DFCONT_SOURCE_DIR) + "/cases/" + name, sets);
  fc.options.quiet = true;
  return fc;
}
test::RowView fold(const core::BranchRecord& r, core::SpecialKind kind) {
  const auto f = test::specials(r, "omega", {kind});
  if (f.empty()) throw Error(std::string("no ") + core::kind_name(kind));
  return f.front();
}
std::vector<test::RowView> folds(const core::BranchRecord& r) {
  return test::specials(r, "omega", {core::SpecialKind::fold, core::SpecialKind::jump_up, core::SpecialKind::jump_down});
}
}  // namespace

TEST(Forced, DuffingHardeningJumps) {
  // Issue 4: DF folds 1.21609809 (A 1.53145402, jump up) and 1.40042939 (A 3.56058584, jump down).
  const auto fc = load("duffing_hardening.ini");
  const auto r = analysis::trace_forced(fc.model, fc.options);
  ASSERT_EQ(folds(r).size(), 2u);
  EXPECT_NEAR(fold(r, core::SpecialKind::jump_up).w, 1.21609809, 1e-8);
  EXPECT_NEAR(fold(r, core::SpecialKind::jump_up).A, 1.53145402, 1e-8);
  EXPECT_NEAR(fold(r, core::SpecialKind::jump_down).w, 1.40042939, 1e-8);
  EXPECT_NEAR(fold(r, core::SpecialKind::jump_down).A, 3.56058584, 1e-8);
  for (const auto& p : test::points(r, "omega")) EXPECT_LE(p.residual, 1e-12);
}

TEST(Forced, DuffingSofteningJumps) {
  // Issue 4: folds 0.85945160 and 0.89251353; the curve leans left, so the high fold jumps down.
  const auto fc = load("duffing_softening.ini");
  const auto r = analysis::trace_forced(fc.model, fc.options);
  ASSERT_EQ(folds(r).size(), 2u);
  EXPECT_NEAR(fold(r, core::SpecialKind::jump_down).w, 0.85945160, 1e-8);
  EXPECT_NEAR(fold(r, core::SpecialKind::jump_up).w, 0.89251353, 1e-8);
  EXPECT_GT(fold(r, core::SpecialKind::jump_down).A, fold(r, core::SpecialKind::jump_up).A);
}

TEST(Forced, PointsSatisfyTheAmplitudeEquation) {
  // Seed 3-57: a^2 [(k - m w^2 + 3/4 beta a^2)^2 + (c w)^2] = F0^2 at every branch point.
  const auto fc = load("duffing_hardening.ini");
  const auto r = analysis::trace_forced(fc.model, fc.options);
  for (const auto& p : test::points(r, "omega")) {
    const double a = p.A, w = p.w, u = 1.0 - w * w + 0.75 * 0.1 * a * a;
    EXPECT_TRUE(test::near_rel(a * a * (u * u + 0.01 * w * w), 0.25, 1e-10)) << "w = " << w;
  }
}

TEST(Forced, MiddleBranchUnstableAndStabilityFlipsAtFolds) {
  // Averaging theory: the middle branch of the S-curve is a saddle; stability changes exactly at
  // the folds in w (sign changes of dw/ds along the branch), and nowhere else.
  for (const char* name : {"duffing_hardening.ini", "duffing_softening.ini"}) {
    const auto fc = load(name);
    const auto r = analysis::trace_forced(fc.model, fc.options);
    const auto P = test::points(r, "omega");
    int flips = 0, turns = 0, unstable = 0;
    for (std::size_t i = 1; i < P.size(); ++i) {
      flips += P[i].stable != P[i - 1].stable;
      unstable += !P[i].stable;
      if (i + 1 < P.size()) turns += (P[i].w - P[i - 1].w) * (P[i + 1].w - P[i].w) < 0;
    }
    EXPECT_EQ(flips, 2) << name;
    EXPECT_EQ(turns, 2) << name;
    EXPECT_GT(unstable, 5) << name;
    // Every unstable point lies between the two fold frequencies (the middle branch).
    const auto F = folds(r);
    const double lo = std::min(F[0].w, F[1].w), hi = std::max(F[0].w, F[1].w);
    for (const auto& p : P)
      if (!p.stable) { EXPECT_TRUE(p.w >= lo - 1e-9 && p.w <= hi + 1e-9) << name << " w = " << p.w; }
    // The core locates each change of the slow-flow verdict on the branch: at the folds.
    const auto changes = test::specials(r, "omega", {core::SpecialKind::stability_change});
    ASSERT_EQ(changes.size(), 2u) << name;
    for (std::size_t k = 0; k < 2; ++k) EXPECT_TRUE(test::near_rel(changes[k].w, F[k].w, 1e-8)) << name;
  }
}

TEST(Forced, CuspOfTheHardeningCase) {
  // Closed form from 3-57: with G(s) = s[(u + q s)^2 + c^2 w^2] - F^2, s = a^2, u = k - m w^2,
  // q = 3 beta / 4, the cusp has G = G_s = G_ss = 0: u = -sqrt(3) c w, q s = 2 c w / sqrt(3), so
  // m w^2 - sqrt(3) c w - k = 0 and F^2 = 8 c^3 w^3 / (3 sqrt(3) q).
  const auto fc = load("duffing_hardening.ini");
  const auto c = analysis::fold_curve(fc.model, fc.options);
  const double cc = 0.1, q = 0.075, w = (std::sqrt(3.0) * cc + std::sqrt(3 * cc * cc + 4.0)) / 2.0;
  EXPECT_NEAR(c.number("cusp_frequency"), w, 1e-7);
  const double AR = c.number("cusp_input_amplitude");
  EXPECT_NEAR(AR, std::sqrt(8 * std::pow(cc * w, 3) / (3 * std::sqrt(3.0) * q)), 1e-7);
  EXPECT_NEAR(c.number("cusp_amplitude"), std::sqrt(2 * cc * w / (std::sqrt(3.0) * q)), 1e-6);
  // Both fold-curve branches end at the amplitude bound, above the cusp.
  for (const auto& p : test::points(c, "omega")) EXPECT_GE(p.AR, AR * (1 - 1e-9));
}

TEST(Forced, AmplitudeSweepMatchesTheFrequencySweep) {
  // At fixed w = 1.3 (inside the hysteresis interval) the amplitude sweep folds twice in A_R, and
  // at A_R = 0.5 it passes through three responses, as the frequency sweep does at w = 1.3.
  const auto fc = load("duffing_hardening.ini", {"sweep=amplitude", "frequency=1.3", "AR_max=1.0"});
  const auto r = analysis::trace_forced(fc.model, fc.options);
  EXPECT_EQ(folds(r).size(), 2u);
  int crossings = 0;
  const auto P = test::points(r, "omega");
  for (std::size_t i = 1; i < P.size(); ++i) crossings += (P[i].AR - 0.5) * (P[i - 1].AR - 0.5) <= 0;
  for (const auto& p : P) {  // 3-57 at each point's own input amplitude
    const double a = p.A, u = 1.0 - 1.69 + 0.075 * a * a;
    EXPECT_TRUE(test::near_rel(a * a * (u * u + 0.01 * 1.69), p.AR * p.AR, 1e-10));
  }
  EXPECT_EQ(crossings, 3);
}

TEST(Forced, BadInput) {
  EXPECT_TRUE(test::throws_with([] { load("duffing_hardening.ini", {"w_max=0.1"}); }, {"forced.w_max", "0.1"}));
  EXPECT_TRUE(test::throws_with([] { load("duffing_hardening.ini", {"amplitude=-1"}); }, {"forced.amplitude"}));
  EXPECT_TRUE(test::throws_with([] { load("duffing_hardening.ini", {"sweep=sideways"}); }, {"sideways"}));
  EXPECT_TRUE(test::throws_with([] { load("wheelset_deadband.ini"); }, {"forced"}));
}

TEST(Forced, AxleTimeDelaysShiftThePhase) {
  // Two identical oscillators, the second driven by the same input delayed by L/V (seed 2.7.5:
  // U_i = exp(-j w L_i / V)). Linear closed form: X_2 = X_1 exp(-j w L / V), |X| = 1/|k - w^2 + j c w|.
  io::CaseConfig cfg("", {"model.type=matrix", "model.V=50", "matrix.dofs=a, b", "matrix.M=1, 0; 0, 1",
                          "matrix.C=0.2, 0; 0, 0.2", "matrix.K=4, 0; 0, 4", "matrix.inputs=front, rear",
                          "matrix.B=1, 0; 0, 1", "matrix.lag=0, 25/V", "element.s.kind=cubic", "element.s.c=1, 0",
                          "element.s.b=1, 0", "element.s.beta=0", "forced.w_min=0.5", "forced.w_max=5",
                          "forced.amplitude=1"});
  auto m = models::build_model(cfg);
  auto o = analysis::ForcedOptions::read(cfg, m);
  cfg.finish();
  o.quiet = true;
  const auto r = analysis::trace_forced(m, o);
  const auto P = test::points(r, "omega");
  ASSERT_GT(P.size(), 20u);
  for (const auto& p : P) {
    const std::complex<double> h = 1.0 / std::complex<double>(4 - p.w * p.w, 0.2 * p.w);
    const std::complex<double> X0(p.unknowns(0), p.unknowns(1)), X1(p.unknowns(2), p.unknowns(3));
    EXPECT_TRUE(test::near_rel_c(X0, h, 1e-10)) << p.w;
    EXPECT_TRUE(test::near_rel_c(X1, h * std::exp(std::complex<double>(0, -p.w * 0.5)), 1e-10)) << p.w;
  }
}
