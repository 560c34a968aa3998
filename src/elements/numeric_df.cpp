#include "dfcont/elements/numeric_df.hpp"

#include <array>
#include <cmath>
#include <numbers>

#include "dfcont/error.hpp"
#include "dfcont/numerics/quadrature.hpp"
#include "dfcont/numerics/special.hpp"

namespace dfcont::elements {

using std::numbers::pi;
namespace nm = dfcont::numerics;
using nm::operator*;
using nm::operator+=;
using nm::operator-;

namespace {

// Angles in [0, 2pi) where B + A sin(t) crosses a kink of z, or A w cos(t) one of zdot.
std::vector<double> cycle_breakpoints(const Element& e, double B, double A, double w) {
  std::vector<double> t = {0.5 * pi, 1.5 * pi};
  auto wrap = [](double x) { return x < 0.0 ? x + 2.0 * pi : x; };
  for (double k : e.kinks()) {
    const double s = (k - B) / A;
    if (std::fabs(s) > 1.0) continue;
    const double t1 = std::asin(s);
    t.push_back(wrap(t1));
    t.push_back(pi - t1);
  }
  if (e.uses_rate() && w > 0.0) {
    for (double k : e.rate_kinks()) {
      const double c = k / (A * w);
      if (std::fabs(c) > 1.0) continue;
      const double t1 = std::acos(c);
      t.push_back(t1);
      t.push_back(2.0 * pi - t1);
    }
  }
  return t;
}

BiasSineDF hysteretic_didf(const Element& e, double B, double A, double w) {
  const int n = kHysteresisSamples;
  std::vector<double> z(n), zd(n), out(n);
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * pi * i / n;
    z[i] = B + A * std::sin(t);
    zd[i] = A * w * std::cos(t);
  }
  e.steady_cycle(z, zd, out);
  double m = 0.0, s = 0.0, c = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * pi * i / n;
    m += out[i];
    s += out[i] * std::sin(t);
    c += out[i] * std::cos(t);
  }
  // Trapezoid rule on the periodic grid: (2pi/n) sum; N_p = (1/(pi A)) int f sin.
  return {m / n, cplx(2.0 * s / (n * A), 2.0 * c / (n * A))};
}

}  // namespace

BiasSineDF numeric_didf(const Element& e, double B, double A, double w) {
  if (!std::isfinite(B) || !std::isfinite(A) || !(A > 0.0))
    throw Error(e.label() + ": numeric DF needs amplitude A > 0, got " + fmt(A));
  if (e.state_size() > 0) return hysteretic_didf(e, B, A, w);
  // The output at the bias is subtracted first: with A << |B| the harmonic integrals would
  // otherwise lose digits to a large constant that integrates to zero.
  const double f0 = e.force(B, 0.0);
  auto integrand = [&](double t) {
    const double st = std::sin(t), ct = std::cos(t);
    const double f = e.force(B + A * st, A * w * ct) - f0;
    return std::array<double, 3>{f, f * st, f * ct};
  };
  const auto r = nm::integrate_pieces<std::array<double, 3>>(integrand, 0.0, 2.0 * pi, cycle_breakpoints(e, B, A, w));
  return {f0 + r[0] / (2.0 * pi), cplx(r[1] / (pi * A), r[2] / (pi * A))};
}

cplx numeric_sidf(const Element& e, double A, double w) { return numeric_didf(e, 0.0, A, w).gain; }

namespace {
constexpr double kGaussSpan = 14.0;  // +-14 sigma: the tail beyond is below 1e-40

// E over u ~ N(0, 1) of g(u), with breakpoints (in u) given.
template <class V, class G>
V gauss_expect(const G& g, std::vector<double> cuts) {
  auto integrand = [&](double u) { return nm::normal_pdf(u) * g(u); };
  return nm::integrate_pieces<V>(integrand, -kGaussSpan, kGaussSpan, std::move(cuts));
}

std::vector<double> scaled(const std::vector<double>& kinks, double m, double s) {
  std::vector<double> u;
  for (double k : kinks) u.push_back((k - m) / s);
  return u;
}
}  // namespace

GaussianDF numeric_ridf(const Element& e, double m, double sigma, double sigma_dot) {
  if (e.state_size() > 0) throw Error(e.label() + ": hysteretic element: use the narrow-band RIDF");
  if (!(sigma > 0.0)) throw Error(e.label() + ": numeric RIDF needs sigma > 0, got " + fmt(sigma));
  const bool rate = e.uses_rate(), pos = e.uses_position();
  if (rate && !(sigma_dot > 0.0)) throw Error(e.label() + ": numeric RIDF needs sigma_dot > 0");
  const auto ucuts = scaled(e.kinks(), m, sigma);
  const auto vcuts = rate ? scaled(e.rate_kinks(), 0.0, sigma_dot) : std::vector<double>{};
  // Returns {E f, E[(z-m) f]/sigma^2, E[zdot f]/sigma_dot^2} for fixed u (z = m + sigma u).
  auto over_rate = [&](double u) {
    const double z = m + sigma * u;
    if (!rate) {
      const double f = e.force(z, 0.0);
      return std::array<double, 3>{f, f * u / sigma, 0.0};
    }
    auto inner = [&](double v) {
      const double f = e.force(z, sigma_dot * v);
      return std::array<double, 3>{f, f * u / sigma, f * v / sigma_dot};
    };
    return gauss_expect<std::array<double, 3>>(inner, vcuts);
  };
  std::array<double, 3> r = pos ? gauss_expect<std::array<double, 3>>(over_rate, ucuts) : over_rate(0.0);
  if (!pos) r[1] = 0.0;
  return {r[0], r[1], r[2]};
}

GaussianDF narrowband_ridf(const Element& e, double sigma, double sigma_dot) {
  if (!(sigma > 0.0) || !(sigma_dot > 0.0))
    throw Error(e.label() + ": narrow-band RIDF needs sigma > 0 and sigma_dot > 0");
  const double we = sigma_dot / sigma;
  // A Rayleigh(sigma): p(A) = (A/sigma^2) exp(-A^2/(2 sigma^2)); k_e = E[A^2 N(A)] / (2 sigma^2).
  auto integrand = [&](double r) {
    const double A = sigma * r;
    const cplx n = e.sidf(A, we);
    const double wgt = r * r * r * std::exp(-0.5 * r * r) / 2.0;
    return std::array<double, 2>{wgt * n.real(), wgt * n.imag()};
  };
  std::vector<double> cuts;
  for (double k : e.amplitude_kinks()) cuts.push_back(k / sigma);
  const auto r = nm::integrate_pieces<std::array<double, 2>>(integrand, 0.0, 40.0, cuts);
  return {0.0, r[0], r[1] / we};
}

int aft_samples_for_degree(int harmonics, int degree) { return (degree + 1) * harmonics + 1; }

Harmonics aft(const Element& e, const Harmonics& z, double w, int H_out, int samples) {
  if (samples < 2 * H_out + 1)
    throw Error(e.label() + ": AFT needs at least 2H+1 = " + std::to_string(2 * H_out + 1) + " samples, got " +
                std::to_string(samples));
  const int n = samples;
  std::vector<double> zs(n), zds(n), out(n);
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * pi * i / n;
    double v = z.a0, vd = 0.0;
    for (int k = 1; k <= z.order(); ++k) {
      const double c = std::cos(k * t), s = std::sin(k * t);
      v += z.a[k - 1] * c + z.b[k - 1] * s;
      vd += k * w * (-z.a[k - 1] * s + z.b[k - 1] * c);
    }
    zs[i] = v;
    zds[i] = vd;
  }
  e.steady_cycle(zs, zds, out);
  Harmonics h;
  h.a.assign(H_out, 0.0);
  h.b.assign(H_out, 0.0);
  for (int i = 0; i < n; ++i) {
    h.a0 += out[i];
    const double t = 2.0 * pi * i / n;
    for (int k = 1; k <= H_out; ++k) {
      h.a[k - 1] += out[i] * std::cos(k * t);
      h.b[k - 1] += out[i] * std::sin(k * t);
    }
  }
  h.a0 /= n;
  for (int k = 0; k < H_out; ++k) {
    h.a[k] *= 2.0 / n;
    h.b[k] *= 2.0 / n;
  }
  return h;
}

}  // namespace dfcont::elements
