// The generic continuation core on problems with closed-form answers.
#include <cmath>

#include "dfcont/continuation/continuation.hpp"
#include "test_util.hpp"

using namespace dfcont::continuation;

namespace {
// Circle x^2 + y^2 = r^2: folds in x at (+-r, 0).
struct Circle : Problem {
  double r = 2.0;
  int dim() const override { return 2; }
  void residual(const VectorXd& x, VectorXd& F) const override {
    F.resize(1);
    F(0) = x(0) * x(0) + x(1) * x(1) - r * r;
  }
};
// Residual that is never zero near the start: the corrector must fail and say so.
struct NoRoot : Problem {
  int dim() const override { return 2; }
  void residual(const VectorXd& x, VectorXd& F) const override {
    F.resize(1);
    F(0) = 1.0 + x(0) * x(0);
  }
};
}  // namespace

TEST(Continuation, CircleFoldsAndLoopClosure) {
  Circle c;
  Options o;
  o.fold_index = 1;  // folds where the tangent's y component changes sign: (0, +-r)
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
    if (s.kind != "fold") continue;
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
  o.bounds = {{0, -1.0, 10.0, "x"}};
  o.events = {{"y=1", [](const VectorXd& x) { return x(1) - 1.0; }, false}};
  VectorXd x0(2), dir(2);
  x0 << 2.0, 0.0;
  dir << 0.0, 1.0;
  const Branch b = trace(c, x0, dir, o, 0);
  EXPECT_NE(b.stop_reason.find("reached x = -1"), std::string::npos) << b.stop_reason;
  EXPECT_NEAR(b.points.back().x(0), -1.0, 1e-9);
  bool event = false;
  for (const auto& s : b.specials)
    if (s.kind == "event:y=1") {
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
