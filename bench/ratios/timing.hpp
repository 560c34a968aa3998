#pragma once
// Shared by the one-run ratio harnesses: best wall time of a few repeats, in milliseconds.
#include <algorithm>
#include <chrono>

namespace dfcont::bench {

template <class F>
double best_ms(int repeats, F&& f) {
  double best = 1e300;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

}  // namespace dfcont::bench
