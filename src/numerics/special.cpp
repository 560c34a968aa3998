#include "dfcont/numerics/special.hpp"

#include <cmath>
#include <numbers>

namespace dfcont::numerics {

using std::numbers::pi;

double fstar(double g) {
  if (g >= 1.0) return 1.0;
  if (g <= -1.0) return -1.0;
  return (2.0 / pi) * (std::asin(g) + g * std::sqrt((1.0 - g) * (1.0 + g)));
}

double fstar_prime(double g) {
  if (std::fabs(g) >= 1.0) return 0.0;
  return (4.0 / pi) * std::sqrt((1.0 - g) * (1.0 + g));
}

double x_minus_sin(double x) {
  if (std::fabs(x) > 0.75) return x - std::sin(x);
  // Taylor series: x^3/3! - x^5/5! + ...; 12 terms reach machine precision for |x| <= 0.75.
  const double x2 = x * x;
  double term = x * x2 / 6.0, sum = 0.0;
  for (int k = 1; k <= 12; ++k) {
    sum += term;
    term *= -x2 / ((2.0 * k + 2.0) * (2.0 * k + 3.0));
  }
  return sum;
}

double fstar_complement(double g) {
  if (g >= 1.0) return 0.0;
  if (g <= -1.0) return 2.0;
  // With phi = acos g: 1 - f*(g) = (2/pi)(phi - sin phi cos phi) = (2phi - sin 2phi)/pi.
  const double phi = std::acos(g);
  return x_minus_sin(2.0 * phi) / pi;
}

double gbias(double u) {
  if (std::fabs(u) >= 1.0) return std::fabs(u);
  return (2.0 / pi) * (u * std::asin(u) + std::sqrt((1.0 - u) * (1.0 + u)));
}

double normal_pdf(double u) { return std::exp(-0.5 * u * u) / std::sqrt(2.0 * pi); }
double normal_cdf(double u) { return 0.5 * std::erfc(-u / std::numbers::sqrt2); }

}  // namespace dfcont::numerics

namespace dfcont::numerics {
double sin_minus_xcos(double x) {
  if (std::fabs(x) > 0.75) return std::sin(x) - x * std::cos(x);
  // sum_k (-1)^(k+1) 2k x^(2k+1) / (2k+1)!
  const double x2 = x * x;
  double p = x * x2 / 6.0, sum = 0.0;  // p = x^(2k+1)/(2k+1)! with sign
  for (int k = 1; k <= 12; ++k) {
    sum += 2.0 * k * p;
    p *= -x2 / ((2.0 * k + 2.0) * (2.0 * k + 3.0));
  }
  return sum;
}
}  // namespace dfcont::numerics
