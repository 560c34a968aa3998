// Every shipped case against the values recorded before the core refactor (issue 10): folds,
// critical speeds, cusps, sigmas and every branch point. The reference file was written by the
// analyses of commit f1435ac (the last commit before the refactor), at full precision; it is an
// independent run of the old code, so a change of the core that moves a result fails here.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "dfcont/analysis/case.hpp"
#include "test_util.hpp"

namespace {

using namespace dfcont;

// golden[case][key] = rows of numbers in file order; `word` is a leading word of the row (the
// kind of a forced fold: fold, jump_up, jump_down).
struct GoldenRow : std::vector<double> {
  std::string word;
};
using Golden = std::map<std::string, std::map<std::string, std::vector<GoldenRow>>>;

const Golden& golden() {
  static const Golden g = [] {
    Golden out;
    std::ifstream in(std::string(DFCONT_TEST_DATA) + "/golden/outputs_f1435ac.txt");
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string c, key;
      ls >> c >> key;
      GoldenRow row;
      if (key == "forced.fold") ls >> row.word;
      for (double d; ls >> d;) row.push_back(d);
      out[c][key].push_back(row);
    }
    return out;
  }();
  return g;
}

const std::vector<GoldenRow>& rows(const std::string& c, const std::string& key) {
  static const std::vector<GoldenRow> none;
  const auto& g = golden();
  const auto i = g.find(c);
  if (i == g.end()) return none;
  const auto j = i->second.find(key);
  return j == i->second.end() ? none : j->second;
}

constexpr double kRel = 1e-10;

std::string path(const std::string& c) { return std::string(DFCONT_SOURCE_DIR) + "/cases/" + c + ".ini"; }

class HuntingGolden : public ::testing::TestWithParam<const char*> {};

// Critical speeds and folds of a locus against the reference.
void expect_folds(const std::string& c, const core::BranchRecord& r, const std::string& p) {
  const double lin = rows(c, "hunting.linear_critical")[0][0];  // 0: none found (Rayleigh is unstable at every zeta > 0)
  if (lin == 0.0) EXPECT_FALSE(r.result("linear_critical_speed")->value.has_value());
  else EXPECT_TRUE(test::near_rel(r.number("linear_critical_speed"), lin, kRel));
  // The reference's nonlinear_critical is the lowest parameter of any cycle: a critical speed
  // except where the locus runs into a bound (Rayleigh: p_min), which now gives none.
  const double lowest = rows(c, "hunting.nonlinear_critical")[0][0];
  EXPECT_TRUE(test::near_rel(r.number("lowest_cycle_speed"), lowest, kRel));
  if (c == "rayleigh") EXPECT_FALSE(r.result("nonlinear_critical_speed")->value.has_value());
  else EXPECT_TRUE(test::near_rel(r.number("nonlinear_critical_speed"), lowest, kRel));
  const auto folds = r.rows_of(core::SpecialKind::fold);
  const auto& gf = rows(c, "hunting.fold");
  ASSERT_EQ(folds.size(), gf.size());
  for (std::size_t i = 0; i < gf.size(); ++i) {
    EXPECT_TRUE(test::near_rel(folds[i]->values[r.column(p)], gf[i][0], kRel)) << c << " fold " << i;
    EXPECT_TRUE(test::near_rel(folds[i]->values[r.column("amplitude")], gf[i][1], kRel)) << c << " fold " << i;
    EXPECT_TRUE(test::near_rel(folds[i]->values[r.column("omega")], gf[i][2], kRel)) << c << " fold " << i;
  }
}

// The default steps (sized by the tangent's turn) reach the same folds and critical speeds by
// other points; the fixed steps, which the reference was traced with, reach every point.
TEST_P(HuntingGolden, FoldsCriticalSpeedsAndEveryPoint) {
  const std::string c = GetParam();
  ASSERT_FALSE(rows(c, "hunting.point").empty()) << "no reference for " << c;
  auto hc = analysis::load_hunting_case(path(c));
  hc.options.quiet = true;
  const std::string p = hc.model.parameter();
  expect_folds(c, analysis::trace_hunting(hc.model, hc.options), p);
  hc.options.turn_steps = false;
  const core::BranchRecord r = analysis::trace_hunting(hc.model, hc.options);
  expect_folds(c, r, p);
  const auto pts = r.points();
  const auto& gp = rows(c, "hunting.point");
  ASSERT_EQ(pts.size(), gp.size());
  for (std::size_t i = 0; i < gp.size(); ++i) {
    EXPECT_EQ(pts[i]->branch, static_cast<int>(gp[i][0])) << i;
    EXPECT_TRUE(test::near_rel(pts[i]->values[r.column(p)], gp[i][1], kRel)) << c << " point " << i;
    EXPECT_TRUE(test::near_rel(pts[i]->values[r.column("amplitude")], gp[i][2], kRel)) << c << " point " << i;
    EXPECT_TRUE(test::near_rel(pts[i]->values[r.column("omega")], gp[i][3], kRel)) << c << " point " << i;
    EXPECT_EQ(pts[i]->spectrum.stable(), gp[i][4] != 0.0) << c << " point " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedCases, HuntingGolden,
                         ::testing::Values("wheelset_deadband", "wheelset_deadband_sec422", "wheelset_geometry",
                                           "rayleigh", "matrix_wheelset"));

class ForcedGolden : public ::testing::TestWithParam<const char*> {};

TEST_P(ForcedGolden, JumpsAndEveryPoint) {
  const std::string c = GetParam();
  ASSERT_FALSE(rows(c, "forced.point").empty()) << "no reference for " << c;
  auto fc = analysis::load_forced_case(path(c));
  fc.options.quiet = true;
  const core::BranchRecord r = analysis::trace_forced(fc.model, fc.options);
  const auto& gf = rows(c, "forced.fold");
  ASSERT_EQ(r.specials.size() - r.rows_of(core::SpecialKind::stability_change).size() -
                r.rows_of(core::SpecialKind::bound).size(),
            gf.size());
  std::size_t k = 0;
  for (const auto& s : r.specials) {
    if (s.kind == core::SpecialKind::stability_change || s.kind == core::SpecialKind::bound) continue;
    EXPECT_EQ(core::kind_name(s.kind), gf[k].word) << c << " fold " << k;
    EXPECT_TRUE(test::near_rel(r.value(s.row, "omega"), gf[k][0], kRel)) << c << " fold " << k;
    EXPECT_TRUE(test::near_rel(r.value(s.row, "input_amplitude"), gf[k][1], kRel));
    EXPECT_TRUE(test::near_rel(r.value(s.row, "amplitude"), gf[k][2], kRel));
    if (gf[k].word != "fold") {
      EXPECT_TRUE(test::near_rel(s.values.at(0).second, gf[k][3], kRel));
    }
    ++k;
  }
  const auto pts = r.points();
  const auto& gp = rows(c, "forced.point");
  ASSERT_EQ(pts.size(), gp.size());
  for (std::size_t i = 0; i < gp.size(); ++i) {
    EXPECT_EQ(pts[i]->branch, static_cast<int>(gp[i][0])) << i;
    EXPECT_TRUE(test::near_rel(pts[i]->values[r.column("omega")], gp[i][1], kRel)) << c << " point " << i;
    EXPECT_TRUE(test::near_rel(pts[i]->values[r.column("input_amplitude")], gp[i][2], kRel)) << c << " point " << i;
    EXPECT_TRUE(test::near_rel(pts[i]->values[r.column("amplitude")], gp[i][3], kRel)) << c << " point " << i;
    EXPECT_EQ(pts[i]->spectrum.stable(), gp[i][4] != 0.0) << c << " point " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedCases, ForcedGolden,
                         ::testing::Values("duffing_hardening", "duffing_softening", "wheelset_forced",
                                           "wheelset_forced_geometry"));

TEST(Golden, ForcedFoldCurveAndCusp) {
  // The fold curve is now the core's generic fold-augmented problem (determinant of the Jacobian
  // without the frequency column, from central differences of the problem's own residual instead
  // of the old hand-made Jacobian of X): the cusp agrees to 1e-10 and every curve point to 1e-7.
  auto fc = analysis::load_forced_case(path("duffing_hardening"));
  fc.options.quiet = true;
  const core::BranchRecord r = analysis::fold_curve(fc.model, fc.options);
  const auto& cusp = rows("duffing_hardening", "forced.cusp")[0];
  EXPECT_TRUE(test::near_rel(r.number("cusp_frequency"), cusp[0], kRel));
  EXPECT_TRUE(test::near_rel(r.number("cusp_input_amplitude"), cusp[1], kRel));
  constexpr double kCurve = 1e-7;
  const auto pts = r.points();
  const auto& gp = rows("duffing_hardening", "forced.fold_curve");
  ASSERT_EQ(pts.size(), gp.size());
  for (std::size_t i = 0; i < gp.size(); ++i) {
    EXPECT_TRUE(test::near_rel(pts[i]->values[r.column("omega")], gp[i][0], kCurve)) << i;
    EXPECT_TRUE(test::near_rel(pts[i]->values[r.column("input_amplitude")], gp[i][1], kCurve)) << i;
    EXPECT_TRUE(test::near_rel(pts[i]->values[r.column("amplitude")], gp[i][2], kCurve)) << i;
  }
}

TEST(Golden, RandomSigmasAndSweep) {
  for (const char* c : {"random_duffing", "wheelset_random", "wheelset_random_erri"}) {
    const auto cs = analysis::load_case(path(c));
    const auto r = analysis::random_response(cs.model, *cs.random);
    for (const auto& g : rows(c, "random.sigma_frequency"))
      EXPECT_TRUE(test::near_rel(r.frequency.sigma(static_cast<int>(g[0])), g[1], kRel)) << c;
    for (const auto& g : rows(c, "random.sigma_lyapunov"))
      EXPECT_TRUE(test::near_rel(r.lyapunov.sigma(static_cast<int>(g[0])), g[1], kRel)) << c;
    for (const auto& g : rows(c, "random.rms_q"))
      EXPECT_TRUE(test::near_rel(r.stats.rms_q(static_cast<int>(g[0])), g[1], kRel)) << c;
  }
  const auto cs = analysis::load_case(path("wheelset_random"));
  const core::BranchRecord b = analysis::random_branch(cs.model, *cs.random, 20, 120);
  const auto pts = b.points();
  const auto& gp = rows("wheelset_random", "random.sweep");
  ASSERT_EQ(pts.size(), gp.size());
  for (std::size_t i = 0; i < gp.size(); ++i)
    for (std::size_t j = 0; j < gp[i].size(); ++j)
      EXPECT_TRUE(test::near_rel(pts[i]->values[j], gp[i][j], kRel)) << "sweep point " << i << " column " << j;
}

}  // namespace
