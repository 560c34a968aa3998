// Limit-cycle branches: Rayleigh (closed form), the Table 2-1 wheelset (published
// linear critical speed), Table 4-1 stability against the fold rule.
#include <cmath>
#include <filesystem>
#include <fstream>

#include "dfcont/analysis/hunting.hpp"
#include "dfcont/models/builtin_models.hpp"
#include "test_util.hpp"

using namespace dfcont;
using Eigen::VectorXd;

namespace {
std::string case_path(const std::string& name) { return std::string(DFCONT_SOURCE_DIR) + "/cases/" + name; }

analysis::HuntingCase load(const std::string& name, std::vector<std::string> sets = {}) {
  auto hc = analysis::load_hunting_case(case_path(name), sets);
  hc.options.quiet = true;
  return hc;
}
}  // namespace

TEST(Hunting, RayleighAmplitudeAndFrequencyForEveryZeta) {
  // Seed 3-48: the DF limit cycle has y' amplitude sqrt(4/(3 alpha)) and w = 1 for every zeta.
  for (double alpha : {1.0, 0.5}) {
    auto L = load("rayleigh.ini", {"alpha=" + fmt(alpha), "A_start=1.3"});
    const auto r = analysis::trace_hunting(L.model, L.options);
    ASSERT_GT(r.points.size(), 20u);
    for (const auto& p : r.points) {
      EXPECT_NEAR(p.w, 1.0, 1e-10) << p.p;
      EXPECT_TRUE(test::near_rel(p.A * p.w, std::sqrt(4.0 / (3.0 * alpha)), 1e-10)) << p.p;
      EXPECT_TRUE(p.stability.stable) << p.p;  // stable cycle (df-reference.md section 14)
    }
    EXPECT_NEAR(r.points.front().p, 0.1, 1e-12);
  }
}

TEST(Hunting, RayleighTable41Rates) {
  // df-reference.md section 14: zeta = 0.1, alpha = 1: Re lambda at A/A* = 1.01 is -0.00201,
  // at 0.99 +0.00199 (so d Re lambda / dA < 0: stable).
  auto L = load("rayleigh.ini");
  problems::LimitCycle lc(L.model, 0);
  const double As = std::sqrt(4.0 / 3.0);
  VectorXd x(3);
  x << 1.0, 0.1, As;
  const auto s = problems::table41_stability(lc, x, 0.01);
  EXPECT_NEAR(s.re_plus, -0.00201, 1e-5);
  EXPECT_NEAR(s.re_minus, 0.00199, 1e-5);
  EXPECT_TRUE(s.stable);
}

TEST(Hunting, TimeReversedRayleighIsUnstable) {
  // y'' + 2 zeta (1 - alpha y'^2) y' + y = 0 has an unstable cycle of the same amplitude (section 14):
  // the same model at negative weight, built here by flipping the signs of C and b.
  auto L = load("rayleigh.ini");
  L.model.C[0][0] = model::Affine(0, 2, 0);
  L.model.elements[0].b[0] = model::Affine(0, -2, 0);
  problems::LimitCycle lc(L.model, 0);
  VectorXd x(3);
  x << 1.0, 0.1, std::sqrt(4.0 / 3.0);
  EXPECT_FALSE(problems::table41_stability(lc, x).stable);
}

TEST(Hunting, WheelsetLinearCriticalSpeedTable21) {
  // Issue 3 / seed Table 2-1: slider stuck, no friction, flange open: 126.3 ft/s at 2.15 Hz
  // (Klingel wavelength 58.8 ft).
  auto L = load("wheelset_deadband.ini");
  const auto h = model::linear_hopf(L.model, 20, 400);
  ASSERT_TRUE(h.found);
  EXPECT_NEAR(h.p, 126.3, 0.05);
  EXPECT_NEAR(h.w / (2 * M_PI), 2.15, 0.005);
  EXPECT_NEAR(h.p / (h.w / (2 * M_PI)), 58.8, 0.05);
}

TEST(Hunting, WheelsetLocusFoldsAndStabilityChangeTogether) {
  for (const char* name : {"wheelset_deadband.ini", "wheelset_deadband_sec422.ini", "wheelset_geometry.ini"}) {
    auto L = load(name);
    const auto r = analysis::trace_hunting(L.model, L.options);
    ASSERT_TRUE(r.any) << name;
    ASSERT_FALSE(r.folds.empty()) << name;
    double amax = 0;
    for (const auto& p : r.points) {
      EXPECT_LE(p.residual, 1e-12) << name;  // every reported point converged
      amax = std::max(amax, p.A);
    }
    EXPECT_GE(amax, 0.999 * L.options.A_max) << name;  // traced to A_max (4x the flange clearance)
    // Stability flips exactly where a fold in speed lies: every flip between consecutive points
    // brackets a located fold, and every fold is bracketed by a flip.
    int flips = 0;
    for (std::size_t i = 1; i < r.points.size(); ++i) {
      const auto &a = r.points[i - 1], &b = r.points[i];
      if (a.branch != b.branch || a.stability.stable == b.stability.stable) continue;
      ++flips;
      bool bracketed = false;
      for (const auto& f : r.folds)
        bracketed = bracketed || (f.A >= std::min(a.A, b.A) - 1e-12 && f.A <= std::max(a.A, b.A) + 1e-12);
      EXPECT_TRUE(bracketed) << name << ": stability flips between V = " << a.p << " and " << b.p << " without a fold";
    }
    EXPECT_EQ(flips, static_cast<int>(r.folds.size())) << name;
    // Hunting form of the rule (df-reference.md section 14): stable cycles have dA/dV > 0.
    for (std::size_t i = 1; i < r.points.size(); ++i) {
      const auto &a = r.points[i - 1], &b = r.points[i];
      if (a.branch != b.branch || a.stability.stable != b.stability.stable) continue;
      const double slope = (b.A - a.A) * (b.p - a.p);
      if (std::fabs(b.p - a.p) > 1e-6 * b.p) {
        EXPECT_EQ(slope > 0, b.stability.stable) << name << " at " << b.p;
      }
    }
    EXPECT_GE(r.nonlinear_critical, 20.0);
  }
}

TEST(Hunting, BadCases) {
  EXPECT_TRUE(test::throws_with([] { load("wheelset_deadband.ini", {"M_w=-90"}); }, {"wheelset.M_w", "-90", "> 0"}));
  EXPECT_TRUE(test::throws_with([] { load("wheelset_deadband.ini", {"K_R=nan"}); }, {"wheelset.K_R", "nan"}));
  EXPECT_TRUE(test::throws_with([] { load("wheelset_deadband.ini", {"wheelset.Kr=1"}); }, {"unknown key 'wheelset.Kr'"}));
  EXPECT_TRUE(test::throws_with([] { load("wheelset_deadband.ini", {"model.type=bogie"}); }, {"model.type", "bogie"}));
  // A speed range with no Hopf point and no start amplitude.
  auto L = load("wheelset_deadband.ini", {"p_min=20", "p_max=100"});
  L.options.A_start.clear();
  EXPECT_TRUE(test::throws_with([&] { analysis::trace_hunting(L.model, L.options); }, {"no eigenvalue crossing", "A_start"}));
}

TEST(Hunting, EigenMethodLiesOnTheContinuationBranch) {
  // Two independent solvers of the same DF equations: the seed's eigenvalue iteration at fixed
  // amplitudes and pseudo-arclength continuation must give the same locus V(A).
  auto L = load("wheelset_deadband.ini", {"A_max=0.06"});
  const auto cont = analysis::trace_hunting(L.model, L.options);
  const auto eig = analysis::eigen_hunting(L.model, L.options, 26);
  ASSERT_EQ(eig.points.size(), 26u);
  std::vector<const analysis::LocusPoint*> up;  // branch 0: amplitude increases monotonically
  for (const auto& p : cont.points)
    if (p.branch == 0) up.push_back(&p);
  for (const auto& e : eig.points) {
    EXPECT_LE(e.residual, 1e-8);
    for (std::size_t i = 1; i < up.size(); ++i) {
      if (!(up[i - 1]->A <= e.A && e.A <= up[i]->A)) continue;
      const double t = (e.A - up[i - 1]->A) / (up[i]->A - up[i - 1]->A);
      const double v = up[i - 1]->p + t * (up[i]->p - up[i - 1]->p);
      EXPECT_NEAR(e.p, v, 2e-3 * v + 0.02 * std::fabs(up[i]->p - up[i - 1]->p)) << "A = " << e.A;
      if (up[i]->stability.stable == up[i - 1]->stability.stable) {
        EXPECT_EQ(e.stability.stable, up[i]->stability.stable) << "A = " << e.A;
      }
      break;
    }
  }
  ASSERT_EQ(eig.folds.size(), 1u);
  EXPECT_NEAR(eig.folds[0].p, cont.folds.at(0).p, 1.0);  // within the amplitude-grid resolution
}

TEST(Hunting, IpoptCriticalSpeedIsTheLowestFold) {
  // Independent check: Ipopt minimises V over the DF equations; continuation finds the lowest
  // speed as a located fold. Both must agree (and the minimum must be interior, at the fold).
  for (const char* name : {"wheelset_deadband.ini", "wheelset_deadband_sec422.ini", "matrix_wheelset.ini"}) {
    auto L = load(name);
    const auto traced = analysis::trace_hunting(L.model, L.options);
    const auto c = analysis::ipopt_critical(L.model, L.options);
    ASSERT_TRUE(c.ok) << name << ": " << c.status;
    EXPECT_FALSE(c.at_amplitude_bound) << name;
    EXPECT_LE(c.residual, 1e-10) << name;
    EXPECT_TRUE(test::near_rel(c.p, traced.nonlinear_critical, 1e-7)) << name;
    double A_fold = 0.0;
    for (const auto& f : traced.folds)
      if (f.p == traced.nonlinear_critical) A_fold = f.A;
    EXPECT_TRUE(test::near_rel(c.A, A_fold, 1e-3)) << name;
  }
}

TEST(Hunting, AnalyticJacobianMatchesDifferences) {
  // The limit-cycle Jacobian (DF amplitude derivatives, affine parameter derivatives) against
  // central differences of the residual, at points along each case's continued branch.
  for (const char* name : {"wheelset_deadband.ini", "wheelset_geometry.ini", "rayleigh.ini", "matrix_wheelset.ini"}) {
    auto L = load(name);
    const auto r = analysis::trace_hunting(L.model, L.options);
    problems::LimitCycle lc(L.model, L.options.ref_dof);
    ASSERT_GT(r.points.size(), 10u) << name;
    for (std::size_t i = 0; i < r.points.size(); i += r.points.size() / 7) {
      const VectorXd& x = r.points[i].x;
      lc.set_reference(x);
      Eigen::MatrixXd J, Jfd(lc.dim() - 1, lc.dim());
      ASSERT_TRUE(lc.jacobian(x, J));
      const VectorXd s = lc.scale();
      for (int j = 0; j < lc.dim(); ++j) {
        const double h = 1e-6 * s(j);
        VectorXd xp = x, xm = x, Fp, Fm;
        xp(j) += h;
        xm(j) -= h;
        lc.residual(xp, Fp);
        lc.residual(xm, Fm);
        Jfd.col(j) = (Fp - Fm) / (2 * h);
      }
      // Columns in scaled units (J s) are O(1): compare them absolutely.
      const double err = ((J - Jfd) * s.asDiagonal()).cwiseAbs().maxCoeff();
      EXPECT_LT(err, 1e-5 * std::max(1.0, (Jfd * s.asDiagonal()).cwiseAbs().maxCoeff())) << name << " point " << i;
    }
  }
}
