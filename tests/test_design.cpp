// Design optimisation on the hunting fold surface: Ipopt's optimum against the best point of a
// grid of traced loci (a different method: whole loci at fixed parameters), its KKT conditions,
// and the fold-augmented problem in two parameters against central differences.
#include <algorithm>
#include <cmath>
#include <future>
#include <limits>

#include "dfcont/analysis/design.hpp"
#include "dfcont/core/fold_problem.hpp"
#include "test_util.hpp"

using namespace dfcont;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

analysis::HuntingCase wheelset() {
  // The Table 2-1 wheelset traced to A = 0.05 ft: past the flange fold (A = 0.03 ft), which is
  // all the nonlinear critical speed needs, and a quarter of the full locus's cost.
  auto hc = analysis::load_hunting_case(std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini", {"A_max=0.05"});
  hc.options.quiet = true;
  return hc;
}

analysis::DesignOptions design(const std::string& constraints) {
  analysis::DesignOptions d;
  d.vary = analysis::parse_vary_list("K_psi=[50000,300000], K_y=[5000,40000]", "test");
  d.constraints = analysis::parse_constraint_list(constraints, "test");
  d.quiet = true;
  return d;
}

// Nonlinear critical speed and the frequency at the lowest fold of the locus traced at (K_psi, K_y).
struct GridPoint {
  double kpsi, ky, v, f;
};
GridPoint traced(const analysis::HuntingCase& hc, double kpsi, double ky) {
  const model::Model m = hc.model.with("K_psi", kpsi).with("K_y", ky);
  const core::BranchRecord r = analysis::trace_hunting(m, hc.options);
  const core::Row* fold = analysis::lowest_fold(r, m);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {kpsi, ky, r.number("nonlinear_critical_speed"), fold ? fold->values[static_cast<std::size_t>(r.column("frequency_hz"))] : nan};
}

}  // namespace

TEST(Design, ParsesVaryAndConstraints) {
  const auto v = analysis::parse_vary(" K_psi = [50000, 3e5] ", "test");
  EXPECT_EQ(v.name, "K_psi");
  EXPECT_EQ(v.lo, 50000.0);
  EXPECT_EQ(v.hi, 3e5);
  EXPECT_EQ(analysis::parse_vary("K_y=1,2", "test").hi, 2.0);  // brackets optional
  const auto list = analysis::parse_vary_list("a=[1,2], b=[3,4]", "test");
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[1].lo, 3.0);
  EXPECT_TRUE(test::throws_with([] { analysis::parse_vary("K_psi=[2,1]", "--vary"); }, {"--vary", "below"}));
  EXPECT_TRUE(test::throws_with([] { analysis::parse_vary("K_psi", "--vary"); }, {"NAME=[LO,HI]"}));
  EXPECT_TRUE(test::throws_with([] { analysis::parse_vary("2k=[1,2]", "--vary"); }, {"not a parameter name"}));
  EXPECT_TRUE(test::throws_with([] { analysis::parse_vary_list("a=[1,2], a=[3,4]", "--vary"); }, {"twice"}));

  const auto le = analysis::parse_constraint("frequency_hz <= 3", "test");
  EXPECT_EQ(le.expression, "frequency_hz");
  EXPECT_EQ(le.hi, 3.0);
  EXPECT_TRUE(std::isinf(le.lo) && le.lo < 0);
  const auto ge = analysis::parse_constraint("0.1 * W / K_y >= 0.05", "test");
  EXPECT_EQ(ge.expression, "0.1 * W / K_y");
  EXPECT_EQ(ge.lo, 0.05);
  EXPECT_TRUE(std::isinf(ge.hi));
  const auto both = analysis::parse_constraint("1 <= amplitude * 100 <= 4", "test");
  EXPECT_EQ(both.lo, 1.0);
  EXPECT_EQ(both.hi, 4.0);
  const auto mirrored = analysis::parse_constraint("3 >= frequency_hz", "test");
  EXPECT_EQ(mirrored.hi, 3.0);
  EXPECT_EQ(analysis::parse_constraint_list("a <= 1; b >= 2", "test").size(), 2u);
  EXPECT_TRUE(test::throws_with([] { analysis::parse_constraint("a < 3", "--constraint"); }, {"--constraint", "EXPR <= VALUE"}));
  EXPECT_TRUE(test::throws_with([] { analysis::parse_constraint("a <= b", "--constraint"); }, {"must be a number"}));
  EXPECT_TRUE(test::throws_with([] { analysis::parse_constraint("a <= 3 >= 1", "--constraint"); }, {"EXPR <= VALUE"}));
  EXPECT_TRUE(test::throws_with([] { analysis::parse_constraint("4 <= a <= 3", "--constraint"); }, {"below"}));
}

TEST(Design, FoldSurfaceJacobianMatchesDifferences) {
  // The fold problem in (K_psi, K_y): F = 0 at the start fold, and off it (amplitude 0.032 ft,
  // clear of the flange kink at 0.03 ft that the fold sits 1e-6 above) its mixed
  // analytic/difference Jacobian equals a central difference of the whole residual.
  const auto hc = wheelset();
  const core::BranchRecord r = analysis::trace_hunting(hc.model, hc.options);
  const core::Row* fold = analysis::lowest_fold(r, hc.model);
  ASSERT_NE(fold, nullptr);
  problems::LimitCycle lc(hc.model, hc.options.ref_dof);
  lc.set_reference(fold->x);
  core::FoldProblem fp(lc, lc.ip(), std::vector<std::string>{"K_psi", "K_y"}, {"ft lb/rad", "lb/ft"});
  EXPECT_EQ(fp.dim(), lc.dim() + 2);
  EXPECT_EQ(fp.equations(), lc.dim());
  VectorXd x = fp.start(fold->x);
  fp.set_reference(x);
  VectorXd F;
  fp.residual(x, F);
  EXPECT_LT(F.lpNorm<Eigen::Infinity>(), 1e-6);  // the fold monitor locates folds to ~1e-8 in speed
  x(lc.iA()) = 0.032;
  MatrixXd J, Jd(fp.equations(), fp.dim());
  ASSERT_TRUE(fp.jacobian(x, J));
  const VectorXd s = fp.scale();
  for (int j = 0; j < fp.dim(); ++j) {
    const double h = 1e-6 * s(j);
    VectorXd xp = x, xm = x, Fp, Fm;
    xp(j) += h, xm(j) -= h;
    fp.residual(xp, Fp);
    fp.residual(xm, Fm);
    Jd.col(j) = (Fp - Fm) / (2 * h);
  }
  for (int j = 0; j < fp.dim(); ++j)
    EXPECT_LT((J.col(j) - Jd.col(j)).norm() * s(j), 1e-5 * std::max(1.0, Jd.col(j).norm() * s(j))) << "column " << j;
  EXPECT_TRUE(test::throws_with([&] { core::trace(fp, x, VectorXd::Ones(fp.dim()), core::Options{}, 0); }, {"equations"}));
}

namespace {

// Ipopt's optimum over K_psi in [50000, 300000] ft lb/rad and K_y in [5000, 40000] lb/ft against a
// 26 x 11 grid of loci traced whole (a method independent of the fold surface): no feasible grid
// point beats it, and it beats the best one by at most the grid's resolution in speed there (the
// largest change to a neighbour); with `located`, it lies within one cell of that point. Also
// its KKT conditions at Ipopt's tolerance (1e-8; 10x for the differenced derivatives), and the
// locus retraced at the optimum has its lowest fold where Ipopt put it.
template <class Feasible>
void check_against_grid(const std::string& constraint, Feasible feasible, bool located) {
  const auto hc = wheelset();
  const core::BranchRecord r = analysis::optimize_design(hc.model, hc.options, design(constraint));
  ASSERT_EQ(r.result("status")->note, "ok: solved");
  const double V = r.number("nonlinear_critical_speed"), kpsi = r.number("K_psi"), ky = r.number("K_y");
  EXPECT_LT(r.number("kkt_stationarity"), 1e-7);
  EXPECT_LT(r.number("kkt_feasibility"), 1e-7);
  EXPECT_LT(r.number("kkt_complementarity"), 1e-7);
  EXPECT_EQ(r.number("kkt_multiplier_sign"), 0.0);
  EXPECT_LT(r.number("retrace_relative_difference"), 1e-6);

  constexpr int nk = 26, ny = 11;
  const double dk = 250000.0 / (nk - 1), dy = 35000.0 / (ny - 1);
  std::vector<GridPoint> grid(nk * ny);
  auto run = [&](int from, int step) {
    for (int i = from; i < nk * ny; i += step) grid[i] = traced(hc, 50000 + dk * (i / ny), 5000 + dy * (i % ny));
  };
  auto other = std::async(std::launch::async, run, 1, 2);
  run(0, 2);
  other.get();
  int best = -1;
  for (int i = 0; i < nk * ny; ++i)
    if (feasible(grid[i]) && (best < 0 || grid[i].v > grid[best].v)) best = i;
  ASSERT_GE(best, 0);
  const GridPoint& g = grid[best];
  EXPECT_GE(V, g.v * (1 - 1e-7)) << "grid best " << g.v << " at " << g.kpsi << ", " << g.ky;
  double resolution = 0.0;
  const int bi = best / ny, bj = best % ny;
  for (int di = -1; di <= 1; ++di)
    for (int dj = -1; dj <= 1; ++dj)
      if (bi + di >= 0 && bi + di < nk && bj + dj >= 0 && bj + dj < ny)
        resolution = std::max(resolution, std::fabs(grid[(bi + di) * ny + bj + dj].v - g.v));
  EXPECT_GT(resolution, 0.0);
  EXPECT_LE(V - g.v, resolution) << "optimum " << V << ", grid best " << g.v;
  if (!located) return;
  EXPECT_LE(std::fabs(kpsi - g.kpsi), dk);
  EXPECT_LE(std::fabs(ky - g.ky), dy);
}

}  // namespace

TEST(Design, OptimumIsTheBestPointOfAFineGridAndMeetsKkt) {
  // A stiffness budget: the optimum is the vertex where the budget meets K_y's lower bound
  // (K_psi = 262500), between grid lines, and the grid's best point is next to it.
  check_against_grid("K_psi / 300000 + K_y / 40000 <= 1",
                     [](const GridPoint& g) { return g.kpsi / 300000 + g.ky / 40000 <= 1; }, true);
  // Hunting frequency at the fold at most 3 Hz: the fold's speed is nearly a function of its
  // frequency (a hunting wavelength that the stiffnesses barely change), so along the 3 Hz line
  // the speed varies by 0.3 ft/s and the grid's best point may sit anywhere near that line:
  // the value is checked, not the place.
  check_against_grid("frequency_hz <= 3", [](const GridPoint& g) { return g.f <= 3.0; }, false);
}

TEST(Design, WithoutConstraintsTheOptimumIsTheStiffestCorner) {
  // The flange fold's speed grows with both stiffnesses (the fold curves of `hunting
  // --two-parameter`), so the unconstrained maximum is the upper corner, both bounds active, and
  // equals the locus traced there.
  const auto hc = wheelset();
  const core::BranchRecord r = analysis::optimize_design(hc.model, hc.options, design(""));
  ASSERT_EQ(r.result("status")->note, "ok: solved");
  EXPECT_TRUE(test::near_rel(r.number("K_psi"), 300000.0, 1e-6));
  EXPECT_TRUE(test::near_rel(r.number("K_y"), 40000.0, 1e-6));
  EXPECT_EQ(r.result("active")->note, "K_psi upper bound; K_y upper bound");
  EXPECT_TRUE(test::near_rel(r.number("nonlinear_critical_speed"), traced(hc, 300000.0, 40000.0).v, 1e-6));
}

TEST(Design, BadRequestsNameTheProblem) {
  const auto hc = wheelset();
  auto d = design("");
  d.vary = analysis::parse_vary_list("V=[100,200]", "test");
  EXPECT_TRUE(test::throws_with([&] { analysis::optimize_design(hc.model, hc.options, d); }, {"'V'", "continuation parameter"}));
  d.vary = analysis::parse_vary_list("Kpsi=[1,2]", "test");
  EXPECT_TRUE(test::throws_with([&] { analysis::optimize_design(hc.model, hc.options, d); }, {"no parameter 'Kpsi'", "K_psi"}));
  d = design("freq <= 3");
  EXPECT_TRUE(test::throws_with([&] { analysis::optimize_design(hc.model, hc.options, d); }, {"freq <= 3"}));
  d.vary.clear();
  EXPECT_TRUE(test::throws_with([&] { analysis::optimize_design(hc.model, hc.options, d); }, {"nothing to vary"}));
}

TEST(Design, CliBadConstraintLeavesNoOutputDirectory) {
  // The constraint's names are known only once the fold problem exists: the error must still
  // come before any output is written.
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / ("dfcont_opt_bad_" + std::to_string(::getpid()));
  fs::remove_all(out);
  std::string err;
  EXPECT_EQ(test::cli("optimize " + std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini --constraint 'freq <= 3' --out " +
                          out.string(), &err),
            2);
  EXPECT_NE(err.find("freq <= 3"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out));
  // Infinite or NaN at the start design (issue 42: a segfault, rc 139): refused, naming it.
  for (const char* c : {"K_y / 0 <= 1", "sqrt(-K_y) <= 1"}) {
    EXPECT_EQ(test::cli("optimize " + std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini --constraint '" + c +
                            "' --quiet --out " + out.string(), &err),
              2)
        << c << ": " << err;
    EXPECT_NE(err.find(std::string("constraint '") + c + "'"), std::string::npos) << err;
    EXPECT_NE(err.find("not finite"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(out));
  }
}
