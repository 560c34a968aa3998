#include "dfcont/elements/builtin.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dfcont/error.hpp"
#include "dfcont/numerics/quadrature.hpp"
#include "dfcont/numerics/special.hpp"

namespace dfcont::elements {

using std::numbers::pi;
using numerics::fstar;
using numerics::fstar_complement;
using numerics::fstar_prime;
using numerics::gbias;

namespace {
const double kSqrt2 = std::numbers::sqrt2;
const double kSqrt2OverPi = std::sqrt(2.0 / pi);

double sgn(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

// Unit-slope saturation with limit d under z = B + A sin t (df-reference.md section 8):
// gain N_A, its complement 1 - N_A, and the mean output.
struct SatDidf {
  double gain, complement, mean;
};
SatDidf saturation_didf(double d, double B, double A) {
  if (A == 0.0) {
    const double inside = std::fabs(B) < d ? 1.0 : (std::fabs(B) == d ? 0.5 : 0.0);
    return {inside, 1.0 - inside, std::clamp(B, -d, d)};
  }
  const double up = (d + B) / A, um = (d - B) / A;
  return {0.5 * (fstar(up) + fstar(um)), 0.5 * (fstar_complement(up) + fstar_complement(um)),
          0.5 * A * (gbias(up) - gbias(um))};
}

// Same for z ~ N(m, sigma^2): E[sat'], its complement, E[sat].
SatDidf saturation_ridf(double d, double m, double s) {
  const double a = (d - m) / (kSqrt2 * s), b = (d + m) / (kSqrt2 * s);
  auto h = [&](double mu) {
    return mu * std::erf(mu / (kSqrt2 * s)) + s * kSqrt2OverPi * std::exp(-mu * mu / (2.0 * s * s));
  };
  return {0.5 * (std::erf(a) + std::erf(b)), 0.5 * (std::erfc(a) + std::erfc(b)), 0.5 * (h(m + d) - h(m - d))};
}
}  // namespace

// ---------------------------------------------------------------- piecewise linear
PiecewiseLinear::PiecewiseLinear(std::string name, std::string kind, double K1, double K2, double delta)
    : Element(std::move(name)), kind_(std::move(kind)), K1_(K1), K2_(K2), delta_(delta) {}

double PiecewiseLinear::force(double z, double, const double*) const {
  return K2_ * z + (K1_ - K2_) * std::clamp(z, -delta_, delta_);
}

std::vector<double> PiecewiseLinear::kinks() const {
  if (delta_ == 0.0) return {};
  return {-delta_, delta_};
}

cplx PiecewiseLinear::sidf(double A, double w) const {
  check_sine(0.0, A, w);
  if (delta_ == 0.0) return K2_;
  const double g = delta_ / A;  // A = 0 gives g = inf: f* = 1, the inner slope
  return K1_ * fstar(g) + K2_ * fstar_complement(g);
}

cplx PiecewiseLinear::sidf_dA(double A, double w) const {
  check_sine(0.0, A, w);
  if (delta_ == 0.0 || A == 0.0) return 0.0;
  const double g = delta_ / A;  // dg/dA = -g/A
  return (K1_ - K2_) * fstar_prime(g) * (-g / A);
}

BiasSineDF PiecewiseLinear::didf(double B, double A, double w) const {
  check_sine(B, A, w);
  if (delta_ == 0.0) return {K2_ * B, K2_};
  const SatDidf s = saturation_didf(delta_, B, A);
  return {K2_ * B + (K1_ - K2_) * s.mean, K1_ * s.gain + K2_ * s.complement};
}

GaussianDF PiecewiseLinear::ridf(double m, double sigma, double sigma_dot) const {
  check_gauss(m, sigma, sigma_dot);
  if (delta_ == 0.0) return {K2_ * m, K2_, 0.0};
  const SatDidf s = saturation_ridf(delta_, m, sigma);
  return {K2_ * m + (K1_ - K2_) * s.mean, K1_ * s.gain + K2_ * s.complement, 0.0};
}

// ---------------------------------------------------------------- spring + Coulomb
SpringCoulomb::SpringCoulomb(std::string name, std::string kind, double Ks, double F0)
    : Element(std::move(name)), kind_(std::move(kind)), Ks_(Ks), F0_(F0) {}

double SpringCoulomb::force(double z, double zdot, const double*) const { return Ks_ * z + F0_ * sgn(zdot); }

cplx SpringCoulomb::sidf(double A, double w) const {
  check_sine(0.0, A, w);
  return {Ks_, 4.0 * F0_ / (pi * A)};
}

cplx SpringCoulomb::sidf_dA(double A, double w) const {
  check_sine(0.0, A, w);
  return {0.0, -4.0 * F0_ / (pi * A * A)};
}

BiasSineDF SpringCoulomb::didf(double B, double A, double w) const {
  check_sine(B, A, w);
  return {Ks_ * B, cplx(Ks_, 4.0 * F0_ / (pi * A))};
}

GaussianDF SpringCoulomb::ridf(double m, double sigma, double sigma_dot) const {
  check_gauss(m, sigma, sigma_dot);
  return {Ks_ * m, Ks_, kSqrt2OverPi * F0_ / sigma_dot};
}

// ---------------------------------------------------------------- Jenkins
Jenkins::Jenkins(std::string name, double K, double psi0, double Kbar)
    : Element(std::move(name)), K_(K), psi0_(psi0), Kbar_(Kbar) {}

double Jenkins::force(double z, double, const double* s) const {
  if (!s) throw Error(label() + ": the hysteretic law needs the slider state");
  return K_ * (z - s[0]);
}

void Jenkins::advance(double z, double* s) const { s[0] = std::clamp(s[0], z - psi0_, z + psi0_); }

void Jenkins::state_rate(double z, double zdot, const double* s, double* ds) const {
  const double r = z - s[0];
  const bool sliding = (r >= psi0_ && zdot > 0.0) || (r <= -psi0_ && zdot < 0.0);
  ds[0] = sliding ? zdot : 0.0;
}

cplx Jenkins::sidf(double A, double w) const {
  check_sine(0.0, A, w);
  if (A <= psi0_) return K_;
  // beta = (B - 2 psi0)/B (3-11); K_s = (K/2)[1 + f*(-beta)] = (K/2)(1 - f*(beta)); w C_s = (K/pi)(1 - beta^2).
  const double beta = 1.0 - 2.0 * psi0_ / A;
  const double q = 2.0 * psi0_ / A;  // 1 - beta, exactly
  return {0.5 * K_ * fstar_complement(beta), K_ / pi * q * (2.0 - q)};
}

cplx Jenkins::sidf_dA(double A, double w) const {
  check_sine(0.0, A, w);
  if (A <= psi0_) return 0.0;
  // q = 2 psi0/A, dq/dA = -q/A; beta = 1 - q; sqrt(1 - beta^2) = sqrt(q (2 - q)).
  const double q = 2.0 * psi0_ / A, dq = -q / A;
  return {0.5 * K_ * (4.0 / pi) * std::sqrt(q * (2.0 - q)) * dq, K_ / pi * (2.0 - 2.0 * q) * dq};
}

BiasSineDF Jenkins::didf(double B, double A, double w) const {
  check_sine(B, A, w);
  // The settled loop of a play operator moves with the bias: the mean moment is zero
  // (for A <= psi0 it depends on history; a slider centred on the bias is assumed).
  return {0.0, sidf(A, w)};
}

GaussianDF Jenkins::ridf(double m, double sigma, double sigma_dot) const {
  check_gauss(m, sigma, sigma_dot);
  const double r = psi0_ / sigma, we = sigma_dot / sigma;
  // Rayleigh-averaged SIDF: no-slip part in closed form, slipping part by quadrature.
  const double stuck = 0.5 * K_ * (2.0 - (r * r + 2.0) * std::exp(-0.5 * r * r));
  auto slip = [&](double rho) {
    return rho * rho * rho * std::exp(-0.5 * rho * rho) / 2.0 * sidf(sigma * rho, we).real();
  };
  const double ke = stuck + numerics::integrate<double>(slip, r, std::max(r, 0.0) + 40.0);
  const double cw = kSqrt2OverPi * (K_ * psi0_ / sigma) * std::erfc(r / kSqrt2);  // c_e w_e, closed form
  return {0.0, ke, cw / we};
}

double Jenkins::seed_auxiliary_rate(double sigma_M) const {
  if (!(sigma_M > 0.0) || !std::isfinite(sigma_M))
    throw Error(label() + ": seed auxiliary-state RIDF needs sigma_M > 0, got " + fmt(sigma_M));
  return Kbar_ / psi0_ * std::erfc(K_ * psi0_ / (kSqrt2 * sigma_M));
}

// ---------------------------------------------------------------- cubic
double Cubic::force(double z, double, const double*) const { return beta_ * z * z * z; }

cplx Cubic::sidf(double A, double w) const {
  check_sine(0.0, A, w);
  return 0.75 * beta_ * A * A;
}

cplx Cubic::sidf_dA(double A, double w) const {
  check_sine(0.0, A, w);
  return 1.5 * beta_ * A;
}

BiasSineDF Cubic::didf(double B, double A, double w) const {
  check_sine(B, A, w);
  return {beta_ * (B * B * B + 1.5 * B * A * A), beta_ * (3.0 * B * B + 0.75 * A * A)};
}

GaussianDF Cubic::ridf(double m, double sigma, double sigma_dot) const {
  check_gauss(m, sigma, sigma_dot);
  const double s2 = sigma * sigma;
  return {beta_ * (m * m * m + 3.0 * m * s2), 3.0 * beta_ * (m * m + s2), 0.0};
}

// ---------------------------------------------------------------- one-sided spring
OneSided::OneSided(std::string name, double K, double clearance, double preload)
    : Element(std::move(name)), K_(K), e_(clearance - preload / K) {}

double OneSided::force(double z, double, const double*) const { return K_ * std::max(z - e_, 0.0); }

cplx OneSided::sidf(double A, double w) const { return didf(0.0, A, w).gain; }

cplx OneSided::sidf_dA(double A, double w) const {
  check_sine(0.0, A, w);
  if (A == 0.0) return 0.0;
  const double u = -e_ / A;  // gain (K/2)(1 + f*(u)), du/dA = -u/A
  return 0.5 * K_ * fstar_prime(u) * (-u / A);
}

BiasSineDF OneSided::didf(double B, double A, double w) const {
  check_sine(B, A, w);
  const double c = B - e_;
  if (A == 0.0) return {K_ * std::max(c, 0.0), c > 0.0 ? K_ : (c == 0.0 ? 0.5 * K_ : 0.0)};
  const double u = c / A;
  // max(y, 0) = (y + |y|)/2; mean |c + A sin| = A g(c/A), its sine coefficient = A f*(c/A).
  // For u < 0 use the cancellation-free forms 1 + f*(u) = 1 - f*(-u) and
  // u + g(u) = (2/pi)(sin e - e cos e), e = acos(-u).
  if (u >= 0.0) return {0.5 * K_ * (c + A * gbias(u)), 0.5 * K_ * (1.0 + fstar(u))};
  const double mean = u <= -1.0 ? 0.0 : 0.5 * K_ * A * (2.0 / pi) * numerics::sin_minus_xcos(std::acos(-u));
  return {mean, 0.5 * K_ * fstar_complement(-u)};
}

GaussianDF OneSided::ridf(double m, double sigma, double sigma_dot) const {
  check_gauss(m, sigma, sigma_dot);
  const double u = (m - e_) / sigma;
  return {K_ * ((m - e_) * numerics::normal_cdf(u) + sigma * numerics::normal_pdf(u)), K_ * numerics::normal_cdf(u),
          0.0};
}

Contact::Contact(std::string name, double K, double d_st)
    : OneSided(std::move(name), K, 0.0, K * d_st), static_force_(K * d_st) {}

double Contact::force(double z, double zdot, const double* s) const { return OneSided::force(z, zdot, s) - static_force_; }

BiasSineDF Contact::didf(double B, double A, double w) const {
  BiasSineDF d = OneSided::didf(B, A, w);
  d.mean -= static_force_;
  return d;
}

GaussianDF Contact::ridf(double m, double sigma, double sigma_dot) const {
  GaussianDF g = OneSided::ridf(m, sigma, sigma_dot);
  g.mean -= static_force_;
  return g;
}

}  // namespace dfcont::elements
