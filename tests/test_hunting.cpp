// Limit-cycle branches: Rayleigh (closed form), the Table 2-1 wheelset (published
// linear critical speed), Table 4-1 stability against the fold rule.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <tuple>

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
    const auto pts = test::points(r, "zeta");
    ASSERT_GT(pts.size(), 20u);
    for (const auto& p : pts) {
      EXPECT_NEAR(p.w, 1.0, 1e-10) << p.x;
      EXPECT_TRUE(test::near_rel(p.A * p.w, std::sqrt(4.0 / (3.0 * alpha)), 1e-10)) << p.x;
      EXPECT_TRUE(p.stable) << p.x;  // stable cycle (df-reference.md section 14)
    }
    EXPECT_NEAR(r.value(r.branches[0].start_row, "zeta"), 0.1, 1e-12);  // the start (traced both ways)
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

TEST(Hunting, InverseIterationFindsTheQrEigenvalueNearAShift) {
  // model::eigenvalue_near (Table 4-1's perturbed critical eigenvalues) against Eigen's QR of
  // the state matrix of a non-normal 9-DOF pencil P (M, C, K) Q: nine decoupled oscillators
  // mixed by random P and Q, which leave the eigenvalues alone. From a shift next to each
  // eigenvalue it converges to that eigenvalue; from a shift halfway between the pair +-5j
  // (every other eigenvalue at least 10 away) it reports no fast convergence: two equal rivals.
  const int n = 9;
  Eigen::VectorXd c(n), k(n);
  c(0) = 0.0, k(0) = 25.0;  // +-5j
  for (int i = 1; i < n; ++i) {
    if (i % 2) c(i) = 100.0, k(i) = 1200.0 + 100.0 * i;  // two real eigenvalues
    else c(i) = 20.0 + 2.0 * i, k(i) = 400.0 + 30.0 * i * i;  // a complex pair
  }
  std::srand(7);
  const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(n, n) + 0.2 * Eigen::MatrixXd::Random(n, n);
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n) + 0.2 * Eigen::MatrixXd::Random(n, n);
  model::Pencil pen;
  pen.M = P * Q, pen.C = P * c.asDiagonal() * Q, pen.K = P * k.asDiagonal() * Q;
  Eigen::MatrixXd KC(n, 2 * n);
  KC << pen.K, pen.C;
  pen.S = -pen.M.partialPivLu().solve(KC);
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(model::state_matrix(pen), false).eigenvalues();
  double nearest_rival = 1e300;
  for (int i = 0; i < ev.size(); ++i) {
    const model::cplx lam = ev(i);
    if (std::fabs(std::abs(lam) - 5.0) > 1e-9) nearest_rival = std::min(nearest_rival, std::abs(lam));
    const std::optional<model::cplx> near = model::eigenvalue_near(pen, lam + 1e-4, Eigen::VectorXcd::Ones(2 * n));
    ASSERT_TRUE(near.has_value()) << lam;
    EXPECT_LT(std::abs(*near - lam), 1e-11 * (1.0 + std::abs(lam))) << lam << " vs " << *near;
  }
  ASSERT_GT(nearest_rival, 10.0);
  const auto r = model::eigenvalue_near(pen, 0.0, Eigen::VectorXcd::Ones(2 * n));
  EXPECT_FALSE(r.has_value()) << "gave " << (r ? *r : model::cplx());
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
    const auto rec = analysis::trace_hunting(L.model, L.options);
    const auto pts = test::points(rec, "V");
    const auto folds = test::specials(rec, "V", {core::SpecialKind::fold});
    ASSERT_TRUE(rec.result("nonlinear_critical_speed")->value) << name;
    ASSERT_FALSE(folds.empty()) << name;
    double amax = 0;
    for (const auto& p : pts) {
      EXPECT_LE(p.residual, 1e-12) << name;  // every reported point converged
      amax = std::max(amax, p.A);
    }
    EXPECT_GE(amax, 0.999 * L.options.A_max) << name;  // traced to A_max (4x the flange clearance)
    // Stability flips where a fold in speed lies: every flip between consecutive points brackets
    // a located fold, within the Table 4-1 band (the rule perturbs the amplitude by +-xi, so a
    // point can fall between the fold and the verdict's turn), and every fold is bracketed by a flip.
    int flips = 0;
    for (std::size_t i = 1; i < pts.size(); ++i) {
      const auto &a = pts[i - 1], &b = pts[i];
      if (a.branch != b.branch || a.stable == b.stable) continue;
      ++flips;
      bool bracketed = false;
      for (const auto& f : folds) {
        const double band = 2.0 * L.options.xi * f.A;
        bracketed = bracketed || (f.A >= std::min(a.A, b.A) - band && f.A <= std::max(a.A, b.A) + band);
      }
      EXPECT_TRUE(bracketed) << name << ": stability flips between V = " << a.x << " and " << b.x << " without a fold";
    }
    EXPECT_EQ(flips, static_cast<int>(folds.size())) << name;
    // The core locates each change of the Table 4-1 verdict on the branch. The rule perturbs the
    // amplitude by +-xi, so its verdict turns within that band of the fold, not at the fold itself.
    const auto changes = test::specials(rec, "V", {core::SpecialKind::stability_change});
    ASSERT_GE(changes.size(), folds.size()) << name;
    for (const auto& f : folds) {
      double gap = 1e300;
      for (const auto& c : changes) gap = std::min(gap, std::fabs(c.A - f.A));
      EXPECT_LE(gap, 2.0 * L.options.xi * f.A) << name << ": no stability change within the Table 4-1 band of the fold";
    }
    // Hunting form of the rule (df-reference.md section 14): stable cycles have dA/dV > 0.
    for (std::size_t i = 1; i < pts.size(); ++i) {
      const auto &a = pts[i - 1], &b = pts[i];
      if (a.branch != b.branch || a.stable != b.stable) continue;
      const double slope = (b.A - a.A) * (b.x - a.x);
      if (std::fabs(b.x - a.x) > 1e-6 * b.x) {
        EXPECT_EQ(slope > 0, b.stable) << name << " at " << b.x;
      }
    }
    EXPECT_GE(rec.number("nonlinear_critical_speed"), 20.0);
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
  const auto cont_r = analysis::trace_hunting(L.model, L.options);
  const auto eig_r = analysis::eigen_hunting(L.model, L.options, 26);
  const auto cont = test::points(cont_r, "V"), eig = test::points(eig_r, "V");
  ASSERT_EQ(eig.size(), 26u);
  std::vector<const test::RowView*> up;  // from the start upwards: amplitude increases monotonically
  for (const auto& p : cont)
    if (p.A >= cont_r.value(cont_r.branches[0].start_row, "amplitude") && (up.empty() || p.A > up.back()->A)) up.push_back(&p);
  for (const auto& e : eig) {
    EXPECT_LE(e.residual, 1e-8);
    for (std::size_t i = 1; i < up.size(); ++i) {
      if (!(up[i - 1]->A <= e.A && e.A <= up[i]->A)) continue;
      const double t = (e.A - up[i - 1]->A) / (up[i]->A - up[i - 1]->A);
      const double v = up[i - 1]->x + t * (up[i]->x - up[i - 1]->x);
      EXPECT_NEAR(e.x, v, 2e-3 * v + 0.02 * std::fabs(up[i]->x - up[i - 1]->x)) << "A = " << e.A;
      if (up[i]->stable == up[i - 1]->stable) {
        EXPECT_EQ(e.stable, up[i]->stable) << "A = " << e.A;
      }
      break;
    }
  }
  const auto ef = test::specials(eig_r, "V", {core::SpecialKind::fold});
  ASSERT_EQ(ef.size(), 1u);
  EXPECT_NEAR(ef[0].x, test::specials(cont_r, "V", {core::SpecialKind::fold}).at(0).x, 1.0);  // within the grid resolution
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
    const double crit = traced.number("nonlinear_critical_speed");
    EXPECT_TRUE(test::near_rel(c.p, crit, 1e-7)) << name;
    double A_fold = 0.0;
    for (const auto& f : test::specials(traced, "V", {core::SpecialKind::fold}))
      if (f.x == crit) A_fold = f.A;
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
    const auto pts = r.points();
    ASSERT_GT(pts.size(), 10u) << name;
    for (std::size_t i = 0; i < pts.size(); i += pts.size() / 7) {
      const VectorXd& x = pts[i]->x;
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

TEST(Hunting, TwoParameterFoldCurveEqualsFoldsOfIndependentLoci) {
  // Issue 10: the nonlinear critical speed continued in F0y and in psi0_deg by the fold-augmented
  // problem. Independent check: at three values of the second parameter taken from the curve, a
  // one-parameter locus is traced from a freshly built case (--set), and its lowest fold must
  // equal the curve's speed there to 1e-8.
  for (const auto& [name, lo, hi] : {std::tuple<std::string, double, double>{"F0y", 500.0, 1500.0},
                                     {"psi0_deg", 0.2, 0.3}}) {
    auto L = load("wheelset_deadband.ini");
    const core::BranchRecord curve = analysis::hunting_fold_curve(L.model, L.options, name, lo, hi);
    const auto pts = curve.points();
    ASSERT_GT(pts.size(), 5u) << name << ": " << curve.branches[0].stop_reason;
    EXPECT_NEAR(pts.front()->values[curve.column(name)], lo, 1e-9 * hi) << curve.branches[0].start_stop_reason;
    EXPECT_NEAR(pts.back()->values[curve.column(name)], hi, 1e-9 * hi) << curve.branches[0].stop_reason;
    for (std::size_t k : {std::size_t{1}, pts.size() / 2, pts.size() - 2}) {
      const double q = pts[k]->values[curve.column(name)], v = pts[k]->values[curve.column("V")];
      auto one = load("wheelset_deadband.ini", {"wheelset." + name + "=" + fmt(q)});
      const core::BranchRecord locus = analysis::trace_hunting(one.model, one.options);
      const core::Row* fold = analysis::lowest_fold(locus, one.model);
      ASSERT_NE(fold, nullptr) << name << " = " << q;
      EXPECT_TRUE(test::near_rel(fold->values[locus.column("V")], v, 1e-8)) << name << " = " << q;
      EXPECT_TRUE(test::near_rel(fold->values[locus.column("amplitude")], pts[k]->values[curve.column("amplitude")], 1e-6))
          << name << " = " << q;
    }
  }
  auto L = load("wheelset_deadband.ini");
  EXPECT_TRUE(test::throws_with([&] { analysis::hunting_fold_curve(L.model, L.options, "Kpsi", 0, 1); }, {"Kpsi", "K_psi"}));
  EXPECT_TRUE(test::throws_with([&] { analysis::hunting_fold_curve(L.model, L.options, "F0y", 2000, 3000); }, {"range"}));
}

TEST(Hunting, StartsOnATracedBranchAreNotTracedAgain) {
  // The chapter-5 wheelset's four start amplitudes (0.003..0.03 ft) lie on one locus: it is traced
  // once, and its lowest speed is the one traced from the last start alone. (The locus still
  // falls in speed where it reaches A_max, so neither has a nonlinear critical speed.)
  auto all = load("wheelset_chapter5.ini");
  const auto r = analysis::trace_hunting(all.model, all.options);
  ASSERT_EQ(r.branches.size(), 1u);
  EXPECT_NE(r.branches[0].description.find("from A = 0.03 ft lies on it"), std::string::npos) << r.branches[0].description;
  auto last = load("wheelset_chapter5.ini", {"A_start=0.03"});
  const auto one = analysis::trace_hunting(last.model, last.options);
  auto lowest = [](const core::BranchRecord& b) {
    const auto v = b.values("V", true);
    return *std::min_element(v.begin(), v.end());
  };
  EXPECT_NEAR(lowest(r), lowest(one), 0.2);  // the same locus, the end point where its steps fell
  for (const auto* x : {&r, &one}) {
    EXPECT_FALSE(x->result("nonlinear_critical_speed")->value);
    EXPECT_NE(x->result("nonlinear_critical_speed")->note.find("reached amplitude"), std::string::npos);
  }
  // A start beyond the part of a branch traced so far (a 5-point budget) is traced.
  auto cut = load("wheelset_chapter5.ini", {"A_start=0.003,0.03", "max_points=5"});
  EXPECT_EQ(analysis::trace_hunting(cut.model, cut.options).branches.size(), 2u);
}
