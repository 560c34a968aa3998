#include "dfcont/simulation/random_signal.hpp"

#include <cmath>
#include <random>

#include "dfcont/error.hpp"

namespace dfcont::simulation {

double SampledSignal::value(double t) const {
  const double x = t / h_;
  if (!(x >= 0.0) || x >= static_cast<double>(v_.size() - 1)) return 0.0;
  const auto i = static_cast<std::size_t>(x);
  const double f = x - static_cast<double>(i);
  return v_[i] + f * (v_[i + 1] - v_[i]);
}

double SampledSignal::rate(double t) const {
  const double x = t / h_;
  if (!(x >= 0.0) || x >= static_cast<double>(v_.size() - 1)) return 0.0;
  const auto i = static_cast<std::size_t>(x);
  return (v_[i + 1] - v_[i]) / h_;
}

namespace {
std::size_t samples(double h, double duration) {
  if (!(h > 0.0) || !(duration > 0.0)) throw Error("random signal: step and duration must be > 0");
  return static_cast<std::size_t>(std::ceil(duration / h)) + 2;
}
}  // namespace

SampledSignal white_noise(double Q, double h, double duration, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> n(0.0, std::sqrt(Q / h));
  std::vector<double> v(samples(h, duration));
  for (double& x : v) x = n(gen);
  return {h, std::move(v)};
}

SampledSignal ou_process(double Q, double w0, double h, double duration, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  const double a = std::exp(-w0 * h), stat = std::sqrt(Q / (2.0 * w0));
  const double step = stat * std::sqrt(1.0 - a * a);
  std::vector<double> v(samples(h, duration));
  v[0] = stat * n(gen);  // start in the stationary distribution
  for (std::size_t i = 1; i < v.size(); ++i) v[i] = a * v[i - 1] + step * n(gen);
  return {h, std::move(v)};
}

}  // namespace dfcont::simulation
