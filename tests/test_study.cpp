// Studies: the grid, lookup, derived values and templates of a study file (expected overrides
// written out by hand), each point's result equal to the same analysis run alone by the CLI,
// a failed point recorded while the study goes on, a rerun reusing complete points, and bad
// study files named in their errors.
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "dfcont/analysis/study.hpp"
#include "test_util.hpp"

namespace dfcont::test {
namespace {

namespace fs = std::filesystem;
const std::string kSmall = std::string(DFCONT_TEST_DATA) + "/study/study_small.ini";

analysis::Study small(const std::vector<std::string>& sets = {}) {
  io::CaseConfig cfg(kSmall, sets);
  analysis::Study s = analysis::read_study(cfg);
  cfg.finish();
  return s;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST(Study, PointsCarryTheGridLookupAndDerivedValues) {
  const auto pts = analysis::study_points(small());
  ASSERT_EQ(pts.size(), 4u);  // F0y x p_max, the first name varying slowest
  EXPECT_EQ(pts[0].label, "F0y=2000 p_max=600");
  EXPECT_EQ(pts[1].label, "F0y=2000 p_max=10");
  EXPECT_EQ(pts[3].label, "F0y=4000 p_max=10");
  const std::vector<std::string> want0 = {"wheelset.F0y=2000", "wheelset.K_psi=100000", "wheelset.psi0_deg=0.0625",
                                          "hunting.p_max=600"};
  EXPECT_EQ(pts[0].sets, want0);
  const std::vector<std::string> want2 = {"wheelset.F0y=4000", "wheelset.K_psi=105630", "wheelset.psi0_deg=0.125",
                                          "hunting.p_max=600"};
  EXPECT_EQ(pts[2].sets, want2);
  const auto zipped = analysis::study_points(small({"study.combine=zip"}));
  ASSERT_EQ(zipped.size(), 2u);
  EXPECT_EQ(zipped[1].label, "F0y=4000 p_max=10");
}

TEST(Study, RunsEveryPointRecordsFailuresAndReusesCompletePoints) {
  const fs::path out = fs::temp_directory_path() / ("dfcont_study_" + std::to_string(::getpid()));
  fs::remove_all(out);
  std::string err;
  EXPECT_EQ(cli("study " + kSmall + " --threads 2 --quiet --out " + (out / "s").string(), &err), 0) << err;  // 2 failed
  const auto j = read_json(out / "s" / "study.json");
  ASSERT_EQ(j["points"].size(), 4u);
  EXPECT_EQ(j["counts"]["ok"], 2);
  EXPECT_EQ(j["counts"]["failed"], 2);
  for (int i : {1, 3}) {
    EXPECT_EQ(j["points"][i]["status"], "failed");
    EXPECT_NE(j["points"][i]["reason"].get<std::string>().find("p_max"), std::string::npos) << j["points"][i]["reason"];
  }
  // Point 2 against the same hunting run alone.
  ASSERT_EQ(cli("hunting " + std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini --set wheelset.F0y=4000 "
                "--set wheelset.K_psi=105630 --set wheelset.psi0_deg=0.125 --set hunting.p_max=600 --quiet --out " +
                (out / "alone").string(), &err), 0) << err;
  const auto alone = read_json(out / "alone" / "summary.json");
  for (const char* r : {"linear_critical_speed", "nonlinear_critical_speed"})
    EXPECT_TRUE(near_rel(j["points"][2]["results"][r]["value"].get<double>(), alone["results"][r]["value"].get<double>(), 1e-12)) << r;
  EXPECT_TRUE(fs::exists(out / "s" / "points" / "002" / "branch.csv"));
  EXPECT_TRUE(fs::exists(out / "s" / "plots" / "by_F0y__p_max=600.svg"));
  EXPECT_FALSE(fs::exists(out / "s" / "plots" / "by_F0y__p_max=10.svg"));  // every point of it failed
  EXPECT_EQ(expect_outputs_match_schemas(out / "s"), 1);
  EXPECT_GE(expect_outputs_match_schemas(out / "s" / "points" / "000"), 1);
  // Rerun (on one thread this time): the complete points are reused, with the same results; the
  // failed ones run again.
  EXPECT_EQ(cli("study " + kSmall + " --threads 1 --quiet --out " + (out / "s").string(), &err), 0) << err;
  const auto again = read_json(out / "s" / "study.json");
  EXPECT_EQ(again["counts"]["reused"], 2);
  EXPECT_EQ(again["points"][2]["results"], j["points"][2]["results"]);
  EXPECT_EQ(again["points"][1]["status"], "failed");
  fs::remove_all(out);
}

TEST(Study, AnEditedStudyRecomputesItsChangedPointsAndRereadsNoBrokenSummary) {
  // Issue 42 (weak list): rerun after an edit, the changed points failed (their directories'
  // stamps refused them) with exit 0; a point summary without its plot key was exit 3.
  const fs::path dir = fs::temp_directory_path() / ("dfcont_study_edit_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto write_study = [&](const std::string& friction) {
    std::ofstream(dir / "s.ini") << "[study]\nbase = " << DFCONT_SOURCE_DIR << "/cases/wheelset_deadband.ini\n"
                                 << "analysis = hunting\n[grid]\nF0y = " << friction << "\n[set]\nwheelset.F0y = {F0y}\n";
  };
  const std::string run = "study " + (dir / "s.ini").string() + " --threads 1 --quiet --out " + (dir / "out").string();
  write_study("2000, 4000");
  std::string err;
  ASSERT_EQ(cli(run, &err), 0) << err;
  write_study("2000, 3000");  // point 1 changes
  ASSERT_EQ(cli(run, &err), 0) << err;
  auto j = read_json(dir / "out" / "study.json");
  EXPECT_EQ(j["points"][0]["status"], "reused");
  EXPECT_EQ(j["points"][1]["status"], "ok") << j["points"][1]["reason"];
  // Point 0's summary loses its plot spec: it is computed again, not an internal error.
  auto summary = read_json(dir / "out" / "points" / "000" / "summary.json");
  summary.erase("plot");
  std::ofstream(dir / "out" / "points" / "000" / "summary.json") << summary.dump();
  ASSERT_EQ(cli(run, &err), 0) << err;
  j = read_json(dir / "out" / "study.json");
  EXPECT_EQ(j["points"][0]["status"], "ok");
  EXPECT_EQ(j["points"][1]["status"], "reused");
  fs::remove_all(dir);
}

TEST(Study, BadStudyFilesNameWhatIsWrong) {
  EXPECT_TRUE(throws_with([] { analysis::study_points(small({"set.hunting.p_max={nope}"})); }, {"nope", "F0y", "p_max"}));
  EXPECT_TRUE(throws_with([] { small({"grid.F0y=1,2,3", "study.combine=zip"}); }, {"zip", "F0y", "p_max"}));
  EXPECT_TRUE(throws_with([] { small({"study.base=missing.ini"}); }, {"study.base", "missing.ini"}));
  EXPECT_TRUE(throws_with([] { small({"study.analysis=validate"}); }, {"study.analysis", "validate"}));
  EXPECT_TRUE(throws_with([] { analysis::study_points(small({"grid.F0y=2000,3000"})); }, {"lookup.csv", "F0y=3000"}));
  EXPECT_TRUE(throws_with([] { analysis::study_points(small({"derived.psi=F0y / 0"})); }, {"psi"}));
  // 256^8 = 2^64 times the file's 4 points: the product wrapped to 0 ("0 points") or to a small count (issue 42).
  std::vector<std::string> huge;
  std::string values = "1";
  for (int v = 2; v <= 256; ++v) values += "," + std::to_string(v);
  for (int k = 1; k <= 8; ++k) huge.push_back("grid.g" + std::to_string(k) + "=" + values);
  EXPECT_TRUE(throws_with([&] { analysis::study_points(small(huge)); }, {"73786976294838206464 points", "at most 100000"}));
  std::string err;  // every point failing: exit 1, the table still written
  const auto out = fs::temp_directory_path() / ("dfcont_study_bad_" + std::to_string(::getpid()));
  EXPECT_EQ(cli("study " + kSmall + " --set grid.p_max=5,10 --quiet --out " + out.string(), &err), 1) << err;
  EXPECT_NE(err.find("no point gave a result"), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(out / "study.csv"));
  fs::remove_all(out);
}

}  // namespace dfcont::test
