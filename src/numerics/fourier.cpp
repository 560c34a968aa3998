#include "dfcont/numerics/fourier.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "dfcont/error.hpp"

namespace dfcont::numerics {

FourierBasis::FourierBasis(int H, int N) : H_(H), N_(N) {
  if (H < 0 || H > 200) throw Error("harmonics H = " + std::to_string(H) + " must be in [0, 200]");
  if (N < 2 * H + 1 || N > 1 << 16)
    throw Error("samples N = " + std::to_string(N) + " must be in [2H + 1, 65536] = [" + std::to_string(2 * H + 1) +
                ", 65536] for H = " + std::to_string(H));
  const int m = size();
  E_.resize(N, m);
  P_.resize(m, N);
  for (int n = 0; n < N; ++n) {
    E_.row(n) = row(theta(n));
    P_(0, n) = 1.0 / N;
    for (int k = 1; k <= H; ++k) {
      P_(cos_index(k), n) = 2.0 * E_(n, cos_index(k)) / N;
      P_(sin_index(k), n) = 2.0 * E_(n, sin_index(k)) / N;
    }
  }
  // d/dtheta (a cos k t + b sin k t) = k b cos k t - k a sin k t.
  D_ = Eigen::MatrixXd::Zero(m, m);
  for (int k = 1; k <= H; ++k) {
    D_(cos_index(k), sin_index(k)) = k;
    D_(sin_index(k), cos_index(k)) = -k;
  }
}

double FourierBasis::theta(int n) const { return 2.0 * std::numbers::pi * n / N_; }

Eigen::RowVectorXd FourierBasis::row(double t) const {
  Eigen::RowVectorXd r(size());
  r(0) = 1.0;
  for (int k = 1; k <= H_; ++k) {
    r(cos_index(k)) = std::cos(k * t);
    r(sin_index(k)) = std::sin(k * t);
  }
  return r;
}

}  // namespace dfcont::numerics
