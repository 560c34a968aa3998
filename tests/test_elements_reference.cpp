// Exact values from ../shared/notes/df-reference.md (sympy and 2^16-point FFT
// checks there), asserted with the section they come from.
#include <numbers>

#include "dfcont/elements/builtin.hpp"
#include "dfcont/elements/numeric_df.hpp"
#include "test_util.hpp"

using namespace dfcont::elements;
using dfcont::test::make;
using dfcont::test::near_rel;
using std::numbers::pi;

TEST(Reference, StaticSidfTable) {
  // df-reference.md section 3.
  auto db = make("deadband", {{"K", "3"}, {"delta", "1"}});
  EXPECT_TRUE(near_rel(db->sidf(2.0, 1).real(), 1.173006656867, 1e-12));
  EXPECT_TRUE(near_rel(db->sidf(1.3, 1).real(), 0.385111104280, 1e-11));
  EXPECT_EQ(db->sidf(0.9, 1).real(), 0.0);
  auto hs = make("hardening", {{"K1", "1"}, {"K2", "5"}, {"delta", "1"}});
  EXPECT_TRUE(near_rel(hs->sidf(2.0, 1).real(), 2.564008875823, 1e-12));
  auto hs2 = make("hardening", {{"K1", "5"}, {"K2", "0.5"}, {"delta", "1"}});
  EXPECT_TRUE(near_rel(hs2->sidf(3.0, 1).real(), 2.373877347882, 1e-12));
  auto sat = make("saturation", {{"f11", "1"}, {"muN", "1"}});
  EXPECT_TRUE(near_rel(sat->sidf(2.0, 1).real(), 0.608997781044, 1e-12));
  EXPECT_TRUE(near_rel(sat->sidf(1.3, 1).real(), 0.871629631907, 1e-12));
  EXPECT_TRUE(near_rel(sat->sidf(10.0, 1).real(), 0.127111428430, 1e-11));
  EXPECT_EQ(sat->sidf(0.7, 1).real(), 1.0);
  auto creep = make("saturation", {{"f11", "8e6"}, {"muN", "4e4"}});
  EXPECT_TRUE(near_rel(creep->sidf(0.02, 1).real(), 2.519698860e6, 1e-9));
  EXPECT_EQ(creep->sidf(0.005, 1).real(), 8e6);
  auto cub = make("cubic", {{"beta", "1"}});
  EXPECT_DOUBLE_EQ(cub->sidf(0.5, 1).real(), 0.1875);
  EXPECT_DOUBLE_EQ(cub->sidf(2.0, 1).real(), 3.0);
  // Coulomb: C = N_q / w = 4 F0 / (pi A w), F0 = 2, A = 1.5, w = 3.
  auto cou = make("coulomb", {{"F0", "2"}});
  EXPECT_TRUE(near_rel(cou->sidf(1.5, 3.0).imag() / 3.0, 0.565884242105, 1e-12));
  EXPECT_EQ(cou->sidf(1.5, 3.0).real(), 0.0);
}

TEST(Reference, JenkinsTable) {
  // df-reference.md section 4 (K = psi0 = 1; w C_s = N_q).
  auto j = make("jenkins", {{"K", "1"}, {"psi0", "1"}});
  const struct { double B, ks, cs; } rows[] = {
      {1.25, 0.857621510067, 0.203718327158}, {4.0 / 3.0, 0.804498890522, 0.238732414638},
      {1.5, 0.708208594209, 0.282942121052},  {2.0, 0.5, 1.0 / pi},
      {3.0, 0.291791405791, 0.282942121052},  {4.0, 0.195501109478, 0.238732414638},
      {10.0, 0.052044019331, 0.114591559026}};
  for (const auto& r : rows) {
    const cplx n = j->sidf(r.B, 5.0);
    EXPECT_TRUE(near_rel(n.real(), r.ks, 1e-11)) << r.B;
    EXPECT_TRUE(near_rel(n.imag(), r.cs, 1e-11)) << r.B;
  }
  EXPECT_EQ(j->sidf(0.8, 5.0), cplx(1.0, 0.0));
  // Exactly at B = 2 psi0: K/2 and K/pi (section 15, 1e-14).
  EXPECT_TRUE(near_rel(j->sidf(2.0, 1.0).real(), 0.5, 1e-14));
  EXPECT_TRUE(near_rel(j->sidf(2.0, 1.0).imag(), 1.0 / pi, 1e-14));
}

TEST(Reference, JenkinsLimitsAndLoopEnergy) {
  const double K = 2e6, psi0 = 0.01, w = 5.0;
  auto j = make("jenkins", {{"K", "2e6"}, {"psi0", "0.01"}});
  // Continuity at B = psi0.
  EXPECT_TRUE(near_rel(j->sidf(psi0 * (1 + 1e-12), w).real(), K, 1e-9));
  EXPECT_LT(j->sidf(psi0 * (1 + 1e-12), w).imag(), 1e-6 * K);
  // Large B: w C_s -> 4 M0 / (pi B) (Coulomb), K_s -> (16/(3 pi)) K (psi0/B)^{3/2}.
  const double B = 1e4 * psi0;
  EXPECT_TRUE(near_rel(j->sidf(B, w).imag(), 4 * K * psi0 / (pi * B), 2e-4));
  EXPECT_TRUE(near_rel(j->sidf(B, w).real(), 16.0 / (3 * pi) * K * std::pow(psi0 / B, 1.5), 1e-3));
  // Loop energy: pi B^2 w C_s = 4 M0 (B - psi0) (section 15, 1e-12).
  for (double b : {0.012, 0.02, 0.1, 1.0}) {
    const double energy = pi * b * b * j->sidf(b, w).imag();
    EXPECT_TRUE(near_rel(energy, 4 * K * psi0 * (b - psi0), 1e-12)) << b;
  }
}

TEST(Reference, JenkinsSimulatedSteadyCycle) {
  // The play operator run over a settled cycle (numeric path) against the closed form: <= 1e-7.
  auto j = make("jenkins", {{"K", "2e6"}, {"psi0", "0.01"}});
  for (double B : {0.005, 0.0101, 0.012, 0.02, 0.05, 0.3, 1.0}) {
    const cplx closed = j->sidf(B, 5.0), sim = numeric_sidf(*j, B, 5.0);
    EXPECT_TRUE(near_rel(closed.real(), sim.real(), 1e-7, 1e-7 * 2e6)) << B;
    EXPECT_TRUE(near_rel(closed.imag(), sim.imag(), 1e-7, 1e-7 * 2e6)) << B;
    // Loop energy of the simulated cycle, by the trapezoid rule on M dpsi: 4 M0 (B - psi0).
    const int n = kHysteresisSamples;
    std::vector<double> z(n), zd(n), m(n);
    for (int i = 0; i < n; ++i) {
      z[i] = B * std::sin(2 * pi * i / n);
      zd[i] = B * 5.0 * std::cos(2 * pi * i / n);
    }
    j->steady_cycle(z, zd, m);
    double loop = 0.0;
    for (int i = 0; i < n; ++i) loop += 0.5 * (m[i] + m[(i + 1) % n]) * (z[(i + 1) % n] - z[i]);
    // Traversed clockwise in (psi, M) with increasing time, so the integral of M dpsi is the dissipated energy.
    EXPECT_TRUE(near_rel(loop, 4 * 2e6 * 0.01 * std::max(B - 0.01, 0.0), 1e-7, 1e-3)) << B;
  }
}

TEST(Reference, GaussianTable) {
  // df-reference.md section 5.
  auto db = make("deadband", {{"K", "3"}, {"delta", "1"}});
  auto hs = make("hardening", {{"K1", "1"}, {"K2", "5"}, {"delta", "1"}});
  auto sat = make("saturation", {{"f11", "1"}, {"muN", "1"}});
  auto cub = make("cubic", {{"beta", "1"}});
  auto cou = make("coulomb", {{"F0", "2"}});
  const double s[] = {0.5, 1.0, 3.0};
  const double vdb[] = {0.136500791689, 0.951931523589, 2.216648041091};
  const double vhs[] = {1.182001055585, 2.269242031452, 3.955530721454};
  const double vsat[] = {0.954499736104, 0.682689492137, 0.261117319636};
  const double vcub[] = {0.75, 3.0, 27.0};
  const double vcou[] = {3.191538243211, 1.595769121606, 0.531923040535};
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(near_rel(db->ridf(0, s[i], 1).k, vdb[i], 1e-11)) << s[i];
    EXPECT_TRUE(near_rel(hs->ridf(0, s[i], 1).k, vhs[i], 1e-11)) << s[i];
    EXPECT_TRUE(near_rel(sat->ridf(0, s[i], 1).k, vsat[i], 1e-11)) << s[i];
    EXPECT_TRUE(near_rel(cub->ridf(0, s[i], 1).k, vcub[i], 1e-13)) << s[i];
    EXPECT_TRUE(near_rel(cou->ridf(0, 1.0, s[i]).c, vcou[i], 1e-11)) << s[i];
  }
}

TEST(Reference, GaussianWithMean) {
  // df-reference.md section 5, "with a mean m".
  auto sat = make("saturation", {{"f11", "1"}, {"muN", "1"}});
  auto sat2 = make("saturation", {{"f11", "1"}, {"muN", "2"}});
  EXPECT_TRUE(near_rel(sat->ridf(0.3, 0.8, 1).mean, 0.233431819559, 1e-11));
  EXPECT_TRUE(near_rel(sat->ridf(0.3, 0.8, 1).k, 0.757131767732, 1e-11));
  EXPECT_TRUE(near_rel(sat->ridf(1.5, 0.5, 1).mean, 0.958342291437, 1e-11));
  EXPECT_TRUE(near_rel(sat->ridf(1.5, 0.5, 1).k, 0.158654967280, 1e-11));
  EXPECT_TRUE(near_rel(sat2->ridf(-0.7, 1.7, 1).mean, -0.523247234218, 1e-11));
  EXPECT_TRUE(near_rel(sat2->ridf(-0.7, 1.7, 1).k, 0.721660077198, 1e-11));
  // One-sided K max(x - e, 0): K=1, e=-1 is preload 1; K=2, e=0.5 is clearance 0.5.
  auto os1 = make("one_sided", {{"K", "1"}, {"preload", "1"}});
  auto os2 = make("one_sided", {{"K", "2"}, {"clearance", "0.5"}});
  EXPECT_TRUE(near_rel(os1->ridf(0.0, 0.7, 1).mean, 1.024094778414, 1e-11));
  EXPECT_TRUE(near_rel(os1->ridf(0.0, 0.7, 1).k, 0.923436274490, 1e-11));
  EXPECT_TRUE(near_rel(os2->ridf(0.2, 1.1, 1).mean, 0.610112925242, 1e-11));
  EXPECT_TRUE(near_rel(os2->ridf(0.2, 1.1, 1).k, 0.785062868548, 1e-11));
  auto cub = make("cubic", {{"beta", "1"}});
  EXPECT_TRUE(near_rel(cub->ridf(0.5, 1.2, 1).mean, 2.285, 1e-13));
  EXPECT_TRUE(near_rel(cub->ridf(0.5, 1.2, 1).k, 5.07, 1e-13));
}

TEST(Reference, BiasPlusSinusoid) {
  // df-reference.md section 8 (N_B = mean / B).
  auto sat = make("saturation", {{"f11", "1"}, {"muN", "1"}});
  const struct { double B, A, nb, na; } rows[] = {{0.3, 2, 0.3352110918, 0.6006428517},
                                                 {0.8, 0.5, 0.9099176364, 0.7476842123},
                                                 {1.5, 1, 0.5940014793, 0.1955011095},
                                                 {0.5, 0.4, 1, 1},
                                                 {2, 5, 0.1321250098, 0.2311515491}};
  for (const auto& r : rows) {
    const BiasSineDF d = sat->didf(r.B, r.A, 1);
    EXPECT_TRUE(near_rel(d.mean / r.B, r.nb, 1e-9)) << r.B << " " << r.A;
    EXPECT_TRUE(near_rel(d.gain.real(), r.na, 1e-9)) << r.B << " " << r.A;
  }
  const struct { double K, e, B, A, mean, na; } os[] = {{1, -1, 0.2, 1.5, 1.2406795799, 0.9479559807},
                                                        {2, -0.5, 0.3, 3, 2.7781767010, 1.3354624268},
                                                        {1, 0, 0.5, 2, 0.9066197557, 0.6574811788}};
  for (const auto& r : os) {
    OneSided e("os", r.K, 0.0, -r.e * r.K);
    const BiasSineDF d = e.didf(r.B, r.A, 1);
    EXPECT_TRUE(near_rel(d.mean, r.mean, 1e-9)) << r.e;
    EXPECT_TRUE(near_rel(d.gain.real(), r.na, 1e-9)) << r.e;
  }
}

TEST(Reference, RockAndRollPreloadBias) {
  // df-reference.md section 8: K max(x + 1, 0) carrying a static load K*1; the bias B solves
  // mean(B, A) = 1. Bisection on the element's DIDF mean.
  OneSided e("centerplate", 1.0, 0.0, 1.0);
  const struct { double A, B, na; } rows[] = {{1.0, 0.0, 1.0},
                                             {1.5, -0.1232576467, 0.8496681996},
                                             {2, -0.3426516742, 0.7054096792},
                                             {3, -0.9107053970, 0.5189461050},
                                             {5, -2.2895664999, 0.3376462326}};
  for (const auto& r : rows) {
    double lo = -10, hi = 1;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (e.didf(mid, r.A, 1).mean > 1.0 ? hi : lo) = mid;
    }
    const double B = 0.5 * (lo + hi);
    EXPECT_NEAR(B, r.B, 1e-9) << r.A;
    EXPECT_TRUE(near_rel(e.didf(B, r.A, 1).gain.real(), r.na, 1e-9)) << r.A;
  }
}

TEST(Reference, CaugheyNarrowBand) {
  // df-reference.md section 6, K = psi0 = 1.
  auto j = make("jenkins", {{"K", "1"}, {"psi0", "1"}});
  const struct { double s, ke, cw; } rows[] = {{0.5, 0.9390080393, 0.0726079162},
                                              {1, 0.5986431792, 0.2531771552},
                                              {2, 0.2702750290, 0.2461773386},
                                              {5, 0.0768187287, 0.1342808728}};
  for (const auto& r : rows) {
    const double we = 1.7;
    const GaussianDF g = j->ridf(0.0, r.s, we * r.s);
    EXPECT_TRUE(near_rel(g.k, r.ke, 1e-8)) << r.s;
    EXPECT_TRUE(near_rel(g.c * we, r.cw, 1e-9)) << r.s;
    // Generic narrow-band path: Rayleigh average of the full SIDF, no closed-form pieces.
    const GaussianDF n = narrowband_ridf(*j, r.s, we * r.s);
    EXPECT_TRUE(near_rel(n.k, r.ke, 1e-8)) << r.s;
    EXPECT_TRUE(near_rel(n.c * we, r.cw, 1e-9)) << r.s;
  }
}

TEST(Reference, SeedAuxiliaryStateRate) {
  // Seed 3-37: a = (Kbar/psi0) erfc(K psi0 / (sqrt2 sigma_M)). Limits: no slip as sigma_M -> 0,
  // the full sgn^-1 slope Kbar/psi0 as sigma_M -> infinity; at sigma_M = M0/sqrt2, erfc(1).
  Jenkins j("yaw", 105630.0, 0.25 * pi / 180, 2.0);
  const double M0 = j.K() * j.psi0();
  EXPECT_LT(j.seed_auxiliary_rate(0.05 * M0), 1e-80);
  EXPECT_TRUE(near_rel(j.seed_auxiliary_rate(1e6 * M0), 2.0 / j.psi0(), 1e-5));
  EXPECT_TRUE(near_rel(j.seed_auxiliary_rate(M0 / std::sqrt(2.0)), 2.0 / j.psi0() * 0.157299207050285, 1e-12));
}

TEST(Reference, AftAliasingAndSaturationHarmonics) {
  // df-reference.md section 9: x = sin t + 0.2 sin 3t through x^3; b1 = 0.66, b3 = 0.056 exact,
  // b3 = 0.058 when N = 12 aliases.
  auto cub = make("cubic", {{"beta", "1"}});
  Harmonics x;
  x.a = {0, 0, 0};
  x.b = {1.0, 0.0, 0.2};
  EXPECT_EQ(aft_samples_for_degree(3, 3), 13);
  const Harmonics h13 = aft(*cub, x, 1.0, 3, 13), h12 = aft(*cub, x, 1.0, 3, 12);
  EXPECT_TRUE(near_rel(h13.b[0], 0.66, 1e-12));
  EXPECT_TRUE(near_rel(h13.b[2], 0.056, 1e-12));
  EXPECT_TRUE(near_rel(h12.b[2], 0.058, 1e-12));
  // Saturation d = 1, A = 2: odd harmonics b3, b5, b7 (section 3); kinks limit AFT to O(N^-2).
  auto sat = make("saturation", {{"f11", "1"}, {"muN", "1"}});
  Harmonics s;
  s.a = {0.0};
  s.b = {2.0};
  const Harmonics hs = aft(*sat, s, 1.0, 7, 1 << 15);
  EXPECT_NEAR(hs.b[0] / 2.0, 0.608997781044, 1e-8);
  EXPECT_NEAR(hs.b[2], 0.2756644477, 1e-8);
  EXPECT_NEAR(hs.b[4], 0.0551328896, 1e-8);
  EXPECT_NEAR(hs.b[6], -0.0196903177, 1e-8);
  EXPECT_NEAR(hs.a0, 0.0, 1e-14);
  // Hysteretic element through AFT: first harmonic equals the Jenkins SIDF.
  auto j = make("jenkins", {{"K", "1"}, {"psi0", "1"}});
  const Harmonics hj = aft(*j, s, 1.0, 3, 1 << 16);
  EXPECT_NEAR(hj.b[0] / 2.0, j->sidf(2.0, 1.0).real(), 1e-8);
  EXPECT_NEAR(hj.a[0] / 2.0, j->sidf(2.0, 1.0).imag(), 1e-8);
}
