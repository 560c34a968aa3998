#pragma once
// Special functions of describing-function theory (seed eq. 3-7 and
// df-reference.md sections 2 and 8), written to stay accurate at the corners.

namespace dfcont::numerics {

// f*(g) = (2/pi)(asin g + g sqrt(1-g^2)), odd, = sgn(g) for |g| >= 1 (seed 3-7).
double fstar(double g);

// df*/dg = (4/pi) sqrt(1 - g^2) inside |g| < 1, zero outside.
double fstar_prime(double g);

// 1 - f*(g), free of cancellation as g -> 1 (used by deadband and Jenkins at large A).
double fstar_complement(double g);

// Mean of |c + A sin t| divided by A, at u = c/A: (2/pi)(u asin u + sqrt(1-u^2)), |u| otherwise.
double gbias(double u);

// x - sin x without cancellation for small x.
double x_minus_sin(double x);

// Standard normal density and distribution.
double normal_pdf(double u);
double normal_cdf(double u);

}  // namespace dfcont::numerics

namespace dfcont::numerics {
// sin x - x cos x without cancellation for small x.
double sin_minus_xcos(double x);
}  // namespace dfcont::numerics
