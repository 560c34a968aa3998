// The generic continuation core on problems with closed-form answers.
#include <algorithm>
#include <cmath>

#include "dfcont/core/continuation.hpp"
#include "dfcont/core/fold_problem.hpp"
#include "test_util.hpp"

using namespace dfcont::core;

namespace {
// Circle x^2 + y^2 = r^2: folds in x at (+-r, 0).
struct Circle : Problem {
  double r = 2.0;
  int dim() const override { return 2; }
  void residual(const VectorXd& x, VectorXd& F) const override {
    F.resize(1);
    F(0) = x(0) * x(0) + x(1) * x(1) - r * r;
  }
  std::vector<std::string> parameters() const override { return {"r"}; }
  double parameter(const std::string& n) const override { return n == "r" ? r : Problem::parameter(n); }
  void set_parameter(const std::string& n, double v) override {
    parameter(n);
    r = v;
  }
};
// A made-up stability: one eigenvalue equal to x, so stability changes where x crosses 0.
struct SignOfX : Stability {
  std::string name() const override { return "sign of x"; }
  Spectrum operator()(const VectorXd& x) const override { return eigenvalue_spectrum({cplx(x(0), 0.0)}); }
};
// Residual that is never zero near the start: the corrector must fail and say so.
struct NoRoot : Problem {
  int dim() const override { return 2; }
  void residual(const VectorXd& x, VectorXd& F) const override {
    F.resize(1);
    F(0) = 1.0 + x(0) * x(0);
  }
};
// y = x^2 and p = (x - 1)^2 + y, so p = 2x^2 - 2x + 1 along the curve: a fold in p at
// x = 1/2 (y = 1/4, p = 1/2). Its analytic Jacobian counts how often it is formed.
struct Parabola : Problem {
  mutable int jacobians = 0;
  int dim() const override { return 3; }
  void residual(const VectorXd& x, VectorXd& F) const override {
    F.resize(2);
    F << x(1) - x(0) * x(0), x(2) - (x(0) - 1.0) * (x(0) - 1.0) - x(1);
  }
  bool jacobian(const VectorXd& x, MatrixXd& J) const override {
    ++jacobians;
    J.resize(2, 3);
    J << -2.0 * x(0), 1.0, 0.0, -2.0 * (x(0) - 1.0), -1.0, 1.0;
    return true;
  }
};
// A hairpin whose arms bend together: (x - sin l)^2 = d^2 (1 - exp(l / e)), the arms
// x = sin l -+ d for l well below the fold at l = 0 (x = 0). Where the bend turns towards the
// other arm, a predictor of step h leaves its arm by h^2 |sin l| / 2 > d and Newton lands on the
// other one, whose tangent, turned to agree with the last, points the wrong way along it: the
// tracer went back (seen on the 6-DOF car's H = 20 branch, whose arms past the fold at
// 15.43 mph stay close).
struct Hairpin : Problem {
  double d = 0.001, e = 0.01;
  int dim() const override { return 2; }
  void residual(const VectorXd& x, VectorXd& F) const override {
    F.resize(1);
    const double u = x(0) - std::sin(x(1));
    F(0) = u * u - d * d * (1.0 - std::exp(x(1) / e));
  }
  bool jacobian(const VectorXd& x, MatrixXd& J) const override {
    const double u = x(0) - std::sin(x(1));
    J.resize(1, 2);
    J << 2.0 * u, -2.0 * u * std::cos(x(1)) + d * d * std::exp(x(1) / e) / e;
    return true;
  }
};
// Two lines crossing at the origin, x = 0 and x = l: a branch point, where det [J; t^T] changes
// sign on either line although the tracer has not left it.
struct Crossing : Problem {
  int dim() const override { return 2; }
  void residual(const VectorXd& x, VectorXd& F) const override {
    F.resize(1);
    F(0) = x(0) * (x(0) - x(1));
  }
  bool jacobian(const VectorXd& x, MatrixXd& J) const override {
    J.resize(1, 2);
    J << 2.0 * x(0) - x(1), -x(0);
    return true;
  }
};
}  // namespace

// The quasi-Newton corrector (Options::reuse_jacobian, used by shooting) finds the same fold as
// Newton, every point within the residual tolerance, while forming fewer Jacobians.
TEST(Continuation, QuasiNewtonCorrectorFindsTheSameFoldWithFewerJacobians) {
  int formed[2] = {0, 0};
  for (const bool reuse : {false, true}) {
    Parabola p;
    Options o = Options::steps(0.05, 0.3, 1e-10, 200);
    o.reuse_jacobian = reuse;
    o.monitors = {fold_monitor(2, "p"), bound_monitor(2, 0.0, 3.0, "p")};
    VectorXd x0(3), dir = VectorXd::Zero(3);
    x0 << -0.5, 0.25, 2.5;
    dir(0) = 1.0;
    const Branch b = trace(p, x0, dir, o, 2);
    EXPECT_NE(b.stop_reason.find("reached p"), std::string::npos) << b.stop_reason;
    int folds = 0;
    for (const auto& s : b.specials) {
      if (s.kind != SpecialKind::fold) continue;
      ++folds;
      EXPECT_NEAR(s.point.x(0), 0.5, 1e-8);  // closed form above
      // Newton's last step squares the error; quasi-Newton's (superlinear) leaves the point as
      // accurate as the residual tolerance, 1e-10, and the fold's parameter with it.
      EXPECT_NEAR(s.point.x(2), 0.5, reuse ? 1e-9 : 1e-12);
    }
    EXPECT_EQ(folds, 1);
    for (const auto& pt : b.points) {
      VectorXd F;
      p.residual(pt.x, F);
      EXPECT_LE(F.lpNorm<Eigen::Infinity>(), 1e-10);
    }
    formed[reuse ? 1 : 0] = p.jacobians;
  }
  EXPECT_LT(formed[1], formed[0]) << "quasi-Newton formed " << formed[1] << " Jacobians, Newton " << formed[0];
}

TEST(Continuation, CircleFoldsAndLoopClosure) {
  Circle c;
  Options o;
  o.monitors = {fold_monitor(1, "y")};  // folds where the tangent's y component changes sign: (0, +-r)
  o.h0 = 0.1;
  o.hmax = 0.3;
  o.max_points = 1000;
  VectorXd x0(2), dir(2);
  x0 << 2.0, 0.0;
  dir << 0.0, 1.0;
  const Branch b = trace(c, x0, dir, o, 0);
  EXPECT_NE(b.stop_reason.find("closed"), std::string::npos) << b.stop_reason;
  int folds = 0;
  for (const auto& s : b.specials) {
    if (s.kind != SpecialKind::fold) continue;
    ++folds;
    EXPECT_NEAR(std::fabs(s.point.x(1)), 2.0, 1e-9);  // closed form: y = +-r at x = 0
    EXPECT_NEAR(s.point.x(0), 0.0, 1e-8);
  }
  EXPECT_EQ(folds, 2);
  for (const auto& p : b.points) EXPECT_LE(std::fabs(p.x.norm() - 2.0), 1e-9);  // every point converged
}

TEST(Continuation, BoundsAndEvents) {
  Circle c;
  Options o;
  o.monitors = {event_monitor("y=1", [](const VectorXd& x) { return x(1) - 1.0; }), bound_monitor(0, -1.0, 10.0, "x")};
  VectorXd x0(2), dir(2);
  x0 << 2.0, 0.0;
  dir << 0.0, 1.0;
  const Branch b = trace(c, x0, dir, o, 0);
  EXPECT_NE(b.stop_reason.find("reached x = -1"), std::string::npos) << b.stop_reason;
  EXPECT_NEAR(b.points.back().x(0), -1.0, 1e-9);
  bool event = false;
  for (const auto& s : b.specials)
    if (s.kind == SpecialKind::event && s.name == "y=1") {
      event = true;
      EXPECT_NEAR(s.point.x(1), 1.0, 1e-9);
      EXPECT_NEAR(s.point.x(0), std::sqrt(3.0), 1e-9);
    }
  EXPECT_TRUE(event);
}

TEST(Continuation, FailureIsReportedNotHidden) {
  NoRoot p;
  VectorXd x0 = VectorXd::Zero(2);
  const Branch b = trace(p, x0, VectorXd::Zero(2), Options{}, 0);
  EXPECT_TRUE(b.points.empty());
  EXPECT_NE(b.stop_reason.find("did not converge"), std::string::npos) << b.stop_reason;
}

namespace {
// The circle of radius 2 once round from (2, 0), with a stability interface and its monitor.
Branch circle_with(const Stability& st) {
  Circle c;
  Options o;
  o.stability = &st;
  o.monitors = {stability_monitor()};
  o.max_points = 1000;
  VectorXd x0(2), dir(2);
  x0 << 2.0, 0.0;
  dir << 0.0, 1.0;
  return trace(c, x0, dir, o, 0);
}
}  // namespace

TEST(Continuation, StabilityChangesAreLocatedLikeFolds) {
  // Closed form: the made-up eigenvalue x changes sign at x = 0, i.e. at (0, +-r) on the circle.
  SignOfX st;
  const Branch b = circle_with(st);
  int changes = 0;
  for (const auto& s : b.specials) {
    ASSERT_EQ(s.kind, SpecialKind::stability_change);
    // Located to 1e-5 of the step (the monitor's bracket; steps here are at most hmax = 0.2).
    EXPECT_NEAR(s.point.x(0), 0.0, 2e-6);
    EXPECT_NEAR(std::fabs(s.point.x(1)), 2.0, 1e-9);
    ++changes;
  }
  EXPECT_EQ(changes, 2);
  for (const auto& p : b.points) EXPECT_EQ(p.spectrum.unstable, p.x(0) >= 0.0 ? 1 : 0);
}

TEST(Continuation, BothWaysMergesAlongTheDirection) {
  // From (2, 0) up and down the circle to the bound y = +-1: one branch ordered in y.
  Circle c;
  Options o;
  o.monitors = {bound_monitor(1, -1.0, 1.0, "y")};
  VectorXd x0(2), dir(2);
  x0 << 2.0, 0.0;
  dir << 0.0, 1.0;
  const Branch b = trace_both_ways(c, x0, dir, o, 0);
  ASSERT_GT(b.points.size(), 4u);
  EXPECT_NEAR(b.points.front().x(1), -1.0, 1e-9);
  EXPECT_NEAR(b.points.back().x(1), 1.0, 1e-9);
  EXPECT_NEAR(b.points[b.start].x(1), 0.0, 1e-12);
  for (std::size_t i = 1; i < b.points.size(); ++i) EXPECT_GT(b.points[i].x(1), b.points[i - 1].x(1));
  EXPECT_NE(b.stop_reason.find("y = 1"), std::string::npos) << b.stop_reason;
  EXPECT_NE(b.start_stop_reason.find("y = -1"), std::string::npos) << b.start_stop_reason;
}

// The backward half of trace_both_ways starts from the forward half's converged start, not the
// guess again: from a guess off the parabola, its Newton takes the iterates once. With an
// analytic Jacobian a Newton of k iterates costs k + 1 residuals, and from the converged start
// one: the merged branch costs those of two traces from the guess less k, point for point the same.
TEST(Continuation, BothWaysStartsItsSecondHalfFromTheConvergedStart) {
  Parabola p;
  Options o = Options::steps(0.05, 0.3, 1e-10, 200);
  o.monitors = {bound_monitor(2, 0.0, 3.0, "p")};
  VectorXd x0(3), dir = VectorXd::Zero(3);
  x0 << -0.4, 0.3, 2.5;  // the curve has x = -0.5, y = 0.25 at p = 2.5
  dir(0) = 1.0;
  const Branch up = trace(p, x0, dir, o, 2), down = trace(p, x0, -dir, o, 2);
  ASSERT_FALSE(up.points.empty() || down.points.empty()) << up.stop_reason << " / " << down.stop_reason;
  const int k = down.points.front().newton;
  ASSERT_GE(k, 3);
  const Branch both = trace_both_ways(p, x0, dir, o, 2);
  EXPECT_EQ(both.residual_evals, up.residual_evals + down.residual_evals - k);
  ASSERT_EQ(both.points.size(), up.points.size() + down.points.size() - 1);
  for (std::size_t i = 0; i < down.points.size(); ++i)
    EXPECT_NEAR((both.points[down.points.size() - 1 - i].x - down.points[i].x).norm(), 0.0, 1e-12) << "point " << i;
}

TEST(Continuation, FoldProblemFollowsTheFoldInASecondParameter) {
  // Closed form: the circle x^2 + y^2 = r^2 folds in x at (r, 0); continued in r, x = r and y = 0.
  Circle c;
  FoldProblem fp(c, 0, "r");
  VectorXd x0(3);
  x0 << 2.0, 0.0, 2.0;
  fp.set_reference(x0);
  Options o;
  o.monitors = {bound_monitor(2, 1.0, 3.0, "r")};
  VectorXd dir = VectorXd::Unit(3, 2);
  const Branch b = trace_both_ways(fp, x0, dir, o, 2);
  ASSERT_GT(b.points.size(), 5u);
  for (const auto& p : b.points) {
    EXPECT_NEAR(p.x(0), p.x(2), 1e-9);
    EXPECT_NEAR(p.x(1), 0.0, 1e-9);
  }
  EXPECT_NEAR(b.points.front().x(2), 1.0, 1e-9);
  EXPECT_NEAR(b.points.back().x(2), 3.0, 1e-9);
}

TEST(Continuation, BadStepOptionsAndFailedCorrectionsAreErrorsNotCrashes) {
  // Issue 17, defect 1: correct() scaled the empty vector of a failed Newton (a segfault).
  NoRoot p;
  const Correction c = correct(p, VectorXd::Zero(2), 0, Options{});
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.x.size(), 0);
  // Defect 2: h0 <= 0, hmax < h0 or an unbounded point budget gave copies of one point.
  Circle circle;
  VectorXd x0(2);
  x0 << 2.0, 0.0;
  for (auto bad : {std::pair<const char*, double>{"h0", 0.0}, {"h0", -1.0}, {"hmax", 1e-3}, {"max_points", 1e9}}) {
    Options o;
    if (std::string(bad.first) == "h0") o.h0 = bad.second;
    if (std::string(bad.first) == "hmax") o.hmax = bad.second;
    if (std::string(bad.first) == "max_points") o.max_points = static_cast<int>(std::min(bad.second, 2e9));
    EXPECT_TRUE(dfcont::test::throws_with([&] { trace(circle, x0, VectorXd::Zero(2), o, 0); }, {bad.first}))
        << bad.first;
  }
}

// Up one arm, round the fold, down the other: every point before the fold has x < sin l,
// every point after it x > sin l, and the branch ends at the lower bound with one fold.
TEST(Continuation, AStepThatJumpsToTheOtherArmOfAHairpinIsRefused) {
  Hairpin p;
  Options o = Options::steps(0.05, 0.2, 1e-12, 3000);
  o.monitors = {fold_monitor(1, "l"), bound_monitor(1, -6.2, 1.0, "l")};
  o.detect_loop = false;  // the arms' ends are 2 d apart: not a closed loop
  VectorXd x0(2), dir(2);
  x0 << std::sin(-6.0) - p.d, -6.0;
  dir << 0.0, 1.0;
  const Branch b = trace(p, x0, dir, o, 1);
  EXPECT_NE(b.stop_reason.find("reached l"), std::string::npos) << b.stop_reason;
  int folds = 0;
  std::size_t fold_after = 0;
  for (const auto& s : b.specials)
    if (s.kind == SpecialKind::fold) {
      ++folds;
      fold_after = s.after;
      EXPECT_NEAR(s.point.x(1), 0.0, 1e-8);  // the fold of the closed form
    }
  ASSERT_EQ(folds, 1);
  for (std::size_t i = 0; i < b.points.size(); ++i) {
    const double u = b.points[i].x(0) - std::sin(b.points[i].x(1));
    if (std::fabs(b.points[i].x(1)) < 0.05) continue;  // at the fold the arms meet
    if (i <= fold_after) {
      EXPECT_LT(u, 0.0) << "point " << i << " left the first arm";
    } else {
      EXPECT_GT(u, 0.0) << "point " << i << " left the second arm";
    }
  }
}

// The orientation check does not mistake a branch point for a jump: the tracer goes straight
// through the crossing on the line x = 0 it started on, as before the check.
TEST(Continuation, ABranchPointIsCrossedStraight) {
  Crossing p;
  Options o = Options::steps(0.03, 0.2, 1e-12, 200);
  o.monitors = {bound_monitor(1, -1.0, 1.0, "l")};
  VectorXd x0(2), dir(2);
  x0 << 0.0, -0.9;
  dir << 0.0, 1.0;
  const Branch b = trace(p, x0, dir, o, 1);
  EXPECT_NE(b.stop_reason.find("reached l"), std::string::npos) << b.stop_reason;
  EXPECT_NEAR(b.points.back().x(1), 1.0, 1e-8);
  for (std::size_t i = 0; i < b.points.size(); ++i) {
    EXPECT_NEAR(b.points[i].x(0), 0.0, 1e-12) << "point " << i;
    if (i > 0) {
      EXPECT_GT(b.points[i].x(1), b.points[i - 1].x(1)) << "point " << i;
    }
  }
}

namespace {
// The fold monitor's test (the parameter's tangent component), counting its evaluations;
// `corner` >= 0 declares the fold a turning point of that unknown (Monitor::turning).
struct CountingFold : Monitor {
  explicit CountingFold(int index = 2, int corner = -1) : index(index), corner(corner) {}
  int index, corner;
  mutable int calls = 0;
  SpecialKind kind() const override { return SpecialKind::fold; }
  std::string name() const override { return "counted fold"; }
  double test(const Sample& s, const Sample&, const Sample&) const override {
    ++calls;
    return s.tangent(index);
  }
  int turning() const override { return corner; }
};
}  // namespace

// The secant that locates a special point is Illinois' regula falsi: superlinear on a smooth
// test. It used to halve the far end's value at every iterate, which makes it linear with ratio
// 1/2: the parabola's fold took 30-odd iterates to reach the 1e-12 tolerance on the tangent.
TEST(Continuation, AFoldIsLocatedInAFewSecantIterates) {
  Parabola p;
  Options o = Options::steps(0.05, 0.3, 1e-10, 200);
  auto fold = std::make_shared<CountingFold>();
  o.monitors = {fold, bound_monitor(2, 0.0, 3.0, "p")};
  VectorXd x0(3), dir = VectorXd::Zero(3);
  x0 << -0.5, 0.25, 2.5;
  dir(0) = 1.0;
  const int before = fold->calls;
  const Branch b = trace(p, x0, dir, o, 2);
  int folds = 0;
  for (const auto& s : b.specials)
    if (s.kind == SpecialKind::fold) {
      ++folds;
      EXPECT_NEAR(s.point.x(0), 0.5, 1e-8);  // p = x^2 + (x - 1)^2 turns at x = 1/2
    }
  EXPECT_EQ(folds, 1);
  // Two test values per step for the crossing check, the rest the location's: 10 here, 33 with
  // the old secant.
  const int located = fold->calls - before - 2 * static_cast<int>(b.points.size());
  EXPECT_LE(located, 12) << "the fold took " << located << " secant iterates";
}

namespace {
// p = 1 + k |x|: a fold at a corner (x = 0, p = 1), where the tangent's p component jumps from
// -k to +k (normalised) and no secant can drive it to zero: like an orbit that grazes a contact.
struct Corner : Problem {
  double k = 0.15;  // arms 2 atan(k) = 0.30 rad apart, within the tracer's largest turn
  int dim() const override { return 2; }
  void residual(const VectorXd& x, VectorXd& F) const override {
    F.resize(1);
    F(0) = x(1) - 1.0 - k * std::fabs(x(0));
  }
  bool jacobian(const VectorXd& x, MatrixXd& J) const override {
    J.resize(1, 2);
    J << -k * (x(0) > 0.0 ? 1.0 : x(0) < 0.0 ? -1.0 : 0.0), 1.0;
    return true;
  }
};
}  // namespace

// Options::turning_tol: the corner's fold is met by the arms' tangent lines in a few iterates,
// where bisection of the jumping test takes some forty; both land on the closed-form corner.
TEST(Continuation, AFoldAtACornerIsLocatedWhereTheArmsMeet) {
  int located[2] = {0, 0};
  for (const double tol : {0.0, 1e-9}) {
    Corner c;
    Options o = Options::steps(0.05, 0.2, 1e-12, 100);
    o.turning_tol = tol;
    auto fold = std::make_shared<CountingFold>(1, 1);
    o.monitors = {fold, bound_monitor(0, -1.0, 1.0, "x")};
    VectorXd x0(2), dir(2);
    x0 << -0.5, 1.075;
    dir << 1.0, 0.0;
    const Branch b = trace(c, x0, dir, o, 0);
    EXPECT_NE(b.stop_reason.find("reached x"), std::string::npos) << b.stop_reason;
    int folds = 0;
    for (const auto& s : b.specials)
      if (s.kind == SpecialKind::fold) {
        ++folds;
        EXPECT_NEAR(s.point.x(1), 1.0, 1e-9);  // the corner, p = 1 at x = 0
        EXPECT_NEAR(s.point.x(0), 0.0, 1e-8);
      }
    EXPECT_EQ(folds, 1);
    located[tol > 0.0 ? 1 : 0] = fold->calls - 2 * static_cast<int>(b.points.size());
  }
  EXPECT_GE(located[0], 30) << "bisection of a jump: about 40 iterates";
  EXPECT_LE(located[1], 4) << "the arms' tangent lines meet at the corner";
}

// Options::corner_steps on p = 1 + 1.5 max(0, x), whose arms meet at x = 0 turned by atan(1.5)
// = 0.98 rad, beyond max_turn (0.35): every step across the corner turns that far, however short,
// so halving alone ends the branch at the minimum step. Taken across it, the branch reaches its
// bound, every point on the curve (closed form), with one step turning beyond max_turn.
TEST(Continuation, CornerStepsCrossASharpCornerThatHalvingCannot) {
  struct Sharp : Problem {
    int dim() const override { return 2; }
    void residual(const VectorXd& x, VectorXd& F) const override {
      F.resize(1);
      F(0) = x(1) - 1.0 - 1.5 * std::max(0.0, x(0));
    }
    bool jacobian(const VectorXd& x, MatrixXd& J) const override {
      J.resize(1, 2);
      J << (x(0) > 0.0 ? -1.5 : 0.0), 1.0;
      return true;
    }
  };
  for (const bool corners : {false, true}) {
    Sharp c;
    Options o = Options::steps(0.05, 0.2, 1e-12, 200);
    o.corner_steps = corners;
    o.monitors = {bound_monitor(0, -1.0, 1.0, "x")};
    VectorXd x0(2), dir(2);
    x0 << -0.5, 1.0;
    dir << 1.0, 0.0;
    const Branch b = trace(c, x0, dir, o, 0);
    if (!corners) {
      EXPECT_NE(b.stop_reason.find("turns too fast"), std::string::npos) << b.stop_reason;
      EXPECT_NEAR(b.points.back().x(0), 0.0, 1e-5);  // stuck at the corner
      continue;
    }
    EXPECT_NE(b.stop_reason.find("reached x"), std::string::npos) << b.stop_reason;
    int sharp = 0;
    for (std::size_t i = 0; i < b.points.size(); ++i) {
      const VectorXd& x = b.points[i].x;
      EXPECT_NEAR(x(1), 1.0 + 1.5 * std::max(0.0, x(0)), 1e-12);
      if (i > 0 && std::acos(std::clamp(b.points[i].tangent.dot(b.points[i - 1].tangent), -1.0, 1.0)) > o.max_turn) ++sharp;
    }
    EXPECT_EQ(sharp, 1);
  }
}

// A fold where an orbit grazes a contact: p = 1 + (-x)^1.5 for x < 0 (the arm that reaches the
// contact: its tangent's p component vanishes like a square root) and p = 1 + x beyond (in
// contact: straight), so p turns at the corner x = 0, p = 1. Taken across by corner steps and
// located by the arms' tangent lines, kept once the test has jumped (near the corner the
// flattening arm's test is small, and the secant it got instead crept along that arm), with a
// probe past the meeting point when it falls next to one end: the fold to turning_tol in 7
// iterates (9 before).
TEST(Continuation, AFoldWhereOneArmFlattensIntoACornerIsLocatedToTheTurningTolerance) {
  struct Grazing : Problem {
    int dim() const override { return 2; }
    void residual(const VectorXd& x, VectorXd& F) const override {
      F.resize(1);
      F(0) = x(1) - 1.0 - (x(0) < 0.0 ? std::pow(-x(0), 1.5) : x(0));
    }
    bool jacobian(const VectorXd& x, MatrixXd& J) const override {
      J.resize(1, 2);
      J << (x(0) < 0.0 ? 1.5 * std::sqrt(-x(0)) : -1.0), 1.0;
      return true;
    }
  };
  Grazing g;
  Options o = Options::steps(0.05, 0.2, 1e-12, 200);
  o.corner_steps = true;
  o.turning_tol = 1e-9;
  auto fold = std::make_shared<CountingFold>(1, 1);
  o.monitors = {fold, bound_monitor(0, -1.0, 0.5, "x")};
  VectorXd x0(2), dir(2);
  x0 << -0.5, 1.0 + std::pow(0.5, 1.5);
  dir << 1.0, 0.0;
  const Branch b = trace(g, x0, dir, o, 0);
  EXPECT_NE(b.stop_reason.find("reached x"), std::string::npos) << b.stop_reason;
  int folds = 0;
  for (const auto& s : b.specials)
    if (s.kind == SpecialKind::fold) {
      ++folds;
      EXPECT_NEAR(s.point.x(1), 1.0, 1e-9);  // the turning value, p = 1
      EXPECT_NEAR(s.point.x(0), 0.0, 1e-5);  // p is flat in x there: x is looser
    }
  EXPECT_EQ(folds, 1);
  const int located = fold->calls - 2 * static_cast<int>(b.points.size());
  EXPECT_LE(located, 7) << "the fold took " << located << " iterates";
}

// Options::curved_predictor: the circle's points from a predictor bent by the curvature of the
// last two tangents need fewer corrector iterates than from the tangent alone, and every point
// is still on the circle.
TEST(Continuation, ACurvedPredictorNeedsFewerCorrectorIterates) {
  int newton[2] = {0, 0};
  for (const bool curved : {false, true}) {
    Circle c;
    Options o = Options::steps(0.2, 0.2, 1e-12, 40);
    o.curved_predictor = curved;
    VectorXd x0(2), dir(2);
    x0 << 2.0, 0.0;
    dir << 0.0, 1.0;
    const Branch b = trace(c, x0, dir, o, 0);
    ASSERT_GE(b.points.size(), 40u) << b.stop_reason;
    for (const auto& p : b.points) EXPECT_LE(std::fabs(p.x.norm() - 2.0), 1e-12);  // closed form
    newton[curved ? 1 : 0] = b.newton_total;
  }
  EXPECT_LT(newton[1], newton[0]) << "curved " << newton[1] << ", tangent " << newton[0];
}

namespace {
// atan(x) = p: Newton from |x| > 1.39 overshoots further at every step.
struct Atan : Problem {
  mutable int residuals = 0;
  int dim() const override { return 2; }
  void residual(const VectorXd& x, VectorXd& F) const override {
    ++residuals;
    F.resize(1);
    F(0) = std::atan(x(0)) - x(1);
  }
};
}  // namespace

// Options::max_correction: Newton on atan(x) = 0 from x = 2 overshoots further at every step
// (|x| > 1.39 diverges); the corrector gives up at the first step beyond the bound, saying why,
// instead of evaluating the residual ever farther away.
TEST(Continuation, ADivergingCorrectorStopsAtTheStepBound) {
  Atan a;
  Options o = Options::steps(0.05, 0.2, 1e-12, 10);
  o.max_correction = 10.0;
  VectorXd x0(2);
  x0 << 2.0, 0.0;
  const Correction c = correct(a, x0, 1, o);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.why.find("diverged"), std::string::npos) << c.why;
  // x: 2, -3.54, 13.95, -279: the third step is beyond 10; each iterate is a residual and a
  // difference Jacobian (3 residuals).
  EXPECT_LE(a.residuals, 3 * 3 + 1);
}

// Options::line_search: the same atan(x) = p from x = 2 (p = 0.3), where undamped Newton
// diverges, converges to the closed form x = tan(p) once each step is halved until |residual|
// falls: the first full step lands at x = -2.04 where |atan| is larger, half of it at -0.02.
TEST(Continuation, ALineSearchConvergesWhereUndampedNewtonDiverges) {
  Atan a;
  Options o = Options::steps(0.05, 0.2, 1e-12, 10);
  o.max_correction = 10.0;
  VectorXd x0(2);
  x0 << 2.0, 0.3;
  EXPECT_FALSE(correct(a, x0, 1, o).ok);
  o.line_search = true;
  const Correction c = correct(a, x0, 1, o);
  ASSERT_TRUE(c.ok) << c.why;
  EXPECT_NEAR(c.x(0), std::tan(0.3), 1e-12);
  EXPECT_EQ(c.x(1), 0.3);
}

// Options::newton_stall: Newton on x^3 - 2x + 2 = 0 from x = 0 cycles 0, 1, 0, 1, ... (the
// textbook example; residuals 2, 1, 2, 1). With a stall limit of 3 it gives up once its residual
// has stayed above its best (1) for 3 iterates, saying so; without, it runs all max_newton.
TEST(Continuation, ANewtonThatCyclesStopsWhenItStalls) {
  struct Cubic : Problem {
    mutable int residuals = 0;
    int dim() const override { return 2; }
    void residual(const VectorXd& x, VectorXd& F) const override {
      ++residuals;
      F.resize(1);
      F(0) = x(0) * x(0) * x(0) - 2.0 * x(0) + 2.0 + x(1);
    }
    bool jacobian(const VectorXd& x, MatrixXd& J) const override {
      J.resize(1, 2);
      J << 3.0 * x(0) * x(0) - 2.0, 1.0;
      return true;
    }
  };
  int used[2] = {0, 0};
  for (const int stall : {0, 3}) {
    Cubic f;
    Options o = Options::steps(0.05, 0.2, 1e-12, 10);
    o.newton_stall = stall;
    const Correction c = correct(f, VectorXd::Zero(2), 1, o);
    EXPECT_FALSE(c.ok);
    EXPECT_EQ(c.why.find("stalled") != std::string::npos, stall > 0) << c.why;
    used[stall > 0] = f.residuals;
  }
  EXPECT_EQ(used[0], 13);  // max_newton = 12 steps: 13 residuals
  EXPECT_EQ(used[1], 5);   // residuals 2, 1 (best), 2, 1, 2: three iterates without a new best
}

// Options::turn_steps on a branch with a kink like a DF gain's at a contact: x = c max(0, p)^1.5
// (c = 100), whose curvature is infinite at p = 0, so the steps must shrink there and grow back.
// Sized by the tangent's turn they reach p = 0.01 in fewer residual evaluations, every point on
// the curve (closed form) and no step turning more than max_turn.
TEST(Continuation, StepsSizedByTheTurnPassAKinkInFewerResiduals) {
  struct Kink : Problem {
    int dim() const override { return 2; }
    void residual(const VectorXd& x, VectorXd& F) const override {
      F.resize(1);
      F(0) = x(0) - 100.0 * std::pow(std::max(0.0, x(1)), 1.5);
    }
    bool jacobian(const VectorXd& x, MatrixXd& J) const override {
      J.resize(1, 2);
      J << 1.0, -150.0 * std::sqrt(std::max(0.0, x(1)));
      return true;
    }
  };
  int evals[2] = {0, 0};
  for (const bool turn : {false, true}) {
    Kink k;
    Options o = Options::steps(0.05, 0.2, 1e-12, 400);
    o.turn_steps = turn;
    o.newton_stall = turn ? 3 : 0;
    o.monitors = {bound_monitor(1, -1.0, 0.01, "p")};
    VectorXd x0(2), dir(2);
    x0 << 0.0, -0.5;
    dir << 0.0, 1.0;
    const Branch b = trace(k, x0, dir, o, 1);
    EXPECT_NE(b.stop_reason.find("reached p = 0.01"), std::string::npos) << b.stop_reason;
    for (std::size_t i = 0; i < b.points.size(); ++i) {
      const VectorXd& x = b.points[i].x;
      EXPECT_NEAR(x(0), 100.0 * std::pow(std::max(0.0, x(1)), 1.5), 1e-12);
      if (i > 0) EXPECT_LE(std::acos(std::clamp(b.points[i].tangent.dot(b.points[i - 1].tangent), -1.0, 1.0)), o.max_turn + 1e-12);
    }
    evals[turn] = b.residual_evals;
  }
  EXPECT_LT(evals[1], evals[0]) << "turn " << evals[1] << ", fixed " << evals[0];
}

// A fold at once past a flat stretch: p = g(x) with g = 1 for x <= 0 (a vertical line in x: the
// tangent's p component is zero, its sign noise) and 1 - c x + c x^2 beyond, which turns at
// x = 1/2 (p = 1 - c/4). A step from the line to x = 0.8 leaves it going down in p and ends
// going up: the fold lies inside it, though one end is flat. With c x alone (no turn) the
// corner where the branch leaves the line is no fold.
TEST(Continuation, AFoldRightAfterAFlatStretchIsFoundAndACornerIsNot) {
  struct Bend : Problem {
    double c = 0.3, q = 1.0;  // q = 0: no quadratic term, no fold
    int dim() const override { return 2; }
    void residual(const VectorXd& x, VectorXd& F) const override {
      F.resize(1);
      const double u = std::max(0.0, x(0));
      F(0) = x(1) - (1.0 - c * u + q * c * u * u);
    }
    bool jacobian(const VectorXd& x, MatrixXd& J) const override {
      const double u = std::max(0.0, x(0));
      J.resize(1, 2);
      J << (x(0) > 0.0 ? c - 2.0 * q * c * u : 0.0), 1.0;
      return true;
    }
  };
  for (const double q : {1.0, 0.0}) {
    Bend g;
    g.q = q;
    Options o = Options::steps(1.0, 1.0, 1e-12, 20);
    o.monitors = {fold_monitor(1, "p"), bound_monitor(0, -1.0, 1.2, "x")};
    VectorXd x0(2), dir(2);
    x0 << -0.2, 1.0;
    dir << 1.0, 0.0;
    const Branch b = trace(g, x0, dir, o, 0);
    EXPECT_NE(b.stop_reason.find("reached x"), std::string::npos) << b.stop_reason;
    std::vector<VectorXd> folds;
    for (const auto& s : b.specials)
      if (s.kind == SpecialKind::fold) folds.push_back(s.point.x);
    if (q == 0.0) {
      EXPECT_TRUE(folds.empty()) << "the corner where the branch leaves the line";
      continue;
    }
    ASSERT_EQ(folds.size(), 1u);
    EXPECT_NEAR(folds[0](0), 0.5, 1e-8);
    EXPECT_NEAR(folds[0](1), 1.0 - 0.3 / 4.0, 1e-12);
  }
}

// Spectrum::resolution: margins at round-off size (here the eigenvalue 1e-14 x on the circle,
// with a resolution of 1e-12) change sign where x does, but no iterate can locate that more
// finely than any point of the step: each change is then taken at the first iterate. Without a
// resolution the secant runs on to 1e-5 of the margins, several iterates.
TEST(Continuation, AStabilityChangeBetweenRoundOffMarginsTakesOneIterate) {
  struct Tiny : Stability {
    double resolution = 0.0;
    mutable int calls = 0;
    std::string name() const override { return "tiny"; }
    Spectrum operator()(const VectorXd& x) const override {
      ++calls;
      Spectrum s = eigenvalue_spectrum({cplx(1e-14 * x(0), 0.0)});
      s.resolution = resolution;
      return s;
    }
  };
  int located[2] = {0, 0};
  for (const double res : {0.0, 1e-12}) {
    Tiny st;
    st.resolution = res;
    const Branch b = circle_with(st);
    EXPECT_EQ(b.specials.size(), 2u);  // x = 0 at (0, +-2), found either way
    located[res > 0.0] = st.calls - static_cast<int>(b.points.size());
  }
  EXPECT_EQ(located[1], 2 * 2) << "one iterate and the located point itself, per change";
  EXPECT_GT(located[0], located[1]);
}
