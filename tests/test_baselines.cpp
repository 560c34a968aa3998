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
  const auto P = test::points(r, "V");
  int checked = 0;
  for (std::size_t i = 0; i < P.size(); i += 9) {
    const auto& pt = P[i];
    if (pt.A > 0.1) continue;
    const double B = r.points()[i]->values[r.column("amp_psi_w")];
    const auto s = baselines::limcy(L.model, 0, pt.A, 1.03 * pt.x, 0.97 * pt.w, {pt.A, 1.1 * B});
    ASSERT_TRUE(s.ok) << "A = " << pt.A << ": " << s.why;
    EXPECT_TRUE(test::near_rel(s.p, pt.x, 1e-6)) << "A = " << pt.A;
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

#include "dfcont/analysis/forced.hpp"
#include "dfcont/baselines/seed_forced.hpp"

TEST(Baselines, SeedForcedIterationsAgreeWhereTheyConverge) {
  // Seed 6-5 and 6-12 stepped in frequency on the hardening Duffing case. Wherever they report
  // convergence the response satisfies the amplitude equation 3-57; away from resonance both
  // converge (the seed: "within 3 or 4 iterations" off resonance).
  auto fc = analysis::load_forced_case(std::string(DFCONT_SOURCE_DIR) + "/cases/duffing_hardening.ini");
  problems::ForcedResponse fr(fc.model, Eigen::VectorXcd::Ones(1), problems::Sweep::frequency, 0.5);
  std::vector<double> grid;
  for (int i = 0; i <= 140; ++i) grid.push_back(0.2 + 0.02 * i);
  for (auto method : {baselines::SeedForced::direct_substitution, baselines::SeedForced::approximate_newton}) {
    const auto s = baselines::seed_sweep(fr, grid, 0.5, method);
    for (std::size_t i = 0; i < s.w.size(); ++i) {
      if (!s.at[i].ok) continue;
      const double a = std::abs(s.at[i].X(0)), w = s.w[i], u = 1.0 - w * w + 0.075 * a * a;
      EXPECT_TRUE(test::near_rel(a * a * (u * u + 0.01 * w * w), 0.25, 1e-6)) << "w = " << w;
    }
    EXPECT_TRUE(s.at.front().ok);  // w = 0.2
    EXPECT_TRUE(s.at.back().ok);   // w = 3.0
    EXPECT_GT(s.converged, 50);
  }
}
