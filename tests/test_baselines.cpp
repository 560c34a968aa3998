// The seed's baseline solvers against the continued DF branch (the product's answer).
#include "dfcont/analysis/hunting.hpp"
#include "dfcont/baselines/limcy.hpp"
#include "test_util.hpp"

using namespace dfcont;

TEST(Baselines, LimcyPatternSearchLandsOnTheContinuedBranch) {
  // Seed 4-4 (OBJ) + 4-6 (eigenvector check) at fixed A, started 3-10 % off the branch point.
  auto L = analysis::load_hunting_case(std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini");
  L.options.quiet = true;
  const auto r = analysis::trace_hunting(L.model, L.options);
  int checked = 0;
  for (std::size_t i = 0; i < r.points.size(); i += 9) {
    const auto& pt = r.points[i];
    if (pt.A > 0.1) continue;
    const double B = std::abs(pt.X(1));
    const auto s = baselines::limcy(L.model, 0, pt.A, 1.03 * pt.p, 0.97 * pt.w, {pt.A, 1.1 * B});
    ASSERT_TRUE(s.ok) << "A = " << pt.A << ": " << s.why;
    EXPECT_TRUE(test::near_rel(s.p, pt.p, 1e-6)) << "A = " << pt.A;
    EXPECT_TRUE(test::near_rel(s.w, pt.w, 1e-6)) << "A = " << pt.A;
    EXPECT_TRUE(test::near_rel(s.amplitudes[1], B, 1e-5)) << "A = " << pt.A;
    ++checked;
  }
  EXPECT_GE(checked, 5);
}

TEST(Baselines, LimcyNeedsSingleDofElements) {
  auto L = analysis::load_hunting_case(std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini");
  L.model.elements[0].c[1] = 0.5;
  EXPECT_TRUE(test::throws_with([&] { baselines::limcy(L.model, 0, 0.01, 130, 13, {0.01, 0.001}); },
                                {"LIMCY", "flange", "exactly one DOF"}));
}
