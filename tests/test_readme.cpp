// The README stays true: every figure below is computed here and must appear in README.md
// exactly as the code prints it (rounded as the README quotes it). A change that moves a number
// fails this test until the README is updated with it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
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
  // again between the next two stability changes, and folds three more times. A fold's own
  // change of stability (within 1e-5 ft/s of it) is not listed.
  const int kv = light.column("V");
  const double vc = light.number("nonlinear_critical_speed");
  std::vector<std::pair<std::string, double>> specials;  // along the branch
  for (const core::Row& r : light.rows)
    if (r.label == "fold" || r.label == "stability_change") specials.emplace_back(r.label, r.values[kv]);
  std::vector<std::pair<std::string, double>> after;  // those past the critical fold, in order
  bool past = false;
  for (std::size_t i = 0; i < specials.size(); ++i) {
    const auto& [label, V] = specials[i];
    bool at_fold = false;
    for (std::size_t j = (i > 0 ? i - 1 : 0); j <= std::min(i + 1, specials.size() - 1); ++j)
      at_fold = at_fold || (j != i && specials[j].first == "fold" && std::fabs(specials[j].second - V) < 1e-5);
    if (label == "fold" && V == vc) past = true;
    else if (past && !(label == "stability_change" && at_fold)) after.emplace_back(label, V);
  }
  ASSERT_GE(after.size(), 7u);
  EXPECT_EQ(after[0].first, "stability_change");
  EXPECT_EQ(after[1].first, "fold");
  EXPECT_EQ(after[2].first + after[3].first, "stability_changestability_change");
  EXPECT_TRUE(quoted(format("| 144 to 204 ft/s | %.2f to %.2f ft/s", vc, after[0].second)));
  EXPECT_TRUE(quoted(format("folds back at %.2f ft/s, is stable again from %.2f down to %.2f ft/s", after[1].second,
                            after[2].second, after[3].second)));
  std::vector<double> later;  // the folds after that
  for (std::size_t i = 4; i < after.size(); ++i)
    if (after[i].first == "fold") later.push_back(after[i].second);
  ASSERT_EQ(later.size(), 3u);
  EXPECT_TRUE(quoted(format("folds at %.2f, %.2f and %.2f ft/s", later[0], later[1], later[2])));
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
  // and with the shipped viscous damping (integrals to 1e-6: the three digits quoted hold); the
  // car body's acceleration over all frequencies and over 0.5-100 rad/s.
  struct Row {
    std::vector<double> acc, band, z1, z2;
  };
  auto row = [](const std::vector<std::string>& sets, const char* file = "freight_car_light.ini") {
    Row out;
    for (const char* cls : {"4", "5", "6"}) {
      std::vector<std::string> s = sets;
      s.push_back(std::string("class=") + cls);
      s.push_back("random.rel_tol=1e-6");
      s.push_back("rms_band=0.5, 100");
      auto c = analysis::load_case(case_path(file), s);
      c.random->quiet = true;
      const auto r = analysis::random_response(c.model, *c.random);
      const auto& d = c.model.dofs();
      auto element = [&](const std::string& name) {
        for (std::size_t e = 0; e < c.model.elements.size(); ++e)
          if (c.model.elements[e].element->name() == name) return static_cast<int>(e);
        return -1;
      };
      const int yc = static_cast<int>(std::find(d.begin(), d.end(), "y_C") - d.begin());
      out.acc.push_back(r.stats.rms_qddot(yc) / 32.2);  // g
      out.band.push_back(r.band->rms_qddot(yc) / 32.2);
      out.z1.push_back(12 * r.stats.rms_input(element("w1_flange")));  // in
      out.z2.push_back(12 * r.stats.rms_input(element("w2_flange")));
    }
    return out;
  };
  const Row f = row({"friction=1", "viscous=0"}), v = row({});
  EXPECT_TRUE(quoted(format("`--set friction=1 --set viscous=0`): %.3f, %.3f, %.3f g over all frequencies, %.3f, %.3f, %.3f g over "
                            "0.5-100 rad/s (`--set rms_band=0.5,100`)",
                            f.acc[0], f.acc[1], f.acc[2], f.band[0], f.band[1], f.band[2])));
  EXPECT_TRUE(quoted(format("viscous damping as shipped: %.3f, %.3f, %.3f g (%.3f, %.3f, %.3f g over 0.5-100 rad/s)", v.acc[0], v.acc[1],
                            v.acc[2], v.band[0], v.band[1], v.band[2])));
  EXPECT_TRUE(quoted(format("friction %.3f, %.3f, %.3f in; viscous %.3f, %.3f, %.3f in | as above", f.z1[0], f.z1[1], f.z1[2],
                            v.z1[0], v.z1[1], v.z1[2])));
  EXPECT_TRUE(quoted(format("ratios, %.2f and %.2f,", f.z1[0] / f.z1[1], f.z1[1] / f.z1[2])));
  EXPECT_TRUE(quoted(format("friction %.3f, %.3f, %.3f in; viscous %.3f, %.3f, %.3f in | the seed's second", f.z2[0], f.z2[1],
                            f.z2[2], v.z2[0], v.z2[1], v.z2[2])));
  // The loaded car with friction (its start with the friction stuck).
  const Row l = row({"friction=1", "viscous=0"}, "freight_car_loaded.ini");
  EXPECT_TRUE(quoted(format("| not stated | %.3f, %.3f, %.3f g (%.3f, %.3f, %.3f g over 0.5-100 rad/s); Z1 %.3f, %.3f, %.3f in; Z2 %.3f, "
                            "%.3f, %.3f in |",
                            l.acc[0], l.acc[1], l.acc[2], l.band[0], l.band[1], l.band[2], l.z1[0], l.z1[1], l.z1[2], l.z2[0],
                            l.z2[1], l.z2[2])));
}

TEST(Readme, Chapter5StudyTable) {
  // The chapter-5 table: `dfcont study cases/study_chapter5.ini`, every point's lowest limit-cycle
  // speed as the README rounds it (0.1 ft/s), every point a locus, and none of them a nonlinear
  // critical speed (each locus still falls where it reaches its A_max bound).
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / ("dfcont_readme_ch5_" + std::to_string(::getpid()));
  fs::remove_all(out);
  std::string err;
  ASSERT_EQ(test::cli("study " + case_path("study_chapter5.ini") + " --threads 2 --quiet --out " + out.string(), &err), 0) << err;
  std::map<std::string, std::map<std::string, std::string>> cell;  // [profile, gauge][W]
  int ok = 0;
  for (const auto& r : test::csv_rows(out / "study.csv")) {
    ok += r.at("status") == "ok";
    const double v = std::stod(r.at("lowest_cycle_speed"));
    EXPECT_TRUE(std::isnan(std::stod(r.at("nonlinear_critical_speed")))) << r.at("point");
    cell[r.at("profile") + ", " + r.at("gauge") + " in"][r.at("W")] = format("%.1f", v);
  }
  EXPECT_EQ(ok, 27);
  for (const auto& [row, by_w] : cell) {
    std::string name = row;
    if (name.rfind("heumann", 0) == 0) name[0] = 'H';
    EXPECT_TRUE(quoted("| " + name + " | " + by_w.at("15000") + " | " + by_w.at("35000") + " | " + by_w.at("70000") + " |"));
  }
  fs::remove_all(out);
}

TEST(Readme, FreightCarForcedRow) {
  // Figs. 6-7/6-8 row: the light car's DF response to 0.0133 ft alignment at 50 ft/s: the range of
  // its jump frequencies and the front truck's smallest response above 10 rad/s (the wheelbase dropout).
  auto c = analysis::load_forced_case(case_path("freight_car_light.ini"));
  c.options.quiet = true;
  const auto r = analysis::trace_forced(c.model, c.options);
  const auto w = fold_frequencies(r);
  ASSERT_GE(w.size(), 2u);
  const int kw = r.column("omega"), ka = r.column("amplitude");
  double wmin = 0.0, amin = 1e300;
  for (const core::Row& row : r.rows)
    if (row.label.empty() && row.values[kw] > 10.0 && row.values[ka] < amin) amin = row.values[ka], wmin = row.values[kw];
  EXPECT_TRUE(quoted(format("jumps at %.2f-%.2f Hz; the front truck's smallest response above 10 rad/s at %.2f Hz", w.front() / (2 * M_PI),
                            w.back() / (2 * M_PI), wmin / (2 * M_PI))));
}

TEST(Readme, FreightCarOnTheStandInProfiles) {
  // The Fig. 4-5 row's profile-geometry run: the light car with the chapter-5 geometry case
  // (EN 15302 wheel B on UIC60 1:40) at all four wheelsets.
  std::vector<std::string> sets;
  for (const char* w : {"w1", "w2", "w3", "w4"}) {
    sets.push_back(std::string("wheelset.") + w + ".geometry=geometry_chapter5.ini");
    sets.push_back(std::string("wheelset.") + w + ".geometry_unit=ft");
  }
  auto c = analysis::load_hunting_case(case_path("freight_car_light.ini"), sets);
  c.options.quiet = true;
  const auto r = analysis::trace_hunting(c.model, c.options);
  const double vc = r.number("nonlinear_critical_speed");
  double A = 0.0;
  for (const auto& s : test::specials(r, "V", {core::SpecialKind::fold}))
    if (s.x == vc) A = s.A;
  EXPECT_TRUE(quoted(format("the linear critical speed is %.2f ft/s at %.2f Hz and the locus folds many times, its lowest fold at %.2f ft/s (A = %.4f ft)",
                            r.number("linear_critical_speed"), r.number("linear_frequency"), vc, A)));
}
