// Statistical linearization (issue 6): closed forms of the seed's Duffing example, the two
// solvers against each other, delays, and the exact Fokker-Planck variance by quadrature.
#include <cmath>
#include <complex>
#include <numbers>

#include "dfcont/analysis/case.hpp"
#include "dfcont/models/builtin_models.hpp"
#include "dfcont/numerics/quadrature.hpp"
#include "test_util.hpp"

using namespace dfcont;
using std::numbers::pi;

namespace {
analysis::Case load(const std::string& name, std::vector<std::string> sets = {}) {
  return analysis::load_case(std::string(DFCONT_SOURCE_DIR) + "/cases/" + name, sets);
}
// Exact stationary variance of x'' + 2 xi x' + x + mu x^3 = w (intensity q): the Fokker-Planck
// density is proportional to exp(-(4 xi / q)(x^2/2 + mu x^4/4)) in x.
double exact_variance(double mu, double q_over_4xi) {
  auto p = [&](double x) { return std::exp(-(x * x / 2 + mu * x * x * x * x / 4) / q_over_4xi); };
  const double L = 60.0;
  const double z = numerics::integrate<double>(p, -L, L);
  const double m2 = numerics::integrate<double>([&](double x) { return x * x * p(x); }, -L, L);
  return m2 / z;
}
}  // namespace

TEST(Random, DuffingLinearizationClosedForm) {
  // Seed 3-76: sigma^2 = (-1 + sqrt(1 + 3 mu q / xi)) / (6 mu) = 10.6936641452 for mu = 0.1,
  // xi = 0.05, q = 9; the velocity variance is q/(4 xi) exactly (3-82).
  auto c = load("random_duffing.ini");
  const auto r = analysis::random_response(c.model, *c.random);
  const double s2 = (-1 + std::sqrt(1 + 3 * 0.1 * 9 / 0.05)) / (6 * 0.1);
  ASSERT_TRUE(r.frequency.converged && r.lyapunov.converged);
  EXPECT_TRUE(test::near_rel(r.frequency.sigma(0) * r.frequency.sigma(0), s2, 1e-10));
  EXPECT_TRUE(test::near_rel(r.lyapunov.sigma(0) * r.lyapunov.sigma(0), s2, 1e-10));
  EXPECT_NEAR(s2, 10.6936641452, 1e-9);
  EXPECT_TRUE(test::near_rel(r.stats.rms_qdot(0) * r.stats.rms_qdot(0), 45.0, 1e-10));
  // The seed's substitution reaches the same fixed point, in more iterations.
  c.random->substitution = true;
  const auto s = analysis::random_response(c.model, *c.random);
  ASSERT_TRUE(s.frequency.converged);
  EXPECT_TRUE(test::near_rel(s.frequency.sigma(0), r.frequency.sigma(0), 1e-10));
  EXPECT_GT(s.frequency.iterations, r.frequency.iterations);
}

TEST(Random, ExactFokkerPlanckVariance) {
  // Issue 6: 11.9557322 for mu = 0.1, q/(4 xi) = 45 (the seed's "about 10 percent" above 10.69).
  EXPECT_NEAR(exact_variance(0.1, 45.0), 11.9557321888, 1e-8);
  EXPECT_NEAR(exact_variance(0.0, 45.0), 45.0, 1e-9);  // linear check
}

TEST(Random, LyapunovAndFrequencyDomainAgreeOnTheWheelset) {
  // Delay-free wheelset (flange, Coulomb, yaw slider) on class 4, 5 and 6 track, both treatments
  // of the slider: the two solvers give the same sigmas to 1e-6.
  for (const char* cls : {"4", "5", "6"})
    for (const char* h : {"auxiliary", "narrowband"}) {
      auto c = load("wheelset_random.ini", {std::string("class=") + cls, std::string("hysteresis=") + h});
      const auto r = analysis::random_response(c.model, *c.random);
      ASSERT_TRUE(r.frequency.converged && r.lyapunov.converged) << cls << h;
      for (int i = 0; i < r.frequency.sigma.size(); ++i)
        EXPECT_TRUE(test::near_rel(r.frequency.sigma(i), r.lyapunov.sigma(i), 1e-6))
            << "class " << cls << " " << h << " " << r.unknowns[static_cast<std::size_t>(i)].label;
    }
}

TEST(Random, DelaysKeepVariancesAndNeedTheFrequencyDomain) {
  // Two identical oscillators, the second driven by the same white noise delayed by 2 s: each has
  // the linear variance Q/(2 c k) (m = 1); a delay does not change a stationary variance.
  io::CaseConfig cfg("", {"model.type=matrix", "model.V=1", "matrix.dofs=a, b", "matrix.M=1, 0; 0, 1",
                          "matrix.C=0.4, 0; 0, 0.4", "matrix.K=2, 0; 0, 2", "matrix.inputs=u1, u2",
                          "matrix.B=1, 0; 0, 1", "matrix.lag=0, 2", "element.s.kind=cubic", "element.s.c=1, 0",
                          "element.s.b=1, 0", "element.s.beta=0", "random.input=white", "random.Q=3"});
  auto m = models::build_model(cfg);
  auto o = analysis::RandomOptions::read(cfg, m);
  cfg.finish();
  const auto r = analysis::random_response(m, o);
  EXPECT_FALSE(r.lyapunov_run);
  EXPECT_TRUE(test::near_rel(r.stats.rms_q(0) * r.stats.rms_q(0), 3.0 / (2 * 0.4 * 2), 1e-9));
  EXPECT_TRUE(test::near_rel(r.stats.rms_q(1), r.stats.rms_q(0), 1e-9));
}

TEST(Random, AnUnstableFixedPointIsNoStationaryResponse) {
  // The softening Duffing oscillator x'' + 0.1 x' + x - 0.1 x^3 = w under noise of intensity 1:
  // a stable fixed point needs k_eq sigma^2 = Q/(2c) = 5 with k_eq = 1 - 0.3 sigma^2 > 0, at most
  // 1/1.2 (sigma^2 = 1/0.6); the frequency integrals, blind to the sign of k_eq, still have a fixed
  // point, where the linearized system diverges statically. It is refused, not written.
  EXPECT_TRUE(test::throws_with([] {
    auto c = load("random_duffing.ini", {"beta=-0.1", "Q=1"});
    analysis::random_response(c.model, *c.random);
  }, {"unstable", "no stationary response"}));
}

TEST(Random, BadInput) {
  EXPECT_TRUE(test::throws_with([] { load("wheelset_random.ini", {"w0=0"}); }, {"random.w0", "stationary"}));
  EXPECT_TRUE(test::throws_with([] { load("wheelset_random.ini", {"class=7"}); }, {"class 7"}));
  EXPECT_TRUE(test::throws_with([] { load("random_duffing.ini", {"input=pink"}); }, {"random.input", "pink"}));
}

#include "dfcont/analysis/validation.hpp"

TEST(Random, MonteCarloDuffingMatchesFokkerPlanck) {
  // CVODE Monte Carlo of the exact Duffing equation against the exact stationary variance
  // 11.9557 (Fokker-Planck; it depends on q/(4 xi) and mu only). To keep the run short the damping
  // is raised to xi = 1 with q = 180 (q/(4 xi) = 45 as in the case): shorter correlation time,
  // same exact variance. 16 paths x 2000 s, seed 20261212, noise knots every 0.1 s (its spectrum
  // is flat to 0.4 % at the 2 rad/s response, the variance bias is smaller still). Tolerance 2 %: at least the 95 % confidence
  // half-width of the estimate (asserted), and the linearization (10.69, 10.6 % low) is excluded.
  auto c = load("random_duffing.ini", {"matrix.C=2", "random.Q=180", "simulate.method=adams", "simulate.rtol=1e-6"});
  c.sim.quiet = true;
  const auto sl = analysis::random_response(c.model, *c.random);
  const auto mc = analysis::monte_carlo(c.model, *c.random, sl, c.sim, 16, 2000.0, 0.1, 20261212);
  const auto& x = mc.rows.front();
  const double var = x.simulated * x.simulated, ci_var = 2.0 * x.ci95 / x.simulated;  // relative, on the variance
  EXPECT_LT(ci_var, 0.02);
  EXPECT_TRUE(test::near_rel(var, 11.9557321888, 0.02)) << var << " +- " << ci_var * var;
  EXPECT_GT(var, 1.05 * sl.frequency.sigma(0) * sl.frequency.sigma(0));
}

TEST(Random, ContinuationInSpeedMatchesPointSolves) {
  // The fixed point continued in V by the continuation core: at branch points, a fresh Newton
  // solve of the model at that speed gives the same sigmas.
  auto c = load("wheelset_random.ini");
  const auto b = analysis::random_branch(c.model, *c.random, 30.0, 90.0);
  const auto P = b.points();
  ASSERT_GT(P.size(), 5u);
  EXPECT_NEAR(P.front()->values[0], 30.0, 1e-9);
  EXPECT_NEAR(P.back()->values[0], 90.0, 1e-9);
  for (std::size_t i = 0; i < P.size(); i += P.size() / 3) {
    auto m = c.model;
    m.set_parameter_value(P[i]->values[0]);
    const auto r = analysis::random_response(m, *c.random);
    for (int j = 0; j < r.frequency.sigma.size(); ++j)
      EXPECT_TRUE(test::near_rel(P[i]->values[1 + j], r.frequency.sigma(j), 1e-8)) << "V = " << P[i]->values[0];
  }
}

#include "dfcont/models/track_spectra.hpp"

TEST(Random, TrackSpectraAgainstPublishedValues) {
  // ERRI B176 high level against the GENSYS tabulation (rail-reference.md 3.1): in m^2/(1/m),
  // 2 pi S(Omega) at wavelengths 50, 10, 5 m is 2.3194e-4, 6.1608e-6, 7.3333e-7 (lateral) and
  // 4.0897e-4, 1.0863e-5, 1.2931e-6 (vertical), to 3e-5 (and to the 5 digits given).
  const auto lat = models::erri_b176("high", "lateral"), ver = models::erri_b176("high", "vertical");
  const double lam[] = {50, 10, 5}, L[] = {2.3194e-4, 6.1608e-6, 7.3333e-7}, Vv[] = {4.0897e-4, 1.0863e-5, 1.2931e-6};
  for (int i = 0; i < 3; ++i) {
    const double W = 2 * pi / lam[i];
    EXPECT_TRUE(test::near_rel(2 * pi * lat(W), L[i], 1e-4)) << lam[i];
    EXPECT_TRUE(test::near_rel(2 * pi * ver(W), Vv[i], 1e-4)) << lam[i];
  }
  // FRA class 4 alignment: k A Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2)) cm^2/(rad/m), k = 0.25.
  const auto f4 = models::fra_class(4, "alignment");
  const double W = 0.5;
  EXPECT_TRUE(test::near_rel(f4(W), 1e-4 * 0.25 * 0.3027 * 0.8245 * 0.8245 / (W * W * (W * W + 0.8245 * 0.8245)), 1e-12));
  // Unit conversion keeps the variance: int S_L dW_L = int S_m dW_m / l^2 (here over a band).
  const double l = 0.3048;
  const auto SL = models::in_model_units(lat, l);
  const double vm = numerics::integrate<double>(lat, 0.01, 2.0), vl = numerics::integrate<double>(SL, 0.01 * l, 2.0 * l);
  EXPECT_TRUE(test::near_rel(vl, vm / (l * l), 1e-10));
}

TEST(Random, SpatialSpectrumUsesTheFrequencyDomain) {
  // The wheelset on ERRI B176 high-level lateral alignment at 50 ft/s: the frequency-domain fixed
  // point converges; the Lyapunov solver declines (no shaping filter for this spectrum).
  auto c = load("wheelset_random_erri.ini");
  const auto r = analysis::random_response(c.model, *c.random);
  EXPECT_TRUE(r.frequency.converged);
  EXPECT_FALSE(r.lyapunov_run);
  EXPECT_GT(r.stats.rms_q(0), 0.0);
}

namespace {
// Stationary covariance of x' = A x + G w (w white, intensity Q) by the Lyapunov equation
// A P + P A^T + Q G G^T = 0, solved here by Kronecker products: independent of the library's solvers.
Eigen::MatrixXd covariance(const Eigen::MatrixXd& A, const Eigen::VectorXd& G, double Q) {
  const int n = static_cast<int>(A.rows());
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd L(n * n, n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) L.block(i * n, j * n, n, n) = A(i, j) * I + (i == j ? A : Eigen::MatrixXd::Zero(n, n));
  const Eigen::MatrixXd R = -Q * G * G.transpose();
  const Eigen::VectorXd p = L.partialPivLu().solve(Eigen::Map<const Eigen::VectorXd>(R.data(), n * n));
  return Eigen::Map<const Eigen::MatrixXd>(p.data(), n, n);
}
// M x'' + c x' + k x = b u on class-4 track u (S = K V/(w0^2 + w^2), K = 9.9e-5, V = 1, w0 = 1):
// the covariance of (x, x', u) and the acceleration row.
struct TrackOscillator {
  Eigen::MatrixXd P;
  Eigen::RowVectorXd acc;
  TrackOscillator(double M, double c, double k, double b) {
    Eigen::MatrixXd A(3, 3);
    A << 0, 1, 0, -k / M, -c / M, b / M, 0, 0, -1;
    P = covariance(A, Eigen::Vector3d(0, 0, 1), pi * 9.9e-5);
    acc = A.row(1);
  }
  double rms_x() const { return std::sqrt(P(0, 0)); }
  double rms_acc() const { return std::sqrt((acc * P * acc.transpose())(0, 0)); }
};
std::vector<std::string> track_matrix(std::vector<std::string> s) {
  for (const char* k : {"model.type=matrix", "model.V=1", "random.input=track", "random.class=4", "random.w0=1"})
    s.emplace_back(k);
  return s;
}
}  // namespace

TEST(Random, AccelerationRmsMatchesTheStateSpaceCovariance) {
  // 2 x'' + 0.5 x' + 100 x = 100 u + (a cubic spring with beta = 0): the frequency-domain rms of
  // x'' against the covariance of the state-space form (the test's own Lyapunov solve).
  io::CaseConfig cfg("", track_matrix({"matrix.dofs=x", "matrix.M=2", "matrix.C=0.5", "matrix.K=100",
                                       "matrix.inputs=u", "matrix.B=100", "element.s.kind=cubic", "element.s.c=1",
                                       "element.s.b=1", "element.s.beta=0"}));
  auto m = models::build_model(cfg);
  auto o = analysis::RandomOptions::read(cfg, m);
  cfg.finish();
  const auto r = analysis::random_response(m, o);
  const TrackOscillator exact(2.0, 0.5, 100.0, 100.0);
  EXPECT_TRUE(test::near_rel(r.stats.rms_q(0), exact.rms_x(), 1e-9));
  EXPECT_TRUE(test::near_rel(r.stats.rms_qddot(0), exact.rms_acc(), 1e-9)) << r.stats.rms_qddot(0);
  // White noise acting as a force: the acceleration PSD tends to a constant, no finite rms.
  auto w = load("random_duffing.ini");
  EXPECT_TRUE(std::isnan(analysis::random_response(w.model, *w.random).stats.rms_qddot(0)));
}

TEST(Random, StuckFrictionIsHeldAndTheLinkActsRigid) {
  // Mass a (1) on a spring (100) to the track and a damper (0.5); mass b (1) dragged by Coulomb
  // friction F0 on b - a, and held by a weak spring (1) and damper (0.01) so that the linear start
  // (F0 = 0) is stationary. The Gaussian gain sqrt(2/pi) F0/sigma_v grows without bound as
  // sigma_v -> 0, and with the link rigid the sigma_v it yields is sqrt(pi/2) sigma_F/F0 times the
  // one assumed, sigma_F = m_b rms(x'') of the rigid two-mass oscillator. Above that level the
  // friction stays stuck: sigma_v is held and the masses move as one (rms from the covariance).
  const TrackOscillator rigid(2.0, 0.51, 101.0, 100.0);
  const double F_lock = std::sqrt(pi / 2) * rigid.rms_acc();  // about; the weak spring adds 1 %
  auto solve = [&](double F0) {
    io::CaseConfig cfg("", track_matrix({"matrix.dofs=a, b", "matrix.M=1, 0; 0, 1", "matrix.C=0.5, 0; 0, 0.01",
                                         "matrix.K=100, 0; 0, 1", "matrix.inputs=u", "matrix.B=100; 0",
                                         "element.f.kind=coulomb", "element.f.c=-1, 1", "element.f.b=-1, 1",
                                         "element.f.F0=" + std::to_string(F0)}));
    auto m = models::build_model(cfg);
    auto o = analysis::RandomOptions::read(cfg, m);
    cfg.finish();
    return analysis::random_response(m, o);
  };
  const auto stuck = solve(2.0 * F_lock);
  ASSERT_TRUE(stuck.frequency.converged && stuck.lyapunov.converged) << stuck.frequency.why << stuck.lyapunov.why << stuck.lyapunov.residual;
  EXPECT_EQ(stuck.frequency.held.size(), 1u);
  EXPECT_FALSE(stuck.lyapunov.held.empty());  // there the stuck link's position sigma vanishes too
  for (int j = 0; j < 2; ++j) EXPECT_TRUE(test::near_rel(stuck.stats.rms_q(j), rigid.rms_x(), 1e-6)) << j;
  EXPECT_TRUE(test::near_rel(stuck.stats.rms_qddot(1), rigid.rms_acc(), 1e-6));
  // Below it the friction slips: a finite fixed point, nothing held, mass b lags behind.
  const auto slips = solve(0.5 * F_lock);
  ASSERT_TRUE(slips.frequency.converged);
  EXPECT_TRUE(slips.frequency.held.empty());
  ASSERT_TRUE(slips.lyapunov.converged && slips.lyapunov.held.empty());
  for (int i = 0; i < 2; ++i) EXPECT_TRUE(test::near_rel(slips.frequency.sigma(i), slips.lyapunov.sigma(i), 1e-6));
  EXPECT_LT(slips.stats.rms_q(1), 0.99 * slips.stats.rms_q(0));
}

TEST(Random, StuckFrictionBreaksAwayInASweep) {
  // The two masses of the test above, continued in V (the track spectrum, hence sigma_F, grows as
  // sqrt(V)) with F0 = 1.1 F_lock: the friction stays stuck up to V = 1.1^2 = 1.21, where the sweep
  // stops with that reason (the weak spring and damper on b, left out of F_lock, and the step of
  // 0.1 account for the margin).
  const TrackOscillator rigid(2.0, 0.51, 101.0, 100.0);
  const double F_lock = std::sqrt(pi / 2) * rigid.rms_acc();
  io::CaseConfig cfg("", track_matrix({"matrix.dofs=a, b", "matrix.M=1, 0; 0, 1", "matrix.C=0.5, 0; 0, 0.01",
                                       "matrix.K=100, 0; 0, 1", "matrix.inputs=u", "matrix.B=100; 0",
                                       "element.f.kind=coulomb", "element.f.c=-1, 1", "element.f.b=-1, 1",
                                       "element.f.F0=" + std::to_string(1.1 * F_lock)}));
  auto m = models::build_model(cfg);
  auto o = analysis::RandomOptions::read(cfg, m);
  cfg.finish();
  o.quiet = true;
  o.rel_tol = 1e-8;
  const auto sweep = analysis::random_branch(m, o, 0.9, 2.0);
  const auto& info = sweep.branches.front();
  EXPECT_NE(info.stop_reason.find("breaks away"), std::string::npos) << info.stop_reason;
  const double v_stop = sweep.points().back()->values[0];
  EXPECT_GT(v_stop, 1.17);
  EXPECT_LT(v_stop, 1.36);
}

#include "dfcont/problems/random_response.hpp"

TEST(Random, AStartWithTheFrictionStuckReachesTheSameFixedPoint) {
  // The light freight car with Table 2-3 friction on class-4 track (integrals to 1e-6): from the
  // friction-free linear model (the usual start) and from every friction element stuck (the start
  // used when that linear model is unstable, as for the loaded car), the same sigmas to 1e-5.
  auto c = load("freight_car_light.ini", {"friction=1", "viscous=0", "random.rel_tol=1e-6"});
  problems::RandomResponse rr(c.model, c.random->input, c.random->hysteresis);
  rr.set_rel_tol(1e-6);
  const auto usual = rr.solve(true, false, 1e-5);
  rr.set_stuck_start(true);
  const auto stuck = rr.solve(true, false, 1e-5);
  ASSERT_TRUE(usual.converged && stuck.converged) << usual.why << stuck.why;
  EXPECT_EQ(usual.held, stuck.held);
  for (int i = 0; i < usual.sigma.size(); ++i) {
    if (std::find(usual.held.begin(), usual.held.end(), i) != usual.held.end()) continue;  // floors differ
    EXPECT_TRUE(test::near_rel(usual.sigma(i), stuck.sigma(i), 1e-5)) << rr.unknowns()[static_cast<std::size_t>(i)].label;
  }
}

TEST(Random, BandRmsMatchesTheTransferFunction) {
  // rms_band = 2, 10 rad/s on 2 x'' + 0.5 x' + 100 x = 100 u, class-4 track: the band's rms of x
  // and x'' against the test's own quadrature of |H|^2 S, H = 100/(100 - 2 w^2 + 0.5 j w),
  // S = 9.9e-5/(1 + w^2); the full-band figures are unchanged by the option.
  io::CaseConfig cfg("", track_matrix({"matrix.dofs=x", "matrix.M=2", "matrix.C=0.5", "matrix.K=100",
                                       "matrix.inputs=u", "matrix.B=100", "element.s.kind=cubic", "element.s.c=1",
                                       "element.s.b=1", "element.s.beta=0", "random.rms_band=2, 10"}));
  auto m = models::build_model(cfg);
  auto o = analysis::RandomOptions::read(cfg, m);
  cfg.finish();
  const auto r = analysis::random_response(m, o);
  ASSERT_TRUE(r.band.has_value());
  auto psd = [](double w) { return std::norm(100.0 / std::complex<double>(100 - 2 * w * w, 0.5 * w)) * 9.9e-5 / (1 + w * w); };
  const double vx = numerics::integrate<double>(psd, 2.0, 10.0);
  const double va = numerics::integrate<double>([&](double w) { return std::pow(w, 4) * psd(w); }, 2.0, 10.0);
  EXPECT_TRUE(test::near_rel(r.band->rms_q(0), std::sqrt(vx), 1e-9));
  EXPECT_TRUE(test::near_rel(r.band->rms_qddot(0), std::sqrt(va), 1e-9));
  EXPECT_TRUE(test::near_rel(r.stats.rms_qddot(0), TrackOscillator(2.0, 0.5, 100.0, 100.0).rms_acc(), 1e-9));
  EXPECT_TRUE(test::throws_with([] { load("wheelset_random.ini", {"rms_band=3"}); }, {"random.rms_band", "lo, hi"}));
}
