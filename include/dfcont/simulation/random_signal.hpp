#pragma once
// Sample paths of the random inputs for Monte Carlo runs, reproducible from a recorded seed:
// white noise of intensity Q as the linear interpolation of independent N(0, Q/h) samples every
// h seconds (its spectrum is flat to within sinc^4(w h / 2), so h must be far below the system's
// periods), and the track shaping filter xi' = -w0 xi + w sampled exactly (Ornstein-Uhlenbeck)
// and interpolated linearly.
#include <cstdint>
#include <vector>

namespace dfcont::simulation {

class SampledSignal {
 public:
  SampledSignal(double h, std::vector<double> v) : h_(h), v_(std::move(v)) {}
  double value(double t) const;  // linear interpolation; zero outside the record
  double rate(double t) const;
  double duration() const { return h_ * static_cast<double>(v_.size() - 1); }

 private:
  double h_;
  std::vector<double> v_;
};

SampledSignal white_noise(double Q, double h, double duration, std::uint64_t seed);
SampledSignal ou_process(double Q, double w0, double h, double duration, std::uint64_t seed);

}  // namespace dfcont::simulation
