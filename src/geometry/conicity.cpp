#include "dfcont/geometry/conicity.hpp"

#include <algorithm>
#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <numbers>

#include "dfcont/error.hpp"

namespace dfcont::geometry {

RollingRadiusDifference::RollingRadiusDifference(std::vector<double> y, std::vector<double> dr, std::string source)
    : y_(std::move(y)), dr_(std::move(dr)), source_(std::move(source)) {
  if (y_.size() != dr_.size() || y_.size() < 2)
    throw Error(source_ + ": a rolling-radius difference needs at least two (y, dr) points");
  for (std::size_t i = 0; i < y_.size(); ++i) {
    if (!std::isfinite(y_[i]) || !std::isfinite(dr_[i])) throw Error(source_ + ": point " + std::to_string(i) + " is not finite");
    if (i > 0 && !(y_[i] > y_[i - 1]))
      throw Error(source_ + ": y must increase strictly (point " + std::to_string(i) + ", y = " + fmt(y_[i]) + ")");
  }
  // G = integral of g = dr/2, exact for g linear between the points.
  G_.assign(y_.size(), 0.0);
  for (std::size_t i = 1; i < y_.size(); ++i) G_[i] = G_[i - 1] + 0.25 * (dr_[i] + dr_[i - 1]) * (y_[i] - y_[i - 1]);
}

double RollingRadiusDifference::dr(double y) const {
  const auto i = static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(
      std::upper_bound(y_.begin(), y_.end(), y) - y_.begin() - 1, 0, static_cast<std::ptrdiff_t>(y_.size()) - 2));
  const double t = (y - y_[i]) / (y_[i + 1] - y_[i]);
  return dr_[i] + t * (dr_[i + 1] - dr_[i]);
}

double RollingRadiusDifference::potential(double y) const {
  const auto i = static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(
      std::upper_bound(y_.begin(), y_.end(), y) - y_.begin() - 1, 0, static_cast<std::ptrdiff_t>(y_.size()) - 2));
  const double h = y - y_[i], slope = (dr_[i + 1] - dr_[i]) / (y_[i + 1] - y_[i]);
  return G_[i] + 0.5 * (dr_[i] * h + 0.5 * slope * h * h);
}

Conicity RollingRadiusDifference::conicity(double A) const {
  Conicity c;
  c.amplitude = A;
  if (!(A > 0.0) || !std::isfinite(A)) throw Error(source_ + ": conicity amplitude " + fmt(A) + " must be > 0");
  const double lo = y_.front(), hi = y_.back() - 2.0 * A;
  if (!(hi > lo)) {
    c.why = "the table spans " + fmt(y_.back() - y_.front()) + ", less than twice the amplitude";
    return c;
  }
  // Turning points: equal potential at y_min = a and a + 2A, with Δr < 0 at a and > 0 at a + 2A
  // (restoring at both ends). The first such root from the left, bracketed on a fine scan.
  auto f = [&](double a) { return potential(a + 2.0 * A) - potential(a); };
  constexpr int kScan = 400;
  double a0 = lo, f0 = f(lo);
  bool found = false;
  for (int k = 1; k <= kScan && !found; ++k) {
    const double a1 = lo + (hi - lo) * k / kScan, f1 = f(a1);
    if (f0 == 0.0 || (f0 < 0.0) != (f1 < 0.0)) {
      std::uintmax_t it = 100;
      const auto r = f0 == 0.0 ? std::pair<double, double>{a0, a0}
                               : boost::math::tools::toms748_solve(f, a0, a1, f0, f1,
                                                                   boost::math::tools::eps_tolerance<double>(50), it);
      const double a = 0.5 * (r.first + r.second);
      if (dr(a) < 0.0 && dr(a + 2.0 * A) > 0.0) {
        c.y_min = a, c.y_max = a + 2.0 * A;
        found = true;
      }
    }
    a0 = a1, f0 = f1;
  }
  if (!found) {
    c.why = "no oscillation of amplitude " + fmt(A) + " within the table (no restoring well of that width)";
    return c;
  }
  // Half period in s (per unit sqrt(2 e r0)): the integral of dy / sqrt(2 (G(y_max) - G(y))),
  // with y = centre + A sin(phi) removing the turning-point singularities.
  const double centre = c.y_min + A, Gmax = potential(c.y_max);
  bool well = true;
  const double g_min = 0.5 * std::fabs(dr(c.y_min)), g_max = 0.5 * dr(c.y_max);
  auto integrand = [&](double phi) {
    // At the turning points the integrand tends to sqrt(A / |g|) there (d ~ |g| A cos^2 / 2).
    if (std::cos(phi) < 1e-6) return std::sqrt(A / (phi < 0.0 ? g_min : g_max));
    const double d = Gmax - potential(centre + A * std::sin(phi));
    if (d <= 0.0) {
      well = false;
      return 0.0;
    }
    return A * std::cos(phi) / std::sqrt(2.0 * d);
  };
  const double half = boost::math::quadrature::gauss_kronrod<double, 61>::integrate(
      integrand, -0.5 * std::numbers::pi, 0.5 * std::numbers::pi, 10, 1e-9);
  if (!well) {
    c.why = "the potential between the turning points rises above theirs (two wells)";
    return c;
  }
  // y'' = -g(y) with g = Δr/2: period 2 * half; tanγe = (2π / period)^2 (a cone: g = tanγ y).
  const double period = 2.0 * half;
  c.tan_gamma_e = std::pow(2.0 * std::numbers::pi / period, 2);
  c.ok = true;
  return c;
}

}  // namespace dfcont::geometry
