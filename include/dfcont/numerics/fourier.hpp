#pragma once
// Real truncated Fourier series on one period, theta in [0, 2 pi):
//   x(theta) = a0 + sum_{k=1..H} a_k cos(k theta) + b_k sin(k theta),
// coefficients stored [a0, a1, b1, ..., aH, bH]. Samples at theta_n = 2 pi n / N. The transforms
// are precomputed real DFT matrices: for the sizes harmonic balance uses (2H+1 <= 41, N <= 1024)
// a dense product beats an FFT call (bench/ratios/harmonic_ratios.cpp measures both).
#include <Eigen/Dense>

namespace dfcont::numerics {

class FourierBasis {
 public:
  // N >= 2H + 1 (the Nyquist bound: harmonics up to H are then recovered exactly).
  FourierBasis(int H, int N);
  int harmonics() const { return H_; }
  int samples() const { return N_; }
  int size() const { return 2 * H_ + 1; }
  static int cos_index(int k) { return k == 0 ? 0 : 2 * k - 1; }
  static int sin_index(int k) { return 2 * k; }
  // N x size: samples from coefficients.
  const Eigen::MatrixXd& synthesis() const { return E_; }
  // size x N: coefficients from samples (exact for trigonometric polynomials of degree < N/2).
  const Eigen::MatrixXd& analysis() const { return P_; }
  // size x size: d/dtheta acting on coefficients.
  const Eigen::MatrixXd& derivative() const { return D_; }
  double theta(int n) const;
  // Basis functions at any angle (a row of the synthesis matrix).
  Eigen::RowVectorXd row(double theta) const;
  // Smallest N free of aliasing for a polynomial law of degree p: N >= (p + 1) H + 1
  // (df-reference.md section 9).
  static int aliasing_free(int H, int degree) { return (degree + 1) * H + 1; }

 private:
  int H_, N_;
  Eigen::MatrixXd E_, P_, D_;
};

}  // namespace dfcont::numerics
