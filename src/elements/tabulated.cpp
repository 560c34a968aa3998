#include "dfcont/elements/tabulated.hpp"

#include <algorithm>
#include <numbers>
#include <cmath>

#include "dfcont/error.hpp"

namespace dfcont::elements {

Interp parse_interp(const std::string& owner, const std::string& s) {
  if (s == "linear") return Interp::linear;
  if (s == "pchip") return Interp::pchip;
  throw Error(owner + ": parameter 'interp' = '" + s + "' must be linear or pchip");
}

Extrap parse_extrap(const std::string& owner, const std::string& s) {
  if (s == "linear") return Extrap::linear;
  if (s == "constant") return Extrap::constant;
  if (s == "error") return Extrap::error;
  throw Error(owner + ": parameter 'extrapolation' = '" + s + "' must be linear, constant or error");
}

namespace {
// Fritsch-Carlson knot derivatives: the interpolant is monotone wherever the data are.
std::vector<double> pchip_slopes(const std::vector<double>& x, const std::vector<double>& f) {
  const std::size_t n = x.size();
  std::vector<double> h(n - 1), del(n - 1), d(n, 0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = x[i + 1] - x[i];
    del[i] = (f[i + 1] - f[i]) / h[i];
  }
  if (n == 2) return {del[0], del[0]};
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (del[i - 1] * del[i] <= 0.0) continue;
    const double w1 = 2.0 * h[i] + h[i - 1], w2 = h[i] + 2.0 * h[i - 1];
    d[i] = (w1 + w2) / (w1 / del[i - 1] + w2 / del[i]);
  }
  auto end_slope = [](double h0, double h1, double d0, double d1) {
    double s = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if (s * d0 <= 0.0) return 0.0;
    if (d0 * d1 <= 0.0 && std::fabs(s) > std::fabs(3.0 * d0)) return 3.0 * d0;
    return s;
  };
  d[0] = end_slope(h[0], h[1], del[0], del[1]);
  d[n - 1] = end_slope(h[n - 2], h[n - 3], del[n - 2], del[n - 3]);
  return d;
}
}  // namespace

Tabulated::Tabulated(std::string name, std::string kind, std::vector<double> x, std::vector<double> f, Interp interp,
                     Extrap extrap, std::string source)
    : Element(std::move(name)), kind_(std::move(kind)), source_(std::move(source)), x_(std::move(x)),
      f_(std::move(f)), interp_(interp), extrap_(extrap) {
  if (x_.size() != f_.size()) throw Error(label() + ": " + source_ + ": grid and values differ in length");
  if (x_.size() < 2)
    throw Error(label() + ": " + source_ + ": a table needs at least 2 rows, found " + std::to_string(x_.size()));
  for (std::size_t i = 0; i < x_.size(); ++i) {
    if (!std::isfinite(x_[i]) || !std::isfinite(f_[i]))
      throw Error(label() + ": " + source_ + ": row " + std::to_string(i + 1) + " is not finite");
    if (i > 0 && !(x_[i] > x_[i - 1]))
      throw Error(label() + ": " + source_ + ": grid is not strictly increasing at row " + std::to_string(i + 1) +
                  " (" + fmt(x_[i - 1]) + " then " + fmt(x_[i]) + ")");
  }
  if (interp_ == Interp::pchip) {
    d_ = pchip_slopes(x_, f_);
  } else {
    d_.assign(x_.size(), 0.0);
    d_.front() = (f_[1] - f_[0]) / (x_[1] - x_[0]);
    d_.back() = (f_.back() - f_[f_.size() - 2]) / (x_.back() - x_[x_.size() - 2]);
  }
}

std::size_t Tabulated::segment(double z) const {
  auto it = std::upper_bound(x_.begin(), x_.end(), z);
  const std::size_t i = static_cast<std::size_t>(it - x_.begin());
  return std::clamp<std::size_t>(i == 0 ? 0 : i - 1, 0, x_.size() - 2);
}

double Tabulated::force(double z, double, const double*) const {
  if (z < x_.front() || z > x_.back()) {
    const bool low = z < x_.front();
    const double xe = low ? x_.front() : x_.back(), fe = low ? f_.front() : f_.back();
    switch (extrap_) {
      case Extrap::constant: return fe;
      case Extrap::linear: return fe + (low ? d_.front() : d_.back()) * (z - xe);
      case Extrap::error:
        throw Error(label() + ": input " + fmt(z) + " is outside the table [" + fmt(x_.front()) + ", " +
                    fmt(x_.back()) + "] of " + source_ + " (extrapolation = error)");
    }
  }
  const std::size_t i = segment(z);
  const double h = x_[i + 1] - x_[i], t = (z - x_[i]) / h;
  if (interp_ == Interp::linear) return f_[i] + t * (f_[i + 1] - f_[i]);
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * f_[i] + (t3 - 2 * t2 + t) * h * d_[i] + (-2 * t3 + 3 * t2) * f_[i + 1] +
         (t3 - t2) * h * d_[i + 1];
}

cplx Tabulated::sidf(double A, double w) const {
  if (interp_ != Interp::linear) return Element::sidf(A, w);
  check_sine(0.0, A, w);
  if (A == 0.0) return slope(0.0);
  if (extrap_ == Extrap::error && (-A < x_.front() || A > x_.back())) force(-A < x_.front() ? -A : A, 0.0, nullptr);
  // N = (2 / (pi A^2)) int_{-A}^{A} f(z) z / sqrt(A^2 - z^2) dz, and on each linear piece
  // f = alpha + s z:  int z/sqrt = -sqrt(A^2 - z^2),  int z^2/sqrt = (A^2/2) asin(z/A) - (z/2) sqrt(A^2 - z^2).
  auto prim = [A](double alpha, double s, double z) {
    const double u = std::clamp(z / A, -1.0, 1.0), r = A * std::sqrt((1.0 - u) * (1.0 + u));
    return -alpha * r + s * (0.5 * A * A * std::asin(u) - 0.5 * z * r);
  };
  auto piece = [&](double a, double b) {
    const double zm = 0.5 * (a + b), s = slope(zm), alpha = force(zm, 0.0, nullptr) - s * zm;
    return prim(alpha, s, b) - prim(alpha, s, a);
  };
  double sum = 0.0, a = -A;
  for (double k : x_) {
    if (k <= -A) continue;
    if (k >= A) break;
    sum += piece(a, k);
    a = k;
  }
  sum += piece(a, A);
  return 2.0 * sum / (std::numbers::pi * A * A);
}

double Tabulated::slope(double z) const {
  if (z < x_.front() || z > x_.back()) {
    if (extrap_ == Extrap::constant) return 0.0;
    return z < x_.front() ? d_.front() : d_.back();
  }
  const std::size_t i = segment(z);
  const double h = x_[i + 1] - x_[i], t = (z - x_[i]) / h;
  if (interp_ == Interp::linear) return (f_[i + 1] - f_[i]) / h;
  const double t2 = t * t;
  return ((6 * t2 - 6 * t) * f_[i] + (3 * t2 - 4 * t + 1) * h * d_[i] + (-6 * t2 + 6 * t) * f_[i + 1] +
          (3 * t2 - 2 * t) * h * d_[i + 1]) / h;
}

TabulatedRate::TabulatedRate(std::string name, std::string kind, std::shared_ptr<const Tabulated> law)
    : Element(std::move(name)), kind_(std::move(kind)), law_(std::move(law)), slope0_(law_->linear_gain()) {}

double TabulatedRate::force(double z, double zdot, const double*) const { return (law_->slope(z) - slope0_) * zdot; }

cplx TabulatedRate::sidf(double A, double w) const {
  check_sine(0.0, A, w);
  return cplx(0.0, w * (law_->sidf(A, w).real() - slope0_));
}

cplx TabulatedRate::sidf_dA(double A, double w) const { return cplx(0.0, w * law_->sidf_dA(A, w).real()); }

cplx TabulatedRate::sidf_dw(double A, double w) const {
  check_sine(0.0, A, w);
  return cplx(0.0, law_->sidf(A, w).real() - slope0_);
}

BiasSineDF TabulatedRate::didf(double B, double A, double w) const {
  check_sine(B, A, w);
  return {0.0, cplx(0.0, w * (law_->didf(B, A, w).gain.real() - slope0_))};
}

GaussianDF TabulatedRate::ridf(double m, double sigma, double sigma_dot) const {
  check_gauss(m, sigma, sigma_dot);
  return {0.0, 0.0, law_->ridf(m, sigma, sigma_dot).k - slope0_};
}

}  // namespace dfcont::elements
