// Every closed-form describing function against the numeric path (Fourier
// quadrature of the exact law split at its kinks; Gaussian expectations by
// adaptive quadrature), over amplitude sweeps that hit the corners.
#include <vector>

#include "dfcont/elements/numeric_df.hpp"
#include "test_util.hpp"

using namespace dfcont::elements;
using dfcont::test::make;
using dfcont::test::near_rel;
using dfcont::test::near_rel_c;

namespace {

struct Case {
  std::string kind;
  std::map<std::string, std::string> params;
  double brk;    // characteristic breakpoint (amplitude scale)
  double scale;  // characteristic gain, the absolute floor of the relative test
};

std::vector<Case> cases() {
  return {
      {"deadband", {{"K", "3"}, {"delta", "1"}}, 1.0, 3.0},
      {"deadband", {{"K", "1e6"}, {"delta", "0.03"}}, 0.03, 1e6},
      {"hardening", {{"K1", "1"}, {"K2", "5"}, {"delta", "1"}}, 1.0, 5.0},
      {"hardening", {{"K1", "5"}, {"K2", "0.5"}, {"delta", "1"}}, 1.0, 5.0},
      {"hardening", {{"K1", "2"}, {"K2", "-1"}, {"delta", "0.5"}}, 0.5, 2.0},
      {"stop", {{"Ks", "2"}, {"Kst", "50"}, {"delta", "0.2"}}, 0.2, 52.0},
      {"saturation", {{"f11", "8e6"}, {"muN", "4e4"}}, 0.005, 8e6},
      {"coulomb", {{"F0", "2"}}, 1.0, 2.0},
      {"spring_coulomb", {{"Ks", "1e4"}, {"F0", "1000"}}, 0.1, 1e4},
      {"cubic", {{"beta", "0.1"}}, 1.0, 0.1},
      {"one_sided", {{"K", "2"}, {"clearance", "0.5"}}, 0.5, 2.0},
      {"one_sided", {{"K", "1"}, {"preload", "1"}}, 1.0, 1.0},
      {"contact", {{"K", "20840"}, {"d_st", "2.07"}}, 2.07, 20840.0},
  };
}

// Amplitudes just below and above the breakpoint, tiny and large.
std::vector<double> amplitudes(double d) {
  return {1e-3 * d, 0.3 * d, 0.999 * d, 0.9999 * d, d, 1.0001 * d, 1.001 * d, 1.2 * d, 2 * d, 7.3 * d, 1e3 * d};
}

}  // namespace

TEST(ClosedVsNumeric, SinusoidalInput) {
  for (const auto& c : cases()) {
    auto e = make(c.kind, c.params);
    ASSERT_TRUE(e->closed_form()) << c.kind;
    for (double A : amplitudes(c.brk)) {
      for (double w : {0.7, 13.0}) {
        const cplx closed = e->sidf(A, w), numeric = numeric_sidf(*e, A, w);
        EXPECT_TRUE(near_rel_c(closed, numeric, 1e-10, 1e-5 * c.scale)) << c.kind << " A=" << A;
      }
    }
  }
}

TEST(ClosedVsNumeric, BiasPlusSinusoid) {
  for (const auto& c : cases()) {
    auto e = make(c.kind, c.params);
    for (double Bf : {0.3, -0.8, 1.5, -2.5}) {
      const double B = Bf * c.brk;
      for (double A : amplitudes(c.brk)) {
        const BiasSineDF closed = e->didf(B, A, 2.0), numeric = numeric_didf(*e, B, A, 2.0);
        const double mscale = c.scale * (std::fabs(B) + A);
        EXPECT_TRUE(near_rel(closed.mean, numeric.mean, 1e-10, 1e-5 * mscale)) << c.kind << " B=" << B << " A=" << A;
        EXPECT_TRUE(near_rel_c(closed.gain, numeric.gain, 1e-10, 1e-5 * c.scale)) << c.kind << " B=" << B << " A=" << A;
      }
    }
  }
}

TEST(ClosedVsNumeric, GaussianInput) {
  for (const auto& c : cases()) {
    auto e = make(c.kind, c.params);
    for (double mf : {0.0, 0.4, -1.7}) {
      const double m = mf * c.brk;
      for (double sf : {0.05, 0.5, 1.0, 3.0, 40.0}) {
        const double s = sf * c.brk, sd = 1.3 * s;
        const GaussianDF closed = e->ridf(m, s, sd), numeric = numeric_ridf(*e, m, s, sd);
        // Output scale: gain times spread (for the cubic the output grows as sigma^3).
        const double mscale = std::max(c.scale * (std::fabs(m) + s), std::fabs(closed.k) * s);
        EXPECT_TRUE(near_rel(closed.mean, numeric.mean, 1e-10, 1e-5 * mscale)) << c.kind << " m=" << m << " s=" << s;
        EXPECT_TRUE(near_rel(closed.k, numeric.k, 1e-10, 1e-5 * c.scale)) << c.kind << " m=" << m << " s=" << s;
        EXPECT_TRUE(near_rel(closed.c, numeric.c, 1e-10, 1e-5 * c.scale / sd)) << c.kind << " m=" << m << " s=" << s;
      }
    }
  }
}

TEST(ClosedVsNumeric, RayleighAverageOfSidfIsTheGaussianGain) {
  // df-reference.md section 1: for single-valued f, A Rayleigh(sigma) with uniform phase is N(0, sigma^2),
  // so the narrow-band average of the SIDF equals the RIDF. Value for saturation sigma = 1.3, d = 1.
  auto e = make("saturation", {{"f11", "1"}, {"muN", "1"}});
  EXPECT_TRUE(near_rel(narrowband_ridf(*e, 1.3, 1.3).k, 0.5582436725751, 1e-11));
  EXPECT_TRUE(near_rel(e->ridf(0.0, 1.3, 1.0).k, 0.5582436725751, 1e-12));
}

TEST(ClosedVsNumeric, AmplitudeDerivativeOfSidf) {
  // d sidf/dA in closed form (analytic Jacobians) against Richardson-extrapolated central
  // differences of the closed SIDF, itself checked against quadrature above.
  auto all = cases();
  all.push_back({"jenkins", {{"K", "105630"}, {"psi0", "0.004363"}}, 0.004363, 105630});
  for (const auto& c : all) {
    auto e = make(c.kind, c.params);
    for (double A : amplitudes(c.brk)) {
      if (A == c.brk) continue;  // the derivative is one-sided at the breakpoint
      const double w = 2.0;
      auto cd = [&](double h) { return (e->sidf(A + h, w) - e->sidf(A - h, w)) / (2.0 * h); };
      const double h = 2e-6 * A;
      const cplx fd = (4.0 * cd(h) - cd(2.0 * h)) / 3.0;
      EXPECT_TRUE(near_rel_c(e->sidf_dA(A, w), fd, 1e-6, 1e-6 * c.scale / c.brk)) << c.kind << " A=" << A;
    }
  }
}
