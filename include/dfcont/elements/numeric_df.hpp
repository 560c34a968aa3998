#pragma once
// The generic numeric path, valid for every element (user tables included):
// Fourier quadrature of the exact law over a cycle split at the law's kinks,
// or, for hysteretic elements, over a settled simulated cycle; Gaussian
// expectations by adaptive quadrature; multi-harmonic output by AFT.
#include <vector>

#include "dfcont/elements/element.hpp"

namespace dfcont::elements {

// Samples per cycle used for hysteretic elements (multiple of 4: the peaks are samples).
inline constexpr int kHysteresisSamples = 1 << 17;

BiasSineDF numeric_didf(const Element& e, double B, double A, double w);
cplx numeric_sidf(const Element& e, double A, double w);
// Gaussian expectations of the exact law (memoryless elements).
GaussianDF numeric_ridf(const Element& e, double m, double sigma, double sigma_dot);
// Narrow-band (Caughey) RIDF: Rayleigh average of the element's SIDF at w_e = sigma_dot/sigma.
GaussianDF narrowband_ridf(const Element& e, double sigma, double sigma_dot);

// Periodic signal a0 + sum_k (a_k cos k theta + b_k sin k theta), k = 1..H.
struct Harmonics {
  double a0 = 0.0;
  std::vector<double> a, b;
  int order() const { return static_cast<int>(a.size()); }
};

// Smallest AFT sample count that makes a polynomial law of the given degree alias-free.
int aft_samples_for_degree(int harmonics, int degree);

// Alternating frequency-time evaluation: element output harmonics 0..H_out for input z.
Harmonics aft(const Element& e, const Harmonics& z, double w, int H_out, int samples);

}  // namespace dfcont::elements
