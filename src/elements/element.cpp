#include "dfcont/elements/element.hpp"

#include <cmath>
#include <vector>

#include "dfcont/elements/numeric_df.hpp"
#include "dfcont/error.hpp"

namespace dfcont::elements {

std::vector<double> Element::amplitude_kinks() const {
  std::vector<double> a;
  for (double k : kinks()) a.push_back(std::fabs(k));
  return a;
}

cplx Element::sidf(double A, double w) const { return numeric_sidf(*this, A, w); }

cplx Element::sidf_dA(double A, double w) const {
  const double h = 1e-5 * A;
  bool left = true, right = true;  // may the difference reach across to this side?
  for (double k : amplitude_kinks()) {
    if (k > A - h && k <= A) left = false;
    if (k < A + h && k >= A) right = false;
  }
  if (left && right) return (sidf(A + h, w) - sidf(A - h, w)) / (2.0 * h);
  if (right) return (sidf(A + h, w) - sidf(A, w)) / h;
  if (left) return (sidf(A, w) - sidf(A - h, w)) / h;
  return 0.0;
}

cplx Element::sidf_dw(double A, double w) const {
  if (!uses_rate() || w <= 0.0) return 0.0;
  const double h = 1e-5 * w;
  return (sidf(A, w + h) - sidf(A, w - h)) / (2.0 * h);
}

BiasSineDF Element::didf(double B, double A, double w) const { return numeric_didf(*this, B, A, w); }

GaussianDF Element::ridf(double m, double sigma, double sigma_dot) const {
  if (state_size() > 0) return narrowband_ridf(*this, sigma, sigma_dot);
  return numeric_ridf(*this, m, sigma, sigma_dot);
}

void Element::steady_cycle(std::span<const double> z, std::span<const double> zdot, std::span<double> out) const {
  const std::size_t n = z.size();
  if (state_size() == 0) {
    for (std::size_t i = 0; i < n; ++i) out[i] = force(z[i], zdot[i]);
    return;
  }
  // Hysteretic: start centred on the mean input, run one cycle to settle, record the next.
  double mean = 0.0;
  for (double v : z) mean += v;
  mean /= static_cast<double>(n);
  std::vector<double> s(static_cast<std::size_t>(state_size()));
  reset(mean, s.data());
  for (std::size_t i = 0; i < n; ++i) advance(z[i], s.data());
  for (std::size_t i = 0; i < n; ++i) {
    advance(z[i], s.data());
    out[i] = force(z[i], zdot[i], s.data());
  }
}

void Element::check_sine(double B, double A, double w) const {
  if (!std::isfinite(B) || !std::isfinite(A) || !(A >= 0.0))
    throw Error(label() + ": sinusoidal input needs finite bias and amplitude >= 0, got B = " + fmt(B) +
                ", A = " + fmt(A));
  if (!std::isfinite(w) || (uses_rate() && !(w > 0.0)))
    throw Error(label() + ": frequency w = " + fmt(w) + " must be finite" + (uses_rate() ? " and > 0" : ""));
}

void Element::check_gauss(double m, double sigma, double sigma_dot) const {
  if (!std::isfinite(m) || !std::isfinite(sigma) || !(sigma > 0.0))
    throw Error(label() + ": Gaussian input needs finite mean and sigma > 0, got m = " + fmt(m) +
                ", sigma = " + fmt(sigma));
  if ((uses_rate() || state_size() > 0) && !(sigma_dot > 0.0 && std::isfinite(sigma_dot)))
    throw Error(label() + ": needs the rate standard deviation sigma_dot > 0, got " + fmt(sigma_dot));
}

}  // namespace dfcont::elements
