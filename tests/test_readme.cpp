// The README stays true: every figure below is computed here and must appear in README.md
// exactly as the code prints it (rounded as the README quotes it). A change that moves a number
// fails this test until the README is updated with it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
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
  // After flange contact, along the branch: stable from the flange fold (the nonlinear critical
  // speed) to the next stability change, then the branch folds back at its next fold, is stable
  // again between the next two stability changes, and folds three more times.
  const int kv = light.column("V");
  const double vc = light.number("nonlinear_critical_speed");
  std::vector<std::pair<std::string, double>> after;  // specials past the critical fold, in order
  bool past = false;
  for (const core::Row& r : light.rows) {
    if (r.label == "fold" && r.values[kv] == vc) past = true;
    else if (past && (r.label == "fold" || r.label == "stability_change") && std::fabs(r.values[kv] - vc) > 1e-6)
      after.emplace_back(r.label, r.values[kv]);  // (not the gain of stability at the fold itself)
  }
  ASSERT_GE(after.size(), 7u);
  EXPECT_EQ(after[0].first, "stability_change");
  EXPECT_EQ(after[1].first, "fold");
  EXPECT_TRUE(quoted(format("| 144 to 204 ft/s | %.2f to %.2f ft/s", vc, after[0].second)));
  EXPECT_TRUE(quoted(format("folds back at %.2f ft/s, is stable again from %.2f down to %.2f ft/s", after[1].second,
                            after[2].second, after[3].second)));
  EXPECT_EQ(after[4].first + after[6].first + after[7].first, "foldfoldfold");
  EXPECT_TRUE(quoted(format("folds at %.2f, %.2f and %.2f ft/s", after[4].second, after[6].second, after[7].second)));
  const auto loaded = hunting("freight_car_loaded.ini");
  EXPECT_TRUE(quoted(format("| %.2f ft/s, %.2f Hz |", loaded.number("linear_critical_speed"), loaded.number("linear_frequency"))));
  const auto lf = loaded.rows_of(core::SpecialKind::fold);
  ASSERT_EQ(lf.size(), 3u);
  EXPECT_EQ(lf[2]->values[kv], loaded.number("nonlinear_critical_speed"));
  EXPECT_TRUE(quoted(format("then a fold at %.2f ft/s", lf[0]->values[kv])));
  EXPECT_TRUE(quoted(format("folds at %.2f and %.2f ft/s (the lowest", lf[1]->values[kv], lf[2]->values[kv])));
}

TEST(Readme, FreightCarFrictionLoci) {
  // The Fig. 5-14 row: cases/freight_car_light_friction.ini's DF locus, its sensitivity to the
  // series stiffness, and the rigid-friction car's warp figures (the warp friction locked).
  auto c = analysis::load_hunting_case(case_path("freight_car_light_friction.ini"));
  c.options.quiet = true;
  const auto r = analysis::trace_hunting(c.model, c.options);
  const core::Scalar* lin = r.result("linear_critical_speed");
  EXPECT_TRUE(lin && !lin->value);  // written as null: no crossing in [1, 400]
  std::vector<const core::Row*> fold[2], change[2];
  for (const auto& sp : r.specials) {
    const core::Row& row = r.rows[sp.row];
    if (row.branch < 0 || row.branch > 1) continue;
    if (sp.kind == core::SpecialKind::fold) fold[row.branch].push_back(&row);
    if (sp.kind == core::SpecialKind::stability_change) change[row.branch].push_back(&row);
  }
  ASSERT_EQ(fold[0].size(), 1u);
  ASSERT_EQ(fold[1].size(), 1u);
  ASSERT_EQ(change[0].size(), 2u);
  ASSERT_EQ(change[1].size(), 2u);
  auto v = [&](const core::Row* row, const char* col) { return row->values[static_cast<std::size_t>(r.column(col))]; };
  EXPECT_TRUE(quoted(format("the lowest fold at %.2f ft/s (A = %.4f ft, %.2f rad/s), stable from %.2f to %.2f ft/s with the "
                            "front truck on its flange (A = %.4f ft, %.2f rad/s at the top)",
                            v(fold[1][0], "V"), v(fold[1][0], "amplitude"), v(fold[1][0], "omega"), v(change[1][0], "V"),
                            v(change[1][1], "V"), v(change[1][1], "amplitude"), v(change[1][1], "omega"))));
  EXPECT_DOUBLE_EQ(r.number("nonlinear_critical_speed"), v(fold[1][0], "V"));
  EXPECT_TRUE(quoted(format("folds at %.2f ft/s and is stable from %.2f to %.2f ft/s with the rear truck", v(fold[0][0], "V"),
                            v(change[0][0], "V"), v(change[0][1], "V"))));
  auto lowest_at = [](const char* series) {
    auto k = analysis::load_hunting_case(case_path("freight_car_light_friction.ini"), {std::string("series=") + series});
    k.options.quiet = true;
    return analysis::trace_hunting(k.model, k.options).number("nonlinear_critical_speed");
  };
  // series = 10 is the case as shipped: r above.
  const std::vector<double> lowest = {lowest_at("5"), r.number("nonlinear_critical_speed"), lowest_at("20"), lowest_at("50")};
  EXPECT_TRUE(quoted(format("the lowest fold is at %.2f, %.2f, %.2f and %.2f ft/s for 5, 10, 20 and 50 times", lowest[0], lowest[1],
                            lowest[2], lowest[3])));
  std::vector<double> w;
  double f = 0.0;
  for (const char* kw : {"3.81e7", "3.81e8", "3.81e9"}) {
    auto l = analysis::load_case(case_path("freight_car_light.ini"), {std::string("K_w=") + kw});
    const model::HopfPoint h = model::linear_hopf(l.model, 1.0, 400.0);
    ASSERT_TRUE(h.found) << kw;
    w.push_back(h.p);
    f = h.w / (2.0 * M_PI);
  }
  EXPECT_TRUE(quoted(format("linear critical speed to %.2f, %.2f and %.2f ft/s at 10, 100 and 1000 times K_w, at %.2f Hz", w[0],
                            w[1], w[2], f)));
}

namespace {
// Rows of a committed validation table (validation/out/DIR/validation.csv), numbers by column.
std::vector<std::map<std::string, double>> committed_validation(const std::string& dir) {
  std::vector<std::map<std::string, double>> rows;
  for (const auto& r : test::csv_rows(std::string(DFCONT_SOURCE_DIR) + "/validation/out/" + dir + "/validation.csv")) {
    std::map<std::string, double> n;
    for (const auto& [k, v] : r) n[k] = std::stod(v);
    rows.push_back(n);
  }
  return rows;
}
}  // namespace

TEST(Readme, FreightCarValidationRows) {
  // The freight table's forced and random validation rows quote validation/REPORT.md (its
  // committed tables in validation/out); validation/run.sh regenerates them from the code.
  const auto light = committed_validation("freight_car_light_forced");
  ASSERT_FALSE(light.empty());
  std::vector<const std::map<std::string, double>*> compared;
  for (const auto& r : light)
    if (r.at("comparable") == 1.0) compared.push_back(&r);
  ASSERT_EQ(compared.size(), 1u);
  const auto& c = *compared[0];
  EXPECT_TRUE(quoted(format("its one comparable point is %.2f %% below the DF (%.4f against %.4f ft at %.4f rad/s)",
                            -100.0 * c.at("amplitude_error"), c.at("exact_amplitude"), c.at("df_amplitude"), c.at("frequency"))));
  const auto loaded = committed_validation("freight_car_loaded_forced");
  int agree = 0, comparable = 0;
  double worst = 0.0;
  for (const auto& r : loaded) {
    agree += r.at("agrees") == 1.0, comparable += r.at("comparable") == 1.0;
    if (r.at("comparable") == 1.0) worst = std::max(worst, std::fabs(r.at("amplitude_error")));
  }
  EXPECT_TRUE(quoted(format("Loaded car: %d of %d points agree, within %.2f %%", agree, comparable, 100.0 * worst)));
  auto range = [](const std::string& dir) {
    double lo = 1e300, hi = 0.0;
    for (const auto& r : committed_validation(dir)) {
      EXPECT_LT(r.at("error"), 0.0) << dir;  // "below Monte Carlo"
      lo = std::min(lo, std::fabs(r.at("error"))), hi = std::max(hi, std::fabs(r.at("error")));
    }
    return format("%.2f-%.2f %%", 100.0 * lo, 100.0 * hi);
  };
  EXPECT_TRUE(quoted("500 s by " + range("freight_car_light_random") + " (light car) and " + range("freight_car_loaded_random") +
                     " (loaded car)"));
}

TEST(Readme, FreightCarRandomTable) {
  // Table 7-1 rows: the light car on class 4, 5, 6 alignment at 50 ft/s, with Table 2-3 friction
  // and with the shipped viscous damping (integrals to 1e-6: the three digits quoted hold).
  auto row = [](const std::vector<std::string>& sets, const char* file = "freight_car_light.ini") {
    std::vector<double> acc, z1, z2;
    for (const char* cls : {"4", "5", "6"}) {
      std::vector<std::string> s = sets;
      s.push_back(std::string("class=") + cls);
      s.push_back("random.rel_tol=1e-6");
      auto c = analysis::load_case(case_path(file), s);
      c.random->quiet = true;
      const auto r = analysis::random_response(c.model, *c.random);
      const auto& d = c.model.dofs();
      auto element = [&](const std::string& name) {
        for (std::size_t e = 0; e < c.model.elements.size(); ++e)
          if (c.model.elements[e].element->name() == name) return static_cast<int>(e);
        return -1;
      };
      acc.push_back(r.stats.rms_qddot(static_cast<int>(std::find(d.begin(), d.end(), "y_C") - d.begin())) / 32.2);  // g
      z1.push_back(12 * r.stats.rms_input(element("w1_flange")));  // in
      z2.push_back(12 * r.stats.rms_input(element("w2_flange")));
    }
    return std::vector<std::vector<double>>{acc, z1, z2};
  };
  const auto f = row({"friction=1", "viscous=0"}), v = row({});
  EXPECT_TRUE(quoted(format("`--set friction=1 --set viscous=0`): %.3f, %.3f, %.3f g (class 4", f[0][0], f[0][1], f[0][2])));
  EXPECT_TRUE(quoted(format("viscous damping as shipped: %.3f, %.3f, %.3f g", v[0][0], v[0][1], v[0][2])));
  {
    auto c = analysis::load_case(case_path("freight_car_light.ini"),
                                 {"friction=1", "viscous=0", "class=4", "random.rel_tol=1e-6", "rms_band=0.5, 100"});
    c.random->quiet = true;
    const auto r = analysis::random_response(c.model, *c.random);
    const auto& d = c.model.dofs();
    const int yc = static_cast<int>(std::find(d.begin(), d.end(), "y_C") - d.begin());
    EXPECT_TRUE(quoted(format("`--set rms_band=0.5,100`: %.3f g)", r.band->rms_qddot(yc) / 32.2)));
  }
  EXPECT_TRUE(quoted(format("friction %.3f, %.3f, %.3f in; viscous %.3f, %.3f, %.3f in | as above", f[1][0], f[1][1],
                            f[1][2], v[1][0], v[1][1], v[1][2])));
  EXPECT_TRUE(quoted(format("ratios, %.2f and %.2f,", f[1][0] / f[1][1], f[1][1] / f[1][2])));
  EXPECT_TRUE(quoted(format("friction %.3f, %.3f, %.3f in; viscous %.3f, %.3f, %.3f in | the seed's second", f[2][0],
                            f[2][1], f[2][2], v[2][0], v[2][1], v[2][2])));
  // The loaded car with friction (its start with the friction stuck).
  const auto l = row({"friction=1", "viscous=0"}, "freight_car_loaded.ini");
  EXPECT_TRUE(quoted(format("| not stated | %.3f, %.3f, %.3f g; Z1 %.3f, %.3f, %.3f in; Z2 %.3f, %.3f, %.3f in |", l[0][0],
                            l[0][1], l[0][2], l[1][0], l[1][1], l[1][2], l[2][0], l[2][1], l[2][2])));
}
