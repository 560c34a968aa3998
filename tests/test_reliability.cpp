// Issue 17: defects an audit found after parsing, each with a test that failed before its fix.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <thread>
#include <filesystem>
#include <fstream>

#include "dfcont/analysis/case.hpp"
#include "dfcont/analysis/hunting.hpp"
#include "dfcont/elements/catalog.hpp"
#include "dfcont/io/output.hpp"
#include "dfcont/io/progress.hpp"
#include "dfcont/io/text.hpp"
#include "dfcont/models/builtin_models.hpp"
#include "test_util.hpp"

using namespace dfcont;
namespace fs = std::filesystem;

namespace {
std::string case_path(const std::string& name) { return std::string(DFCONT_SOURCE_DIR) + "/cases/" + name; }
fs::path scratch(const std::string& name) { return test::scratch_dir("dfcont_rel", name); }
}  // namespace

TEST(Reliability, StepOptionsAndSizesAreBounded) {
  // Defects 2 and 3: h0 = 0, hmax < h0, a 1e9-point budget, 1e8 samples or steps ran on and on.
  std::string err;
  EXPECT_EQ(test::cli("hunting " + case_path("wheelset_deadband.ini") + " --set h0=0", &err), 2);
  EXPECT_NE(err.find("hunting.h0"), std::string::npos) << err;
  EXPECT_EQ(test::cli("hunting " + case_path("wheelset_deadband.ini") + " --set hmax=0.001", &err), 2);
  EXPECT_NE(err.find("hunting.hmax"), std::string::npos) << err;
  EXPECT_EQ(test::cli("forced " + case_path("duffing_hardening.ini") + " --set max_points=1e9", &err), 2);
  EXPECT_NE(err.find("forced.max_points"), std::string::npos) << err;
  EXPECT_EQ(test::cli("simulate " + case_path("rayleigh.ini") + " --samples 100000000", &err), 2);
  EXPECT_NE(err.find("--samples"), std::string::npos) << err;
  auto hc = analysis::load_hunting_case(case_path("wheelset_deadband.ini"));
  EXPECT_TRUE(test::throws_with([&] { analysis::eigen_hunting(hc.model, hc.options, 100000000); }, {"--steps"}));
}

TEST(Reliability, DataFilesAreResolvedAgainstTheCaseFileOnly) {
  // Defect 4: a relative geometry file was looked up in the working directory first, so a file of
  // the same name there changed the answer. A decoy table in the working directory must not be
  // read; the case's own table gives the traced fold of the shipped case (139.317240 ft/s,
  // tests/data/golden).
  EXPECT_EQ(elements::resolve_data_path("data/t.csv", "/a/b"), "/a/b/data/t.csv");
  EXPECT_EQ(elements::resolve_data_path("/abs/t.csv", "/a/b"), "/abs/t.csv");
  const fs::path dir = scratch("cwd");
  fs::create_directories(dir / "data");
  std::ofstream(dir / "data" / "synthetic_wheelrail.csv") << "y,dr,ddelta,phi\n0,0,0,0\n1,0.5,0.1,0.01\n";
  const fs::path before = fs::current_path();
  fs::current_path(dir);
  auto hc = analysis::load_hunting_case(case_path("wheelset_geometry.ini"));
  fs::current_path(before);
  hc.options.quiet = true;
  const auto r = analysis::trace_hunting(hc.model, hc.options);
  EXPECT_TRUE(test::near_rel(r.number("nonlinear_critical_speed"), 139.31724043322609, 1e-10));
  // The resolved path is recorded with the model (written to summary.json as provenance).
  ASSERT_EQ(hc.model.data_files.size(), 1u);
  EXPECT_EQ(hc.model.data_files[0], std::string(DFCONT_SOURCE_DIR) + "/cases/data/synthetic_wheelrail.csv");
  fs::remove_all(dir);
}

TEST(Reliability, ControlBytesAndNulAreRefusedNotTruncated) {
  // Defect 5: "3\0e6" was read as 3.
  const std::string nul("V=3\0e6", 6);
  EXPECT_TRUE(test::throws_with([&] { analysis::load_case(case_path("wheelset_deadband.ini"), {nul}); },
                                {"control byte", "\\x00"}));
  const fs::path dir = scratch("nul");
  {
    std::ifstream in(case_path("rayleigh.ini"));
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    text.replace(text.find("alpha = 1"), 9, std::string("alpha = 1\0" "5", 11));
    std::ofstream(dir / "nul.ini", std::ios::binary) << text;
  }
  EXPECT_TRUE(test::throws_with([&] { analysis::load_case((dir / "nul.ini").string()); }, {"rayleigh.alpha", "control byte"}));
  double v = 0.0;
  EXPECT_FALSE(io::parse_double(std::string("3\0e6", 4), v));
  EXPECT_TRUE(io::parse_double(" 3e6 ", v));
  EXPECT_EQ(v, 3e6);
  // Messages neither echo megabytes nor raw bytes.
  const std::string shown = io::shown(std::string(1000000, 'x'));
  EXPECT_LT(shown.size(), 120u);
  EXPECT_NE(shown.find("1000000 bytes"), std::string::npos);
  EXPECT_EQ(io::shown(std::string("a\x01") + "b"), "a\\x01b");
  fs::remove_all(dir);
}

TEST(Reliability, OutputSetsAreWrittenWholeOrNotAtAll) {
  // Defect 6: a failed write left PATH.tmp.PID behind, and a set was replaced file by file.
  const fs::path dir = scratch("set");
  std::ofstream(dir / "a.csv") << "old";
  EXPECT_THROW(io::write_set({{(dir / "a.csv").string(), "new"}, {(dir / "missing" / "b.csv").string(), "x"}}), Error);
  std::ifstream in(dir / "a.csv");
  std::string content;
  in >> content;
  EXPECT_EQ(content, "old");  // nothing replaced
  int leftovers = 0;
  for (const auto& e : fs::directory_iterator(dir)) leftovers += e.path().string().find(".tmp.") != std::string::npos;
  EXPECT_EQ(leftovers, 0);
  // The output directory is checked before the computation.
  std::string err;
  EXPECT_EQ(test::cli("hunting " + case_path("wheelset_deadband.ini") + " --out " + (dir / "a.csv" / "x").string(), &err), 2);
  EXPECT_NE(err.find("a.csv"), std::string::npos) << err;
  fs::remove_all(dir);
}

TEST(Reliability, UndampedRandomCaseFailsAtOnce) {
  // Defect 7: an undamped model spent ~30 s in adaptive quadrature before failing.
  const auto t0 = std::chrono::steady_clock::now();
  auto c = analysis::load_case(case_path("random_duffing.ini"), {"matrix.C=0"});
  EXPECT_TRUE(test::throws_with([&] { analysis::random_response(c.model, *c.random); }, {"not asymptotically stable"}));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
}

TEST(Reliability, SmallerDefects) {
  // Defect 8: a directory as CASE, DOF names that break CSV headers, duplicates.
  EXPECT_TRUE(test::throws_with([] { analysis::load_case(std::string(DFCONT_SOURCE_DIR) + "/cases"); }, {"is a directory"}));
  EXPECT_TRUE(test::throws_with([] { analysis::load_case(case_path("duffing_hardening.ini"), {"matrix.dofs=x\"y"}); },
                                {"matrix.dofs", "letters"}));
  EXPECT_TRUE(test::throws_with(
      [] { analysis::load_case(case_path("matrix_wheelset.ini"), {"matrix.dofs=y_w, y_w"}); }, {"twice"}));
  EXPECT_TRUE(test::throws_with([] { analysis::load_case(case_path("duffing_hardening.ini"), {"AR_max=-1"}); },
                                {"forced.AR_max"}));
  // A megabyte value is cut in the message, not echoed whole.
  try {
    analysis::load_case(case_path("duffing_hardening.ini"), {"matrix.C=" + std::string(1000000, '1') + "x"});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_LT(std::string(e.what()).size(), 400u);
    EXPECT_NE(std::string(e.what()).find("matrix.C"), std::string::npos);
  }
  // An element's physical parameters are required in a case file (a deadband without K used K = 1).
  io::CaseConfig cfg("", {"model.type=matrix", "model.V=1", "matrix.dofs=x", "matrix.M=1", "matrix.K=1",
                          "element.gap.kind=deadband", "element.gap.c=1", "element.gap.b=1", "element.gap.delta=0.1"});
  EXPECT_TRUE(test::throws_with([&] { models::build_model(cfg); }, {"element.gap", "missing key 'K'"}));
}

TEST(Reliability, ProgressShowsTheTimeLeftAndIsSilencedByQuiet) {
  // A loop of 4 equal steps: after step 1 the estimate is three times the elapsed time.
  std::stringstream err;
  auto* old = std::cerr.rdbuf(err.rdbuf());
  {
    io::Progress p("test: step", 4, false, 0.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(120));
    p.step(1, "first");
    p.step(4);
    io::Progress q("quiet", 4, true, 0.0);
    q.step(1);
  }
  std::cerr.rdbuf(old);
  const std::string s = err.str();
  double elapsed = 0, left = 0;
  ASSERT_EQ(std::sscanf(s.c_str(), "test: step: 1/4 (first), %lf s, about %lf s left", &elapsed, &left), 2) << s;
  EXPECT_GE(elapsed, 0.1);
  EXPECT_NEAR(left, 3 * elapsed, 0.15);  // both printed to 0.1 s
  EXPECT_NE(s.find("test: step: 4/4, "), std::string::npos) << s;
  EXPECT_EQ(s.find("left", s.find("4/4")), std::string::npos) << s;
  EXPECT_EQ(s.find("quiet"), std::string::npos) << s;
  EXPECT_EQ(io::duration_text(125), "2 min 05 s");
  EXPECT_EQ(io::duration_text(3720), "1 h 02 min");
}
