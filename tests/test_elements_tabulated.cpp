// Tabulated laws and wheel/rail constraint functions: the numeric path against
// closed forms of profiles whose DF is known (df-reference.md section 7).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <unistd.h>

#include "dfcont/elements/numeric_df.hpp"
#include "dfcont/elements/tabulated.hpp"
#include "test_util.hpp"

using namespace dfcont::elements;
using dfcont::test::make;
using dfcont::test::near_rel;
using dfcont::test::near_rel_c;
using dfcont::test::throws_with;

namespace {
// Kinked profile dr/2 = l0 y (|y| <= d), slope lf beyond, tabulated exactly (knots at the kinks).
std::string write_kinked(double l0, double lf, double d, double ymax) {
  // Unique per process and call: ctest runs tests of this file in parallel processes.
  static int calls = 0;
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("dfcont_kinked_" + std::to_string(::getpid()) + "_" + std::to_string(++calls) + ".csv"))
                               .string();
  std::ofstream out(path);
  out << "y,dr,ddelta,phi\n";
  for (double y : {-ymax, -d, 0.0, d, ymax}) {
    const double u = std::fabs(y), s = y < 0 ? -1 : 1;
    const double half = u <= d ? l0 * u : l0 * d + lf * (u - d);
    out << y << "," << 2 * s * half << "," << 0.3 * s * half << "," << 0.01 * s * half << "\n";
  }
  return path;
}
}  // namespace

TEST(Tabulated, KinkedProfileConicity) {
  // lambda(A) = lf + (l0 - lf) f*(d/A): l0 = 0.05, lf = 1, d = 8 mm (df-reference.md section 7 table).
  const std::string f = write_kinked(0.05, 1.0, 0.008, 0.5);
  auto lam = make("wheelrail", {{"file", f}, {"quantity", "conicity"}, {"a", "0.75"}});
  const struct { double A, lam; } rows[] = {{0.005, 0.05}, {0.008, 0.05}, {0.009, 0.0915259718},
                                           {0.010, 0.1488836367}, {0.012, 0.2581469355}, {0.016, 0.4214521080}};
  for (const auto& r : rows) EXPECT_TRUE(near_rel(lam->sidf(r.A, 1).real(), r.lam, 1e-9)) << r.A;
  EXPECT_NEAR(lam->sidf(0.01, 1).imag(), 0.0, 1e-15);
  // Roll-coefficient normalisation /2a: its DF is exactly lambda/a (section 7).
  auto rc = make("wheelrail", {{"file", f}, {"quantity", "roll_coefficient"}, {"a", "0.75"}});
  EXPECT_TRUE(near_rel(rc->sidf(0.012, 1).real() * 0.75, lam->sidf(0.012, 1).real(), 1e-13));
  EXPECT_TRUE(near_rel(rc->sidf(0.016, 1).real(), 0.5619361440, 1e-9));
  // Gaussian version: lf + (l0 - lf) erf(d/(sqrt2 sigma)).
  for (double s : {0.004, 0.01, 0.03}) {
    const double ref = 1.0 + (0.05 - 1.0) * std::erf(0.008 / (std::sqrt(2.0) * s));
    EXPECT_TRUE(near_rel(lam->ridf(0.0, s, 1).k, ref, 1e-10)) << s;
  }
  std::filesystem::remove(f);
}

TEST(Tabulated, GravitationalStiffnessIsTheSumOfRollAndContactAngle) {
  // 3-19: K_g(A) = (W/a)[a1(A) + Delta1(A)], with a1 and Delta1 from 3-16/3-17 (scaled by a).
  const std::string f = write_kinked(0.05, 1.0, 0.008, 0.5);
  const std::map<std::string, std::string> base = {{"file", f}, {"a", "0.75"}, {"W", "30000"}};
  auto with = [&](const char* q) { auto p = base; p["quantity"] = q; return make("wheelrail", p); };
  auto kg = with("gravitational"), a1 = with("roll"), d1 = with("contact_angle");
  for (double A : {0.004, 0.009, 0.02, 0.2}) {
    const double sum = 30000.0 / 0.75 * (a1->sidf(A, 1).real() + d1->sidf(A, 1).real());
    EXPECT_TRUE(near_rel(kg->sidf(A, 1).real(), sum, 1e-12)) << A;
  }
  // Inner slope: phi = 0.01 * (dr/2) -> a1 = a * 0.01 * 0.05; ddelta/2 = 0.15 * 0.05 y -> Delta1 = a * 0.0075.
  EXPECT_TRUE(near_rel(a1->sidf(0.004, 1).real(), 0.75 * 0.01 * 0.05, 1e-12));
  EXPECT_TRUE(near_rel(d1->sidf(0.004, 1).real(), 0.75 * 0.15 * 0.05, 1e-12));
  std::filesystem::remove(f);
}

TEST(Tabulated, RollRateIsTheRateOfTheRollBeyondItsLinearPart) {
  // quantity = roll_rate: (phi'(z) - phi'(0)) z'. Its SIDF is jw (N_phi(A) - phi'(0)); here
  // phi = 0.01 dr/2, so N_phi = 0.01 lambda(A) with lambda(A) of df-reference.md section 7
  // (the KinkedProfileConicity rows), and quadrature of the exact law must agree.
  const std::string f = write_kinked(0.05, 1.0, 0.008, 0.5);
  auto rr = make("wheelrail", {{"file", f}, {"quantity", "roll_rate"}, {"a", "0.75"}});
  EXPECT_TRUE(rr->uses_rate());
  EXPECT_EQ(rr->linear_gain(), 0.0);  // the linear part belongs to the model's matrices
  const struct { double A, lam; } rows[] = {{0.005, 0.05}, {0.010, 0.1488836367}, {0.016, 0.4214521080}};
  for (double w : {0.5, 7.0})
    for (const auto& r : rows) {
      const cplx n = rr->sidf(r.A, w);
      EXPECT_NEAR(n.real(), 0.0, 1e-15);
      EXPECT_NEAR(n.imag(), w * 0.01 * (r.lam - 0.05), 1e-11 * w) << r.A;
      EXPECT_LE(std::abs(numeric_sidf(*rr, r.A, w) - n), 1e-8 * w) << r.A;  // quadrature of the exact law
    }
  // With a bias: against quadrature of the exact law; no mean (the rate of a periodic signal).
  const BiasSineDF d = rr->didf(0.004, 0.01, 3.0), q = numeric_didf(*rr, 0.004, 0.01, 3.0);
  EXPECT_NEAR(d.mean, 0.0, 1e-15);
  EXPECT_NEAR(q.mean, 0.0, 1e-9);
  EXPECT_TRUE(near_rel_c(d.gain, q.gain, 1e-7));
  // Gaussian input: a damping E[phi'(z)] - phi'(0) = 0.01 (lambda_gauss(sigma) - 0.05), no stiffness.
  for (double s : {0.004, 0.01}) {
    const double lam = 1.0 + (0.05 - 1.0) * std::erf(0.008 / (std::sqrt(2.0) * s));
    const GaussianDF g = rr->ridf(0.0, s, 0.3), gq = numeric_ridf(*rr, 0.0, s, 0.3);
    EXPECT_TRUE(near_rel(g.c, 0.01 * (lam - 0.05), 1e-9)) << s;
    EXPECT_NEAR(g.k, 0.0, 1e-15);
    EXPECT_TRUE(near_rel(gq.c, g.c, 1e-6)) << s;
    EXPECT_NEAR(gq.k, 0.0, 1e-9);
  }
  std::filesystem::remove(f);
}

TEST(Tabulated, InterpolationAndExtrapolation) {
  Tabulated lin("t", "tabulated", {0, 1, 3}, {0, 2, 3}, Interp::linear, Extrap::linear, "inline");
  EXPECT_DOUBLE_EQ(lin.force(0.5, 0, nullptr), 1.0);
  EXPECT_DOUBLE_EQ(lin.force(2.0, 0, nullptr), 2.5);
  EXPECT_DOUBLE_EQ(lin.force(5.0, 0, nullptr), 4.0);   // end slope 0.5
  EXPECT_DOUBLE_EQ(lin.force(-1.0, 0, nullptr), -2.0);  // start slope 2
  Tabulated con("t", "tabulated", {0, 1, 3}, {0, 2, 3}, Interp::linear, Extrap::constant, "inline");
  EXPECT_DOUBLE_EQ(con.force(9.0, 0, nullptr), 3.0);
  Tabulated err("t", "tabulated", {0, 1, 3}, {0, 2, 3}, Interp::linear, Extrap::error, "inline");
  EXPECT_TRUE(throws_with([&] { err.force(3.5, 0, nullptr); }, {"3.5", "outside the table", "inline"}));
  // PCHIP: reproduces the knots, stays monotone on monotone data (no overshoot at the step).
  Tabulated pc("t", "tabulated", {0, 1, 2, 3, 4}, {0, 0, 1, 1, 1}, Interp::pchip, Extrap::constant, "inline");
  for (double z = 0; z <= 4; z += 0.01) {
    EXPECT_GE(pc.force(z, 0, nullptr), -1e-15);
    EXPECT_LE(pc.force(z, 0, nullptr), 1 + 1e-15);
  }
  EXPECT_DOUBLE_EQ(pc.force(2.0, 0, nullptr), 1.0);
  // PCHIP on a cubic-free linear ramp is exact, and its numeric SIDF equals the slope.
  Tabulated ramp("t", "tabulated", {-2, -1, 0, 1, 2}, {-4, -2, 0, 2, 4}, Interp::pchip, Extrap::linear, "inline");
  EXPECT_TRUE(near_rel(ramp.sidf(1.5, 1).real(), 2.0, 1e-12));
}

TEST(Tabulated, BadTables) {
  const std::string d = DFCONT_TEST_DATA;
  EXPECT_TRUE(throws_with([&] { make("tabulated", {{"file", d + "/nonmonotone.csv"}}); },
                          {"nonmonotone.csv", "not strictly increasing", "row 3"}));
  EXPECT_TRUE(throws_with([&] { make("tabulated", {{"file", d + "/empty.csv"}}); }, {"empty.csv", "empty table"}));
  EXPECT_TRUE(throws_with([&] { make("tabulated", {{"file", d + "/notnumber.csv"}}); },
                          {"notnumber.csv:3", "'abc'", "not a number"}));
  EXPECT_TRUE(throws_with([&] { make("tabulated", {{"file", d + "/onerow.csv"}}); }, {"at least 2 rows"}));
  EXPECT_TRUE(throws_with([&] { make("tabulated", {{"file", d + "/missing.csv"}}); }, {"test_tabulated", "parameter 'file'", "missing.csv", "cannot open"}));
  EXPECT_TRUE(throws_with([&] { make("tabulated", {{"file", d + "/nonmonotone.csv"}, {"f", "g"}}); },
                          {"no column 'g'"}));
  EXPECT_TRUE(throws_with([&] { make("tabulated", {{"interp", "spline"}}); }, {"interp", "spline"}));
}

TEST(Tabulated, ClosedFormSidfMatchesQuadrature) {
  // Linear tables: the closed form (exact integral of the piecewise-linear law) against the
  // numeric Fourier quadrature split at the knots, over amplitudes on, between and beyond knots.
  const std::string geo = std::string(DFCONT_SOURCE_DIR) + "/cases/data/synthetic_wheelrail.csv";
  std::vector<ElementPtr> tables = {
      make("wheelrail", {{"file", geo}, {"quantity", "conicity"}}),
      make("wheelrail", {{"file", geo}, {"quantity", "gravitational"}}),
      std::make_shared<Tabulated>("t", "tabulated", std::vector<double>{-1, 0, 0.5, 2},
                                  std::vector<double>{-3, 0, 1, 1.5}, Interp::linear, Extrap::constant, "inline"),
      std::make_shared<Tabulated>("t", "tabulated", std::vector<double>{-1, 0, 0.5, 2},
                                  std::vector<double>{-3, 0, 1, 1.5}, Interp::linear, Extrap::linear, "inline")};
  for (const auto& e : tables) {
    ASSERT_TRUE(e->closed_form());
    for (double A : {1e-4, 0.01, 0.02, 0.025, 0.03, 0.05, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0, 10.0}) {
      const cplx c = e->sidf(A, 1.0), n = numeric_sidf(*e, A, 1.0);
      EXPECT_TRUE(near_rel_c(c, n, 1e-10, 1e-12 * std::abs(e->sidf(1.0, 1.0)))) << e->label() << " A = " << A;
    }
  }
  // PCHIP tables keep the numeric path.
  Tabulated pc("t", "tabulated", {0, 1, 2}, {0, 1, 1}, Interp::pchip, Extrap::constant, "inline");
  EXPECT_FALSE(pc.closed_form());
}
