// Time integration of the models' exact nonlinear equations (CVODE with switching events),
// against closed forms of friction and hysteresis.
#include <cmath>
#include <numbers>

#include "dfcont/analysis/case.hpp"
#include "dfcont/elements/builtin.hpp"
#include "dfcont/models/builtin_models.hpp"
#include "dfcont/simulation/integrator.hpp"
#include "test_util.hpp"

using namespace dfcont;
using std::numbers::pi;

namespace {
model::Model matrix(std::vector<std::string> sets) {
  sets.insert(sets.begin(), {"model.type=matrix", "model.V=1"});
  io::CaseConfig cfg("", sets);
  auto m = models::build_model(cfg);
  cfg.finish();
  return m;
}
Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd x(static_cast<int>(v.size()));
  int i = 0;
  for (double a : v) x(i++) = a;
  return x;
}
}  // namespace

TEST(Simulation, CoulombOscillatorDecaysLinearlyAndSticks) {
  // m q'' + k q + F0 sgn(q') = 0 from rest at q0: turning points every half period pi sqrt(m/k),
  // each 2 F0/k smaller (4 F0/k per cycle); it sticks at the first turning point with |q| <= F0/k.
  // m = 1, k = 4, F0 = 0.1, q0 = 1.01: q(j pi/2) = (-1)^j (1.01 - 0.05 j), stuck at +0.01 after j = 20.
  auto m = matrix({"matrix.dofs=q", "matrix.M=1", "matrix.K=4", "element.f.kind=spring_coulomb", "element.f.c=1",
                   "element.f.b=1", "element.f.Ks=0", "element.f.F0=0.1"});
  simulation::HybridOde ode(m);
  simulation::Integrator in(ode, 0.0, ode.initial_state(vec({1.01}), vec({0.0})));
  for (int j = 1; j <= 24; ++j) {
    in.advance(j * pi / 2);
    const double expect = j <= 20 ? std::pow(-1.0, j) * (1.01 - 0.05 * j) : 0.01;
    EXPECT_NEAR(in.y()[0], expect, 1e-6) << "half period " << j;  // CVODE rtol 1e-9 over 12 periods
  }
  EXPECT_EQ(ode.stuck_count(), 1);
  EXPECT_NEAR(in.y()[1], 0.0, 1e-9);
}

TEST(Simulation, CoulombEnergyPerCycleIs4F0A) {
  // A Coulomb element driven by z = A cos(w t) dissipates 4 F0 A per cycle (its loop is a rectangle).
  auto m = matrix({"matrix.dofs=q", "matrix.M=1", "matrix.K=1", "matrix.inputs=z", "matrix.B=0",
                   "element.f.kind=coulomb", "element.f.c=0", "element.f.b=0", "element.f.g=1",
                   "element.f.F0=2.5"});
  simulation::HybridOde ode(m);
  const double A = 0.7, w = 1.3, T = 2 * pi / w;
  ode.set_input({w, A, {}, nullptr});
  simulation::Integrator in(ode, 0.0, ode.initial_state(vec({0.0}), vec({0.0})));
  in.advance(0.25 * T);  // away from the turning point at t = 0
  const int N = 20000;
  double E = 0.0, z0 = ode.element_input(0, in.t(), in.y().data()), f0 = ode.element_force(0, in.t(), in.y().data());
  for (int i = 1; i <= N; ++i) {
    in.advance(0.25 * T + T * i / N);
    const double z = ode.element_input(0, in.t(), in.y().data()), f = ode.element_force(0, in.t(), in.y().data());
    E += 0.5 * (f + f0) * (z - z0);
    z0 = z, f0 = f;
  }
  EXPECT_TRUE(test::near_rel(E, 4 * 2.5 * A, 1e-6));
  EXPECT_EQ(in.events(), 2);  // two reversals of the rate per cycle
}

TEST(Simulation, JenkinsLoopIsTheExactPlayOperatorLoop) {
  // The series spring-slider driven by z = A cos(w t): simulated moment against the exact play
  // operator (Jenkins::advance), and the loop area 4 K psi0 (A - psi0).
  const double K = 105630, psi0 = 0.004363, A = 0.01, w = 13.0, T = 2 * pi / w;
  auto m = matrix({"matrix.dofs=q", "matrix.M=1", "matrix.K=1", "matrix.inputs=z", "matrix.B=0",
                   "element.j.kind=jenkins", "element.j.c=0", "element.j.b=0", "element.j.g=1",
                   "element.j.K=" + fmt(K), "element.j.psi0=" + fmt(psi0)});
  simulation::HybridOde ode(m);
  ode.set_input({w, A, {}, nullptr});
  simulation::Integrator in(ode, 0.0, ode.initial_state(vec({0.0}), vec({0.0})));
  elements::Jenkins exact("j", K, psi0, 2.0);
  double s = A;  // the slider starts centred on z(0) = A
  in.advance(T);
  const int N = 4000;
  double E = 0.0, z0 = ode.element_input(0, in.t(), in.y().data()), f0 = ode.element_force(0, in.t(), in.y().data());
  for (int i = 1; i <= N; ++i) {
    const double t = T + T * i / N;
    in.advance(t);
    const double z = ode.element_input(0, in.t(), in.y().data()), f = ode.element_force(0, in.t(), in.y().data());
    exact.advance(z, &s);  // exact for the monotone pieces between samples
    if (i > N / 4) { EXPECT_NEAR(f, exact.force(z, 0.0, &s), 1e-6 * K * psi0) << "t = " << t; }
    E += 0.5 * (f + f0) * (z - z0);
    z0 = z, f0 = f;
  }
  EXPECT_TRUE(test::near_rel(E, 4 * K * psi0 * (A - psi0), 1e-5));
}

TEST(Simulation, RateLawOnVelocityInputIsRejected) {
  auto m = matrix({"matrix.dofs=q", "matrix.M=1", "matrix.K=1", "element.f.kind=coulomb", "element.f.d=1",
                   "element.f.b=1", "element.f.F0=1"});
  EXPECT_TRUE(test::throws_with([&] { simulation::HybridOde ode(m); }, {"simulation", "velocities"}));
}

TEST(Simulation, StuckMassBreaksAwayWhenTheForceReachesF0) {
  // m q'' + F0 sgn(q') = A sin(w t) from rest: stuck until A sin(w t0) = F0, then (m = 1)
  // q(t) = -(A/w^2)[sin wt - sin wt0 - w cos wt0 (t - t0)] - F0 (t - t0)^2 / 2 while q' > 0.
  const double A = 1.0, w = 1.0, F0 = 0.5, t0 = std::asin(F0 / A) / w;
  auto m = matrix({"matrix.dofs=q", "matrix.M=1", "matrix.inputs=F", "matrix.B=1",
                   "matrix.lag=" + fmt(pi / (2 * w)), "element.f.kind=coulomb", "element.f.c=1", "element.f.b=1",
                   "element.f.F0=" + fmt(F0)});
  simulation::HybridOde ode(m);
  ode.set_input({w, A, {}, nullptr});
  simulation::Integrator in(ode, 0.0, ode.initial_state(vec({0.0}), vec({0.0})));
  in.advance(0.9 * t0);
  EXPECT_EQ(in.y()[0], 0.0);
  EXPECT_EQ(ode.stuck_count(), 1);
  for (double dt : {0.1, 0.3, 0.5}) {
    const double t = t0 + dt;
    in.advance(t);
    const double q = -(A / (w * w)) * (std::sin(w * t) - std::sin(w * t0) - w * std::cos(w * t0) * dt) - 0.5 * F0 * dt * dt;
    EXPECT_NEAR(in.y()[0], q, 1e-8) << "t - t0 = " << dt;
  }
}

TEST(Simulation, TwoFrictionsOnOneMotionActAsOne) {
  // The test above with its friction split into two elements of F0/2 on the same motion (as the
  // freight car's two vertical frictions on d phi_C): their stuck constraints are the same row, so
  // the constraint force is not unique; the motion is, and follows the same closed form.
  const double A = 1.0, w = 1.0, F0 = 0.5, t0 = std::asin(F0 / A) / w;
  auto m = matrix({"matrix.dofs=q", "matrix.M=1", "matrix.inputs=F", "matrix.B=1",
                   "matrix.lag=" + fmt(pi / (2 * w)), "element.f.kind=coulomb", "element.f.c=1", "element.f.b=1",
                   "element.f.F0=" + fmt(F0 / 2), "element.g.kind=coulomb", "element.g.c=1", "element.g.b=1",
                   "element.g.F0=" + fmt(F0 / 2)});
  simulation::HybridOde ode(m);
  ode.set_input({w, A, {}, nullptr});
  simulation::Integrator in(ode, 0.0, ode.initial_state(vec({0.0}), vec({0.0})));
  in.advance(0.9 * t0);
  EXPECT_NEAR(in.y()[0], 0.0, 1e-12);  // (the minimum-norm forces leave a rounding-level drift)
  EXPECT_EQ(ode.stuck_count(), 2);
  for (double dt : {0.1, 0.3, 0.5}) {
    const double t = t0 + dt;
    in.advance(t);
    const double q = -(A / (w * w)) * (std::sin(w * t) - std::sin(w * t0) - w * std::cos(w * t0) * dt) - 0.5 * F0 * dt * dt;
    EXPECT_NEAR(in.y()[0], q, 1e-8) << "t - t0 = " << dt;
  }
}

TEST(Simulation, StickSlipEventsAgreeWithTheRegularisedLaw) {
  // Two integrations of the Table 2-1 wheelset (flange, lateral Coulomb, yaw slider) at 80 ft/s
  // from y = 0.035 ft: exact stick/slip events and F0 tanh(z'/eps) with eps = 1e-6 ft/s must give
  // the same motion to within the regularisation's effect.
  auto m = analysis::load_case(std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini", {"V=80"}).model;
  auto run = [&](bool reg) {
    simulation::HybridOde ode(m, {reg, 1e-6});
    simulation::Integrator in(ode, 0.0, ode.initial_state(vec({0.035, 0.0}), vec({0.0, 0.0})));
    std::vector<double> y;
    for (int k = 1; k <= 40; ++k) {
      in.advance(0.05 * k);
      y.push_back(in.y()[0]);
    }
    return y;
  };
  const auto a = run(false), b = run(true);
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(a[k], b[k], 2e-4 * 0.035) << "t = " << 0.05 * (k + 1);
}
