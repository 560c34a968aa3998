// f* and friends against the exact values of df-reference.md section 2.
#include <cmath>
#include <numbers>

#include "dfcont/numerics/quadrature.hpp"
#include "dfcont/numerics/special.hpp"
#include "test_util.hpp"

using namespace dfcont::numerics;
using dfcont::test::near_rel;

TEST(Special, FstarExactValues) {
  // df-reference.md section 2 (sympy).
  EXPECT_TRUE(near_rel(fstar(0.5), 0.608997781044229, 1e-14));
  EXPECT_TRUE(near_rel(fstar(1.0 / std::sqrt(2.0)), 0.818309886183791, 1e-14));
  EXPECT_TRUE(near_rel(fstar(0.25), 0.314962357525707, 1e-14));
  EXPECT_TRUE(near_rel(fstar(0.9), 0.962613926531501, 1e-14));
  EXPECT_EQ(fstar(1.0), 1.0);
  EXPECT_EQ(fstar(3.0), 1.0);
  EXPECT_EQ(fstar(-3.0), -1.0);
  EXPECT_DOUBLE_EQ(fstar(-0.3), -fstar(0.3));
}

TEST(Special, ComplementMatchesAndStaysAccurateNearOne) {
  for (double g : {-0.99, -0.5, 0.0, 0.3, 0.7, 0.95})
    EXPECT_TRUE(near_rel(fstar_complement(g), 1.0 - fstar(g), 1e-13)) << g;
  // Near g = 1: 1 - f*(1 - e) = (4 sqrt2 / (3 pi)) e^{3/2} (1 + O(e)); the series form is
  // checked against the independent quadrature (2/pi) int_{asin g}^{pi/2} (1 - g/sin t) * 2 sin^2 t dt.
  for (double e : {1e-3, 1e-5, 1e-7}) {
    const double g = 1.0 - e;
    const double t0 = std::asin(g);
    auto f = [&](double t) { return (4.0 / std::numbers::pi) * std::sin(t) * (std::sin(t) - g); };
    const double ref = integrate<double>(f, t0, std::numbers::pi / 2, {1e-30, 1e-15, 400});
    EXPECT_TRUE(near_rel(fstar_complement(g), ref, 1e-6)) << e;  // limited by conditioning of asin at g~1
  }
}

TEST(Special, SeriesHelpers) {
  for (double x : {1e-6, 1e-3, 0.1, 0.5, 0.7, 0.9, 2.0}) {
    EXPECT_TRUE(near_rel(x_minus_sin(x), x - std::sin(x), x < 0.01 ? 1e-3 : 1e-12)) << x;
    EXPECT_TRUE(near_rel(sin_minus_xcos(x), std::sin(x) - x * std::cos(x), x < 0.01 ? 1e-3 : 1e-12)) << x;
  }
  EXPECT_TRUE(near_rel(x_minus_sin(1e-4), 1e-12 / 6.0 - 1e-20 / 120.0, 1e-15));
  EXPECT_TRUE(near_rel(sin_minus_xcos(1e-4), 1e-12 / 3.0 - 1e-20 / 30.0, 1e-15));
}

TEST(Quadrature, SmoothAndPiecewise) {
  EXPECT_TRUE(near_rel(integrate<double>([](double x) { return std::exp(x); }, 0.0, 1.0), std::exp(1.0) - 1.0, 1e-14));
  auto absf = [](double x) { return std::fabs(x - 0.3); };
  EXPECT_TRUE(near_rel(integrate_pieces<double>(absf, 0.0, 1.0, {0.3}), 0.5 * (0.09 + 0.49), 1e-14));
}

#include "dfcont/io/svg_plot.hpp"

TEST(SvgPlot, ConstantCurveAndTicksStayBounded) {
  // A constant curve with round-off noise once made the tick loop run away.
  dfcont::io::SvgPlot p("t", "x", "y");
  p.add({{0, 1, 2}, {0.5, 0.5 + 1e-17, 0.5 - 1e-17}, "c"});
  EXPECT_LT(p.str().size(), 20000u);
  const auto t = dfcont::io::nice_ticks(0.0, 10.0);
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_EQ(t.back(), 10.0);
  EXPECT_LE(dfcont::io::nice_ticks(0.5, 0.5 + 1e-16).size(), 30u);
}
