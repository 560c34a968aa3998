#pragma once
// Shared by the one-run ratio harnesses: best wall time of a few repeats, in milliseconds.
#include <algorithm>
#include <chrono>
#include <ctime>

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

// Best process CPU time of a few repeats, in milliseconds (steadier on a shared machine).
template <class F>
double cpu_ms(int repeats, F&& f) {
  double best = 1e300;
  for (int i = 0; i < repeats; ++i) {
    const std::clock_t t0 = std::clock();
    f();
    best = std::min(best, 1e3 * double(std::clock() - t0) / CLOCKS_PER_SEC);
  }
  return best;
}

}  // namespace dfcont::bench
