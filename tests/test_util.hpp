#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <string>

#include "dfcont/elements/catalog.hpp"
#include "dfcont/error.hpp"

namespace dfcont::test {

// |a - b| <= rel * max(|a|, |b|, floor): relative error with an absolute floor for zeros.
inline ::testing::AssertionResult near_rel(double a, double b, double rel, double floor = 1e-300) {
  const double scale = std::max({std::fabs(a), std::fabs(b), floor});
  if (std::fabs(a - b) <= rel * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs " << b << ": relative error " << std::fabs(a - b) / scale
                                       << " > " << rel;
}

// Relative error of a complex gain: |a - b| <= rel * max(|a|, |b|, floor).
inline ::testing::AssertionResult near_rel_c(std::complex<double> a, std::complex<double> b, double rel,
                                             double floor = 1e-300) {
  const double scale = std::max({std::abs(a), std::abs(b), floor});
  if (std::abs(a - b) <= rel * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs " << b << ": relative error " << std::abs(a - b) / scale
                                       << " > " << rel;
}

inline elements::ElementPtr make(const std::string& kind, std::map<std::string, std::string> p) {
  return elements::make_element(kind, "test_" + kind, p);
}

// Runs f, expects dfcont::Error whose message contains every given fragment.
template <class F>
::testing::AssertionResult throws_with(F&& f, std::initializer_list<std::string> fragments) {
  try {
    f();
  } catch (const dfcont::Error& e) {
    const std::string msg = e.what();
    for (const auto& frag : fragments)
      if (msg.find(frag) == std::string::npos)
        return ::testing::AssertionFailure() << "message '" << msg << "' lacks '" << frag << "'";
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "no dfcont::Error thrown";
}

}  // namespace dfcont::test
