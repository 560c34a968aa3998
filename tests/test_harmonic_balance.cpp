// Harmonic balance: AFT against closed forms and quadrature, the analytic Jacobian against
// differences, H = 1 against the DF problems, forced Duffing folds against shooting and NLvib's
// published values, Hill's multipliers against Liouville's formula and the averaged equations.
#include <cmath>
#include <numbers>

#include "dfcont/analysis/forced.hpp"
#include "dfcont/analysis/hunting.hpp"
#include "dfcont/elements/builtin.hpp"
#include "dfcont/numerics/fourier.hpp"
#include "dfcont/problems/harmonic_balance.hpp"
#include "dfcont/simulation/hybrid_ode.hpp"
#include "dfcont/simulation/steady_state.hpp"
#include "test_util.hpp"

using namespace dfcont;
using core::MatrixXd;
using core::VectorXd;
using problems::HarmonicBalance;
using problems::HarmonicSetup;

namespace {

const double kPi = std::numbers::pi;

std::string case_path(const char* name) { return std::string(DFCONT_SOURCE_DIR) + "/cases/" + name; }

HarmonicSetup harmonics(int H, int N = 0, bool describing = false) {
  HarmonicSetup s;
  s.harmonics = H;
  s.samples = N;
  s.describing = describing;
  return s;
}

// Largest difference between the analytic Jacobian and central differences, relative to |J|.
double jacobian_error(const HarmonicBalance& hb, const VectorXd& x) {
  MatrixXd J, Jn(hb.dim() - 1, hb.dim());
  hb.jacobian(x, J);
  VectorXd Fp, Fm;
  for (int c = 0; c < hb.dim(); ++c) {
    const double h = 1e-6 * std::max(std::fabs(x(c)), 1e-4 * hb.scale()(c));
    VectorXd xp = x, xm = x;
    xp(c) += h, xm(c) -= h;
    hb.residual(xp, Fp), hb.residual(xm, Fm);
    Jn.col(c) = (Fp - Fm) / (2.0 * h);
  }
  return (J - Jn).cwiseAbs().maxCoeff() / J.cwiseAbs().maxCoeff();
}

// Frequencies of the located folds of a forced record, ascending.
// A hunting case's nonlinear critical speed by harmonic balance at each H, relative to `exact`;
// stops at the first H without one (a failure then shows in the caller's size check).
std::vector<double> critical_speed_errors(const std::string& file, double exact, std::initializer_list<int> orders) {
  analysis::HuntingCase hc = analysis::load_hunting_case(case_path(file.c_str()));
  hc.options.quiet = true;
  std::vector<double> err;
  for (int H : orders) {
    hc.options.harmonics = harmonics(H);
    const core::BranchRecord r = analysis::trace_hunting(hc.model, hc.options);
    const auto& v = r.result("nonlinear_critical_speed")->value;
    EXPECT_TRUE(v.has_value()) << file << ", H = " << H;
    if (!v) break;
    err.push_back(*v / exact - 1.0);
  }
  return err;
}

std::vector<double> fold_frequencies(const core::BranchRecord& r) {
  std::vector<double> w;
  for (const auto& s : r.specials)
    if (s.kind == core::SpecialKind::fold || s.kind == core::SpecialKind::jump_up || s.kind == core::SpecialKind::jump_down)
      w.push_back(r.value(s.row, "omega"));
  std::sort(w.begin(), w.end());
  return w;
}

core::BranchRecord duffing_branch(std::optional<HarmonicSetup> h, std::vector<std::string> sets = {}) {
  analysis::ForcedCase fc = analysis::load_forced_case(case_path("duffing_hardening.ini"), sets);
  fc.options.quiet = true;
  fc.options.harmonics = h;
  return analysis::trace_forced(fc.model, fc.options);
}

}  // namespace

TEST(Fourier, AliasingRuleForTheCubic) {
  // df-reference.md section 9: x = sin t + 0.2 sin 3t through x^3 has b1 = 0.66, b3 = 0.056;
  // N = 12 < (3 + 1) 3 + 1 aliases b3 to 0.058, N = 13 is exact.
  for (int N : {12, 13}) {
    const numerics::FourierBasis b(3, N);
    VectorXd X = VectorXd::Zero(b.size());
    X(numerics::FourierBasis::sin_index(1)) = 1.0;
    X(numerics::FourierBasis::sin_index(3)) = 0.2;
    const VectorXd x = b.synthesis() * X;
    const VectorXd F = b.analysis() * x.array().cube().matrix();
    EXPECT_NEAR(F(numerics::FourierBasis::sin_index(1)), 0.66, 1e-12);
    EXPECT_NEAR(F(numerics::FourierBasis::sin_index(3)), N == 12 ? 0.058 : 0.056, 1e-12) << "N = " << N;
  }
  EXPECT_EQ(numerics::FourierBasis::aliasing_free(3, 3), 13);
}

TEST(HarmonicBalance, CoulombCoefficientsAreExactAndSmooth) {
  // F0 sgn(zdot) for zdot = cos t + 0.4 cos 2t - 0.3 sin 3t: the evaluator integrates between the
  // located crossings; reference by midpoint quadrature with 2^21 points (error ~1e-6 at a jump).
  const numerics::FourierBasis b(3, 64);
  const auto e = std::make_shared<elements::SpringCoulomb>("f", "coulomb", 0.0, 2.5);
  const auto ev = problems::aft_forces(e, b);
  VectorXd V = VectorXd::Zero(b.size());
  V(1) = 1.0, V(3) = 0.4, V(6) = -0.3;
  problems::HarmonicForce hf;
  ev->evaluate(VectorXd::Zero(b.size()), V, 1.0, true, hf);
  const int M = 1 << 21;
  VectorXd ref = VectorXd::Zero(b.size());
  for (int i = 0; i < M; ++i) {
    const double t = 2.0 * kPi * (i + 0.5) / M;
    const Eigen::RowVectorXd r = b.row(t);
    const double f = 2.5 * (r.dot(V) > 0 ? 1.0 : -1.0);
    ref(0) += f / M;
    for (int c = 1; c < b.size(); ++c) ref(c) += 2.0 * f * r(c) / M;
  }
  EXPECT_LT((hf.F - ref).cwiseAbs().maxCoeff(), 1e-5);
  // Pure sine: the describing function 4 F0 / pi (seed 3-9).
  VectorXd S = VectorXd::Zero(b.size());
  S(2) = 1.0;
  ev->evaluate(VectorXd::Zero(b.size()), S, 1.0, true, hf);
  EXPECT_NEAR(hf.F(2), 4.0 * 2.5 / kPi, 1e-13);
  // dF/dV against differences of the evaluator itself.
  ev->evaluate(VectorXd::Zero(b.size()), V, 1.0, true, hf);
  problems::HarmonicForce p, m;
  for (int c = 0; c < b.size(); ++c) {
    VectorXd Vp = V, Vm = V;
    Vp(c) += 1e-7, Vm(c) -= 1e-7;
    ev->evaluate(VectorXd::Zero(b.size()), Vp, 1.0, false, p);
    ev->evaluate(VectorXd::Zero(b.size()), Vm, 1.0, false, m);
    EXPECT_LT(((p.F - m.F) / 2e-7 - hf.Fv.col(c)).cwiseAbs().maxCoeff(), 1e-6) << "column " << c;
  }
}

TEST(HarmonicBalance, CoulombFindsThreeCrossingsBetweenTwoSamples) {
  // zdot = sin u (sin^2 u - d), u = t - 0.05, d = 1e-4: a rate that flattens as it crosses zero
  // crosses it three times (u = 0, +-asin 0.01) within one of the 32 samples' intervals (0.196 rad),
  // with the same sign of zdot' at both samples, twice a period. The pair between them carries
  // 2 F0 over 0.02 rad; reference by midpoint quadrature with 2^21 points.
  const numerics::FourierBasis b(3, 32);
  const auto e = std::make_shared<elements::SpringCoulomb>("f", "coulomb", 0.0, 2.5);
  const auto ev = problems::aft_forces(e, b);
  const double s = 0.05, d = 1e-4;
  VectorXd V = VectorXd::Zero(b.size());
  // sin^3 u = (3 sin u - sin 3u) / 4; sin k(t - s) = sin kt cos ks - cos kt sin ks.
  for (const auto& [k, c] : {std::pair{1, 0.75 - d}, std::pair{3, -0.25}}) {
    V(numerics::FourierBasis::sin_index(k)) += c * std::cos(k * s);
    V(numerics::FourierBasis::cos_index(k)) -= c * std::sin(k * s);
  }
  for (double u : {0.0, std::asin(0.01), -std::asin(0.01)}) ASSERT_NEAR(b.row(u + s).dot(V), 0.0, 1e-15);
  problems::HarmonicForce hf;
  ev->evaluate(VectorXd::Zero(b.size()), V, 1.0, false, hf);
  const int M = 1 << 21;
  VectorXd ref = VectorXd::Zero(b.size());
  for (int i = 0; i < M; ++i) {
    const Eigen::RowVectorXd r = b.row(2.0 * kPi * (i + 0.5) / M);
    const double f = 2.5 * (r.dot(V) > 0 ? 1.0 : -1.0);
    ref(0) += f / M;
    for (int c = 1; c < b.size(); ++c) ref(c) += 2.0 * f * r(c) / M;
  }
  EXPECT_LT((hf.F - ref).cwiseAbs().maxCoeff(), 1e-5);
}

// Midpoint quadrature of an element's law over one period of z = E Z (2^21 points): the
// reference for coefficients integrated between located crossings.
VectorXd quadrature(const elements::Element& e, const numerics::FourierBasis& b, const VectorXd& Z) {
  const int M = 1 << 21;
  VectorXd ref = VectorXd::Zero(b.size());
  for (int i = 0; i < M; ++i) {
    const Eigen::RowVectorXd r = b.row(2.0 * kPi * (i + 0.5) / M);
    const double f = e.force(r.dot(Z), 0.0, nullptr);
    ref(0) += f / M;
    for (int c = 1; c < b.size(); ++c) ref(c) += 2.0 * f * r(c) / M;
  }
  return ref;
}

TEST(HarmonicBalance, PiecewiseLinearLawsAreIntegratedExactly) {
  // A contact (push only, preloaded), a deadband and a stop, driven by bias + 3 harmonics, with
  // only 16 samples: the ramps are integrated between the located crossings of their kinks, so
  // the coefficients equal quadrature of the law (2^21 points, error ~1e-12 here) and dF/dZ
  // equals differences of the evaluator.
  const numerics::FourierBasis b(3, 16);
  VectorXd Z = VectorXd::Zero(b.size());
  Z << 0.1, 0.5, 0.2, -0.15, 0.0, 0.0, 0.05;
  const std::vector<elements::ElementPtr> laws = {
      std::make_shared<elements::Contact>("rail", 20840.0, 0.3),
      std::make_shared<elements::PiecewiseLinear>("db", "deadband", 0.0, 1e4, 0.2),
      std::make_shared<elements::PiecewiseLinear>("stop", "stop", 500.0, 5500.0, 0.35)};
  for (const auto& e : laws) {
    const auto ev = problems::aft_forces(e, b);
    problems::HarmonicForce hf;
    ev->evaluate(Z, b.derivative() * Z, 1.0, true, hf);
    const VectorXd ref = quadrature(*e, b, Z);
    EXPECT_LT((hf.F - ref).cwiseAbs().maxCoeff(), 1e-10 * ref.norm()) << e->kind();
    MatrixXd J(b.size(), b.size());
    for (int c = 0; c < b.size(); ++c) {
      VectorXd Zp = Z, Zm = Z;
      Zp(c) += 1e-6, Zm(c) -= 1e-6;
      problems::HarmonicForce up, down;
      ev->evaluate(Zp, b.derivative() * Zp, 1.0, false, up);
      ev->evaluate(Zm, b.derivative() * Zm, 1.0, false, down);
      J.col(c) = (up.F - down.F) / 2e-6;
    }
    EXPECT_LT((J - hf.Fz).cwiseAbs().maxCoeff(), 1e-6 * J.norm()) << e->kind();
  }
}

TEST(HarmonicBalance, ContactBetweenTwoSamplesIsFound) {
  // A one-sided spring (clearance 0.1) touched by z = 0.1 - R + d + R cos(t - pi/8), R = 0.1,
  // d = 1e-5: in contact only for |t - pi/8| < sqrt(2 d / R) = 0.014 rad, midway between two of
  // the 8 samples. The sample signs never see it; the located maximum of z does, and the mean
  // force equals quadrature (about 7e-4 of K d: missing the contact would give zero).
  const numerics::FourierBasis b(1, 8);
  const auto e = std::make_shared<elements::OneSided>("sb", 7.16e6, 0.1, 0.0);
  const double R = 0.1, d = 1e-5, t0 = kPi / 8.0;
  VectorXd Z(3);
  Z << 0.1 - R + d, R * std::cos(t0), R * std::sin(t0);
  problems::HarmonicForce hf;
  problems::aft_forces(e, b)->evaluate(Z, b.derivative() * Z, 1.0, false, hf);
  const VectorXd ref = quadrature(*e, b, Z);
  ASSERT_GT(ref(0), 1e-4 * 7.16e6 * d);
  EXPECT_NEAR(hf.F(0), ref(0), 1e-6 * ref(0));
}

TEST(HarmonicBalance, JacobianMatchesDifferences) {
  // The chain rule through the transforms, on the wheelset (Coulomb, Jenkins slider, deadband
  // flange) at a DF locus point raised to H = 3, and on the forced Duffing at H = 5.
  analysis::HuntingCase hc = analysis::load_hunting_case(case_path("wheelset_deadband.ini"));
  const problems::LimitCycle lc(hc.model, 0);
  hc.options.quiet = true;
  const core::BranchRecord df = analysis::trace_hunting(hc.model, hc.options);
  const core::Row& row = df.rows[df.rows.size() / 2];
  HarmonicBalance hb(hc.model, 0, harmonics(3));
  VectorXd x = hb.lift(lc.X(row.x), row.x(lc.iw()), row.x(lc.ip()));
  for (int j = 0; j < hc.model.n(); ++j) x(hb.iq(j, 3)) = 0.1 * x(hb.iq(j, 1)), x(hb.iq(j, 6)) = -0.05 * x(hb.iq(j, 1));
  hb.set_reference(x);
  EXPECT_LT(jacobian_error(hb, x), 1e-6);

  analysis::ForcedCase fc = analysis::load_forced_case(case_path("duffing_hardening.ini"));
  model::VectorXcd shape(1);
  shape(0) = 1.0;
  HarmonicBalance f(fc.model, shape, problems::Sweep::frequency, 0.5, harmonics(5));
  VectorXd y = VectorXd::Zero(f.dim());
  y(1) = 2.0, y(2) = -1.0, y(5) = 0.1, y(8) = 0.02, y(f.ifree()) = 1.3;
  f.set_reference(y);
  EXPECT_LT(jacobian_error(f, y), 1e-7);
}

TEST(HarmonicBalance, FirstHarmonicReproducesTheDescribingFunctionProblems) {
  // H = 1 with the elements' describing functions is the DF problem with a bias unknown: at
  // every DF locus point of the wheelset (Coulomb, Jenkins, deadband) Newton at the DF amplitude
  // returns the DF speed and frequency to 1e-10, with zero bias.
  analysis::HuntingCase hc = analysis::load_hunting_case(case_path("wheelset_deadband.ini"));
  hc.options.quiet = true;
  const core::BranchRecord df = analysis::trace_hunting(hc.model, hc.options);
  const problems::LimitCycle lc(hc.model, 0);
  HarmonicBalance hb(hc.model, 0, harmonics(1, 0, true));
  HarmonicBalance aft(hc.model, 0, harmonics(1, 4096));
  int checked = 0;
  for (std::size_t i = 0; i < df.rows.size(); i += 7) {
    const core::Row& row = df.rows[i];
    const double p = row.x(lc.ip()), w = row.x(lc.iw());
    for (HarmonicBalance* h : {&hb, &aft}) {
      const VectorXd guess = h->lift(lc.X(row.x), w * (1 + 1e-3), p * (1 - 1e-3));
      h->set_reference(guess);
      const core::Correction c = core::correct(*h, guess, h->iA(), core::Options::steps(0.02, 0.1, 1e-12, 10));
      ASSERT_TRUE(c.ok) << "row " << i << ": " << c.why;
      // AFT of laws with kinks converges as N^-2 (df-reference.md section 9): 1e-6 at N = 4096.
      const double tol = h == &hb ? 1e-10 : 1e-6;
      EXPECT_NEAR(c.x(h->ip()) / p, 1.0, tol) << "row " << i;
      EXPECT_NEAR(c.x(h->iw()) / w, 1.0, tol) << "row " << i;
      if (h == &hb) {
        EXPECT_LT(std::fabs(c.x(h->iq(0, 0))), 1e-12 * row.x(lc.iA()));
      }
    }
    ++checked;
  }
  EXPECT_GT(checked, 5);
  // Forced Duffing: the H = 1 folds are the DF folds (df-reference.md section 11 closed form),
  // both with describing functions and with AFT (exact for the cubic at N >= 5).
  const std::vector<double> ref = fold_frequencies(duffing_branch(std::nullopt));
  ASSERT_EQ(ref.size(), 2u);
  EXPECT_NEAR(ref[0], 1.21609809, 1e-8);
  EXPECT_NEAR(ref[1], 1.40042939, 1e-8);
  for (bool describing : {true, false}) {
    const std::vector<double> w = fold_frequencies(duffing_branch(harmonics(1, 0, describing)));
    ASSERT_EQ(w.size(), 2u);
    EXPECT_NEAR(w[0], ref[0], 1e-10);
    EXPECT_NEAR(w[1], ref[1], 1e-10);
  }
}

TEST(HarmonicBalance, DuffingFoldsConvergeToTheExactOrbits) {
  // m = 1, c = 0.1, k = 1, beta = 0.1, F = 0.5 (df-reference.md section 11): HB3 and HB5 folds
  // (independent extended-system computation) to 1e-8, H = 7 to the shooting folds 1.40359820,
  // 1.21644313 within 1e-7 (this repository's shooting gives 1.4035982, 1.21644313 too).
  const std::vector<double> h3 = fold_frequencies(duffing_branch(harmonics(3)));
  ASSERT_EQ(h3.size(), 2u);
  EXPECT_NEAR(h3[0], 1.2164430873, 1e-8);
  EXPECT_NEAR(h3[1], 1.4035941262, 1e-8);
  const std::vector<double> h5 = fold_frequencies(duffing_branch(harmonics(5)));
  ASSERT_EQ(h5.size(), 2u);
  EXPECT_NEAR(h5[0], 1.2164431283, 1e-8);
  EXPECT_NEAR(h5[1], 1.4035981941, 1e-8);
  const core::BranchRecord r7 = duffing_branch(harmonics(7));
  const std::vector<double> h7 = fold_frequencies(r7);
  ASSERT_EQ(h7.size(), 2u);
  EXPECT_NEAR(h7[0], 1.21644313, 1e-7);
  EXPECT_NEAR(h7[1], 1.40359820, 1e-7);
  // NLvib's example (2 zeta = 0.05, gamma = 0.1, F = 0.18): folds 1.26960 and 1.11570 (AUTO-07p
  // collocation and NLvib's H = 7 agree to 1e-5).
  const std::vector<double> nl = fold_frequencies(
      duffing_branch(harmonics(7), {"matrix.C=0.05", "forced.amplitude=0.18", "forced.w_max=2"}));
  ASSERT_EQ(nl.size(), 2u);
  EXPECT_NEAR(nl[0], 1.11570, 1e-5);
  EXPECT_NEAR(nl[1], 1.26960, 1e-5);
}

TEST(HarmonicBalance, HillMultipliersObeyLiouvilleAndTheAveragedEquations) {
  // For x'' + c x' + k x + beta x^3 = F sin wt the monodromy determinant is exp(-c T) on every
  // orbit (Liouville): the product of Hill's two multipliers must equal it. At w = 1.3 the
  // averaged equations (df-reference.md section 11) make the middle branch the unstable one.
  const core::BranchRecord r = duffing_branch(harmonics(7));
  int near13 = 0;
  std::vector<std::pair<double, bool>> at13;
  const int kw = r.column("omega"), ka = r.column("amplitude");
  for (const core::Row* row : r.points()) {
    ASSERT_EQ(row->spectrum.values.size(), 2u);
    const double w = row->values[static_cast<std::size_t>(kw)], T = 2.0 * kPi / w;
    const double det = std::abs(row->spectrum.values[0] * row->spectrum.values[1]);
    EXPECT_NEAR(det / std::exp(-0.1 * T), 1.0, 1e-6) << "w = " << w;
    if (std::fabs(w - 1.3) < 0.01) at13.push_back({row->values[static_cast<std::size_t>(ka)], row->spectrum.stable()}), ++near13;
  }
  std::sort(at13.begin(), at13.end());
  ASSERT_GE(near13, 3);
  EXPECT_TRUE(at13.front().second);  // lower branch (A ~ 0.76)
  EXPECT_TRUE(at13.back().second);   // upper branch (A ~ 3.2)
  bool middle_unstable = false;
  for (const auto& [A, stable] : at13)
    if (A > 1.5 && A < 3.0) middle_unstable = !stable;
  EXPECT_TRUE(middle_unstable);
}

TEST(HarmonicBalance, RejectsBadSetups) {
  analysis::ForcedCase fc = analysis::load_forced_case(case_path("duffing_hardening.ini"));
  model::VectorXcd shape(1);
  shape(0) = 1.0;
  EXPECT_THROW(HarmonicBalance(fc.model, shape, problems::Sweep::frequency, 0.5, harmonics(0)), Error);
  EXPECT_THROW(HarmonicBalance(fc.model, shape, problems::Sweep::frequency, 0.5, harmonics(3, 6)), Error);
  EXPECT_THROW(HarmonicBalance(fc.model, shape, problems::Sweep::frequency, 0.5, harmonics(2, 0, true)), Error);
  EXPECT_EQ(HarmonicSetup::default_samples(fc.model, 7), 30);  // (3 + 1) 7 + 1 = 29, made even
}

TEST(HarmonicBalance, HystereticLoopMatchesTheClosedFormDescribingFunction) {
  // The Jenkins spring-slider (seed 3-11) driven by z = A sin t, with 16 samples only: the loop
  // is integrated between its located stick/slip switches, so its first harmonic equals the
  // closed-form SIDF (derived independently, checked against quadrature in
  // test_elements_closed_vs_numeric) to rounding.
  const auto e = std::make_shared<elements::Jenkins>("yaw", 105630.0, 0.25 * kPi / 180.0, 0.0);
  const numerics::FourierBasis b(5, 16);
  const auto ev = problems::aft_forces(e, b);
  for (double A : {0.5 * e->psi0(), 2.0 * e->psi0(), 10.0 * e->psi0()}) {
    VectorXd Z = VectorXd::Zero(b.size());
    Z(numerics::FourierBasis::sin_index(1)) = A;
    problems::HarmonicForce hf;
    ev->evaluate(Z, b.derivative() * Z, 1.0, false, hf);
    // z = Re(Zc e^{jt}) with Zc = -jA; the force's first harmonic is Re(N Zc e^{jt}).
    const model::cplx F = e->sidf(A, 1.0) * model::cplx(0.0, -A);
    EXPECT_NEAR(hf.F(1), F.real(), 1e-12 * std::abs(F)) << "A = " << A;
    EXPECT_NEAR(hf.F(2), -F.imag(), 1e-12 * std::abs(F)) << "A = " << A;
    EXPECT_NEAR(hf.F(0), 0.0, 1e-12 * std::abs(F));
  }
}

TEST(HarmonicBalance, HystereticLoopMatchesTheSimulatedElement) {
  // Bias + 3 harmonics with inner reversals (local extrema inside the play and beyond it), and a
  // motion inside the play with a narrow spike (the slider is dragged once, then sticks): the
  // exact loop on 16 samples against the element's own law run over 2^20 samples (two periods,
  // the settled second one; measured agreement 1e-11 of |F|); dF/dZ against differences.
  const auto e = std::make_shared<elements::Jenkins>("yaw", 2.0e4, 0.1, 0.0);
  const numerics::FourierBasis b(3, 16);
  const auto ev = problems::aft_forces(e, b);
  VectorXd wide(b.size()), spike(b.size()), inside(b.size());
  wide << 0.05, 0.2, 0.5, 0.0, -0.1, 0.12, 0.15;
  spike << 0.0, 0.045, 0.0, 0.04, 0.0, 0.035, 0.0;    // range 0.17 < 2 r, peak 0.12 > r: dragged once
  inside << 0.02, 0.01, 0.05, 0.0, 0.0, 0.0, 0.0;     // never reaches the edge: s = mean
  for (const VectorXd* Z : {&wide, &spike, &inside}) {
    const int M = 1 << 20;
    std::vector<double> z(M), zd(M, 0.0), f(M);
    for (int i = 0; i < M; ++i) z[static_cast<std::size_t>(i)] = b.row(2.0 * kPi * i / M).dot(*Z);
    e->steady_cycle(z, zd, f);
    VectorXd ref = VectorXd::Zero(b.size());
    for (int i = 0; i < M; ++i) {
      const Eigen::RowVectorXd r = b.row(2.0 * kPi * i / M);
      const double fi = f[static_cast<std::size_t>(i)];
      ref(0) += fi / M;
      for (int c = 1; c < b.size(); ++c) ref(c) += 2.0 * fi * r(c) / M;
    }
    problems::HarmonicForce hf;
    ev->evaluate(*Z, b.derivative() * *Z, 1.0, true, hf);
    EXPECT_LT((hf.F - ref).cwiseAbs().maxCoeff(), 1e-9 * ref.norm()) << "Z = " << Z->transpose();
    MatrixXd J(b.size(), b.size());
    for (int c = 0; c < b.size(); ++c) {
      VectorXd Zp = *Z, Zm = *Z;
      Zp(c) += 1e-7, Zm(c) -= 1e-7;
      problems::HarmonicForce up, down;
      ev->evaluate(Zp, b.derivative() * Zp, 1.0, false, up);
      ev->evaluate(Zm, b.derivative() * Zm, 1.0, false, down);
      J.col(c) = (up.F - down.F) / 2e-7;
    }
    EXPECT_LT((J - hf.Fz).cwiseAbs().maxCoeff(), 1e-6 * J.norm()) << "Z = " << Z->transpose();
  }
}

TEST(HarmonicBalance, HalfCarRockAndRollJumpsMatchTheExactOrbits) {
  // cases/rock_and_roll_halfcar.ini at h0 = 0.5 in: the roll resonance bends over as the wheels
  // lift. The exact periodic orbits of the same equations (dfcont shoot on this case, this
  // repository's shooting with CVODES) fold at w = 4.846967 and 4.904867 rad/s. Bias + 5
  // harmonics gives both within 2e-4; the DF without bias is off by about 1 % at the lower one.
  const std::vector<std::string> h05 = {"forced.amplitude=0.0088495575"};
  analysis::ForcedCase fc = analysis::load_forced_case(case_path("rock_and_roll_halfcar.ini"), h05);
  fc.options.quiet = true;
  fc.options.harmonics = harmonics(5);
  const core::BranchRecord r = analysis::trace_forced(fc.model, fc.options);
  const std::vector<double> w = fold_frequencies(r);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NEAR(w[0] / 4.846967, 1.0, 2e-4);
  EXPECT_NEAR(w[1] / 4.904867, 1.0, 2e-4);
  // Speeds: V = w L / (2 pi 17.6) mph with L = 468 in.
  EXPECT_NEAR(r.value(r.specials.front().row, "speed"), r.value(r.specials.front().row, "omega") * 468.0 / (2 * kPi * 17.6), 1e-12);
  double lift = 0.0;
  for (const core::Row* p : r.points()) lift = std::max(lift, p->values[static_cast<std::size_t>(r.column("lift_left"))]);
  EXPECT_GT(lift, 0.1);  // the left wheels lift for part of the period at the peak
  fc.options.harmonics.reset();
  const std::vector<double> df = fold_frequencies(analysis::trace_forced(fc.model, fc.options));
  ASSERT_EQ(df.size(), 2u);
  EXPECT_GT(std::fabs(df[0] / 4.846967 - 1.0), 10.0 * std::fabs(w[0] / 4.846967 - 1.0));
}

TEST(HarmonicBalance, HalfCarContactsCarryNoSamplingError) {
  // The spring groups' kinks are integrated exactly, so the branch does not depend on N once the
  // samples find the crossings: bias + 2 harmonics at the default N (32) and at N = 1024 fold at
  // the same frequencies to 1e-9, and bias + 10 harmonics reaches the exact orbits' folds
  // (4.846967, 4.904867 rad/s at h0 = 0.5 in: shooting, validation/REPORT.md) to 1e-5.
  const std::vector<std::string> h05 = {"forced.amplitude=0.0088495575"};
  analysis::ForcedCase fc = analysis::load_forced_case(case_path("rock_and_roll_halfcar.ini"), h05);
  fc.options.quiet = true;
  EXPECT_EQ(HarmonicSetup::default_samples(fc.model, 2), 32);
  fc.options.harmonics = harmonics(2);
  const std::vector<double> w32 = fold_frequencies(analysis::trace_forced(fc.model, fc.options));
  fc.options.harmonics = harmonics(2, 1024);
  const std::vector<double> w1024 = fold_frequencies(analysis::trace_forced(fc.model, fc.options));
  ASSERT_EQ(w32.size(), 2u);
  ASSERT_EQ(w1024.size(), 2u);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(w32[i] / w1024[i], 1.0, 1e-9);
  fc.options.harmonics = harmonics(10);
  const std::vector<double> w10 = fold_frequencies(analysis::trace_forced(fc.model, fc.options));
  ASSERT_EQ(w10.size(), 2u);
  EXPECT_NEAR(w10[0] / 4.84696718, 1.0, 1e-5);
  EXPECT_NEAR(w10[1] / 4.90486673, 1.0, 1e-5);
}

TEST(HarmonicBalance, FreightCarRockAndRollJumpConvergesToTheExactFold) {
  // cases/rock_and_roll.ini (the seed's 6-DOF car) at h0 = 0.375 in: the roll resonance jumps
  // up where the exact periodic orbits of the same equations fold, at w = 3.38246545 rad/s
  // (dfcont shoot on this case with CVODES rtol 1e-12). The seed's bias + 2 harmonics is 1.9 %
  // above it; more harmonics close in: 1.1 % at H = 3, 0.3 % at H = 5.
  analysis::ForcedCase fc = analysis::load_forced_case(case_path("rock_and_roll.ini"),
                                                       {"forced.amplitude=0.0066371681", "forced.w_max=3.6"});
  fc.options.quiet = true;
  const double exact = 3.38246545;
  std::vector<double> err;
  for (int H : {2, 3, 5}) {
    fc.options.harmonics = harmonics(H);
    const std::vector<double> w = fold_frequencies(analysis::trace_forced(fc.model, fc.options));
    ASSERT_EQ(w.size(), 2u) << "H = " << H;
    err.push_back(w.back() / exact - 1.0);
  }
  EXPECT_GT(err[0], 0.015);
  EXPECT_LT(err[1], err[0]);
  EXPECT_LT(err[2], err[1]);
  EXPECT_LT(std::fabs(err[2]), 0.005);
}

TEST(HarmonicBalance, Section422WheelsetCriticalSpeedWithinHalfAPercentOfTheExactFold) {
  // cases/wheelset_deadband_sec422.ini (F0y four times Table 2-1's): the exact periodic orbits
  // fold at 124.508508 ft/s (dfcont shoot, validation/REPORT.md); the DF is 14 % above. The
  // lateral slider sticks longer here, and the rate's plateau near zero makes undamped Newton
  // cycle between sign patterns: without the line search the H = 7 branch stopped before its
  // fold. H = 5 is 1.2 % above, H = 7 and H = 15 within the 0.5 %.
  const std::vector<double> err = critical_speed_errors("wheelset_deadband_sec422.ini", 124.508508, {5, 7, 15});
  ASSERT_EQ(err.size(), 3u);
  EXPECT_GT(err[0], 0.01);
  EXPECT_GT(err[1], 0.0);
  EXPECT_LT(err[1], 0.005);
  EXPECT_GT(err[2], 0.0);
  EXPECT_LT(err[2], 0.003);
}

TEST(HarmonicBalance, ForcedWheelsetSweepResumesFromTheDfResonanceAndMatchesSimulation) {
  // cases/wheelset_forced.ini at A_R = 0.01 ft, H = 5: from the linear response at 2 rad/s Newton
  // does not converge (superharmonic resonances of the Coulomb slider lie there), so the sweep
  // resumes from the DF resonance and traces both ways, one piece reaching w_max = 40 rad/s.
  // Below the resonance, at w = 8 rad/s, the response's first harmonic equals the steady state of
  // the exact equations from rest (CVODE, run_to_steady) to 1e-3 (3.7e-5 measured), its half
  // peak-to-peak to 1 % (0.57 %: the harmonics above 5).
  analysis::ForcedCase fc = analysis::load_forced_case(case_path("wheelset_forced.ini"), {"forced.amplitude=0.01"});
  fc.options.quiet = true;
  fc.options.harmonics = harmonics(5);
  const core::BranchRecord r = analysis::trace_forced(fc.model, fc.options);
  ASSERT_GE(r.branches.size(), 2u);
  EXPECT_EQ(r.branches[0].rows, 0u) << r.branches[0].stop_reason;
  double w_hi = 0.0;
  const core::Row* at8 = nullptr;
  const int kw = r.column("omega");
  for (const core::Row* p : r.points()) {
    const double w = p->values[static_cast<std::size_t>(kw)];
    w_hi = std::max(w_hi, w);
    if (!at8 || std::fabs(w - 8.0) < std::fabs(at8->values[static_cast<std::size_t>(kw)] - 8.0)) at8 = p;
  }
  EXPECT_NEAR(w_hi, 40.0, 1e-6);
  ASSERT_TRUE(at8);
  const double w = at8->values[static_cast<std::size_t>(kw)];
  ASSERT_NEAR(w, 8.0, 0.1);
  simulation::HybridOde ode(fc.model);
  ode.set_input({w, 0.01, {}, nullptr});
  simulation::SteadyOptions so;
  so.period = 2.0 * std::numbers::pi / w;
  so.forced = true;
  so.max_periods = 300;
  const simulation::SteadyState st = simulation::run_to_steady(ode, 0.0, ode.initial_state(VectorXd::Zero(2), VectorXd::Zero(2)), so);
  ASSERT_EQ(st.outcome, "periodic");
  const double h1 = at8->values[static_cast<std::size_t>(r.column("amplitude"))];
  const double peak = at8->values[static_cast<std::size_t>(r.column("peak_y_w"))];
  EXPECT_NEAR(h1 / std::abs(st.first_harmonic[0]), 1.0, 1e-3) << h1 << " vs " << std::abs(st.first_harmonic[0]);
  EXPECT_NEAR(peak / st.amplitude[0], 1.0, 0.01) << peak << " vs " << st.amplitude[0];
}

TEST(HarmonicBalance, WheelsetCriticalSpeedConvergesToTheExactFold) {
  // cases/wheelset_deadband.ini (Table 2-1): the exact periodic orbits of the same equations fold
  // at 129.1337763 ft/s (dfcont shoot, validation/REPORT.md). The lateral Coulomb slider sticks
  // for part of the cycle, which the sgn law approaches only as H grows: the DF is 1.8 % above,
  // H = 9 1.2 %, H = 23 within the 0.5 %.
  const std::vector<double> err = critical_speed_errors("wheelset_deadband.ini", 129.1337763, {9, 23});
  ASSERT_EQ(err.size(), 2u);
  EXPECT_GT(err[0], 0.01);
  EXPECT_GT(err[1], 0.0);  // from above, as every H before it
  EXPECT_LT(err[1], 0.005);
}
