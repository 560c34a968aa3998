// The README stays true: every figure below is computed here and must appear in README.md
// exactly as the code prints it (rounded as the README quotes it). A change that moves a number
// fails this test until the README is updated with it.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "dfcont/analysis/case.hpp"
#include "dfcont/analysis/forced.hpp"
#include "dfcont/analysis/hunting.hpp"
#include "dfcont/analysis/random.hpp"
#include "test_util.hpp"

using namespace dfcont;

namespace {
std::string case_path(const std::string& name) { return std::string(DFCONT_SOURCE_DIR) + "/cases/" + name; }

const std::string& readme() {
  static const std::string text = [] {
    std::ifstream in(std::string(DFCONT_SOURCE_DIR) + "/README.md");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }();
  return text;
}

template <class... A>
std::string format(const char* f, A... a) {
  char b[256];
  std::snprintf(b, sizeof b, f, a...);
  return b;
}

::testing::AssertionResult quoted(const std::string& phrase) {
  if (readme().find(phrase) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "README.md does not say '" << phrase << "' (what the code prints now)";
}

core::BranchRecord hunting(const std::string& name) {
  auto c = analysis::load_hunting_case(case_path(name));
  c.options.quiet = true;
  return analysis::trace_hunting(c.model, c.options);
}

std::vector<double> fold_frequencies(const core::BranchRecord& r) {
  std::vector<double> w;
  for (const auto& s : test::specials(r, "omega", {core::SpecialKind::jump_up, core::SpecialKind::jump_down}))
    w.push_back(s.x);
  std::sort(w.begin(), w.end());
  return w;
}
}  // namespace

TEST(Readme, Table21WheelsetNumbers) {
  const auto r = hunting("wheelset_deadband.ini");
  EXPECT_TRUE(quoted(format("is %.2f ft/s at %.3f Hz", r.number("linear_critical_speed"), r.number("linear_frequency"))));
  EXPECT_TRUE(quoted(format("folds at %.1f ft/s on flange contact", r.number("nonlinear_critical_speed"))));
  EXPECT_TRUE(quoted(format("| wheelset Table 2-1 | DF | %.4f ft/s", r.number("nonlinear_critical_speed"))));
  EXPECT_TRUE(quoted(format("the DF fold (%.6f ft/s)", r.number("nonlinear_critical_speed"))));
}

TEST(Readme, DuffingFoldsCuspAndHarmonicBalance) {
  auto c = analysis::load_forced_case(case_path("duffing_hardening.ini"));
  c.options.quiet = true;
  const auto w = fold_frequencies(analysis::trace_forced(c.model, c.options));
  ASSERT_EQ(w.size(), 2u);
  EXPECT_TRUE(quoted(format("folds %.4f / %.4f rad/s", w[0], w[1])));
  const auto folds = analysis::fold_curve(c.model, c.options);
  EXPECT_TRUE(quoted(format("(%.7f rad/s, F0 = %.7f", folds.number("cusp_frequency"), folds.number("cusp_input_amplitude"))));
  c.options.harmonics = problems::HarmonicSetup{7, 0, false};
  const auto h = fold_frequencies(analysis::trace_forced(c.model, c.options));
  ASSERT_EQ(h.size(), 2u);
  EXPECT_TRUE(quoted(format("folds %.7f / %.7f rad/s", h[0], h[1])));
  EXPECT_TRUE(quoted(format("| | 7 | %.10f, %.10f |", h[0], h[1])));
}

TEST(Readme, RandomDuffingVariance) {
  auto c = analysis::load_case(case_path("random_duffing.ini"));
  const auto r = analysis::random_response(c.model, *c.random);
  EXPECT_TRUE(quoted(format("sigma^2 = %.7f", r.frequency.sigma(0) * r.frequency.sigma(0))));
}

TEST(Readme, FreightCarTable) {
  const auto light = hunting("freight_car_light.ini");
  const double v = light.number("linear_critical_speed"), w = 2 * M_PI * light.number("linear_frequency");
  EXPECT_TRUE(quoted(format("| 144 ft/s | %.2f ft/s |", v)));
  EXPECT_TRUE(quoted(format("| about 12 rad/s | %.2f rad/s |", w)));
  EXPECT_TRUE(quoted(format("a vertical line at %.2f ft/s |", v)));
  // After flange contact: stable from the flange fold (the nonlinear critical speed) to the
  // highest stability change, then the branch folds back at its upper fold.
  const int kv = light.column("V");
  double lost = 0.0, upper = 0.0;
  for (const core::Row* r : light.rows_of(core::SpecialKind::stability_change)) lost = std::max(lost, r->values[kv]);
  for (const core::Row* r : light.rows_of(core::SpecialKind::fold)) upper = std::max(upper, r->values[kv]);
  EXPECT_TRUE(quoted(format("| 144 to 204 ft/s | %.2f to %.2f ft/s", light.number("nonlinear_critical_speed"), lost)));
  EXPECT_TRUE(quoted(format("folds back at %.2f ft/s", upper)));
  const auto loaded = hunting("freight_car_loaded.ini");
  EXPECT_TRUE(quoted(format("| %.2f ft/s, %.2f Hz |", loaded.number("linear_critical_speed"), loaded.number("linear_frequency"))));
  EXPECT_TRUE(quoted(format("then a fold at %.2f ft/s", loaded.number("nonlinear_critical_speed"))));
}
