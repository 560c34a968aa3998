// Issue 42: the crashes, hangs, silent answers and leftovers of the second audit, each with a
// test that fails on the code before its fix (reproducers as the audit ran them).
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <thread>

#include <nlohmann/json.hpp>

#include "dfcont/analysis/case.hpp"
#include "dfcont/geometry/profile.hpp"
#include "dfcont/io/case_file.hpp"
#include "dfcont/io/output.hpp"
#include "dfcont/io/progress.hpp"
#include "dfcont/io/table.hpp"
#include "dfcont/io/text.hpp"
#include "test_util.hpp"

using namespace dfcont;
namespace fs = std::filesystem;

namespace {
std::string case_path(const std::string& name) { return std::string(DFCONT_SOURCE_DIR) + "/cases/" + name; }
fs::path scratch(const std::string& name) { return test::scratch_dir("dfcont_rel2", name); }
nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}
// Files of a directory whose names hold ".tmp." (a temporary left behind).
int temporaries(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) n += e.path().filename().string().find(".tmp.") != std::string::npos;
  return n;
}
}  // namespace

TEST(Reliability2, ProfileSamplingStepHasALowerBound) {
  // Item 5: wheel.step = 1e-6 mm grew past 7.5 GB; 1e-9 overflowed the point count (UBSan).
  for (const char* step : {"1e-6", "1e-9"}) {
    std::string err;
    EXPECT_EQ(test::cli("geometry " + case_path("geometry_s1002_uic60.ini") + " --set wheel.step=" + step +
                            " --quiet --out /tmp/dfcont_never_written",
                        &err),
              2);
    EXPECT_NE(err.find("wheel.step"), std::string::npos) << err;
    EXPECT_NE(err.find("[0.01, 1]"), std::string::npos) << err;
  }
  // Weak list: wheel.r0 = 1e-9 mm ran with negative rolling radii, exit 0.
  std::string err;
  EXPECT_EQ(test::cli("geometry " + case_path("geometry_s1002_uic60.ini") + " --set wheel.r0=1e-9 --quiet --out /tmp/dfcont_never_written", &err), 2);
  EXPECT_NE(err.find("wheel.r0"), std::string::npos) << err;
  EXPECT_NE(err.find("height range"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists("/tmp/dfcont_never_written"));
  // The sampler itself refuses a count beyond its cap instead of overflowing an int.
  EXPECT_TRUE(test::throws_with([] { geometry::s1002_wheel(1e-9); }, {"at most 200000 points"}));
  EXPECT_EQ(geometry::s1002_wheel(0.01).y.size(), 13001u);  // -70..60 mm at 0.01 mm
}

TEST(Reliability2, MonteCarloAndSweepSizesAreBoundedBeforeAnythingRuns) {
  // Item 6: mc_samples = 1e9 ("about 78 000 h"), mc_duration = 3e7 (2.5 GB in 60 s),
  // sweep_points = 1e9 ("about 637 h") ran.
  const std::string r = case_path("wheelset_random.ini"), f = case_path("duffing_hardening.ini");
  struct Probe {
    std::string cmd, key, words;
  };
  for (const Probe& p : {Probe{"validate " + r + " --analysis random --set random.mc_samples=1e9", "random.mc_samples", "[2, 1000000]"},
                         Probe{"validate " + r + " --analysis random --set random.mc_duration=3e7", "random.mc_duration",
                               "MB of noise knots"},
                         Probe{"validate " + r + " --analysis random --set random.mc_samples=100000", "random.mc_samples",
                               "knot-to-knot steps"},
                         Probe{"validate " + f + " --set simulate.sweep_points=1e9", "simulate.sweep_points", "[3, 10000]"},
                         Probe{"validate " + f + " --set simulate.sweep_points=5000 --set simulate.max_periods=1000",
                               "simulate.sweep_points", "forcing periods"},
                         Probe{"simulate " + case_path("wheelset_deadband.ini") + " --samples 10000000", "--samples", "MB of CSV"}}) {
    std::string err;
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(test::cli(p.cmd + " --quiet --out /tmp/dfcont_never_written", &err), 2) << p.cmd;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0) << p.cmd;
    EXPECT_NE(err.find(p.key), std::string::npos) << err;
    EXPECT_NE(err.find(p.words), std::string::npos) << err;
  }
  EXPECT_FALSE(fs::exists("/tmp/dfcont_never_written"));
  // An estimate above its limit is allowed with run.force_large (what --force-large sets); a
  // hard bound is not.
  const std::vector<std::string> big = {"random.mc_samples=100000"};
  EXPECT_TRUE(test::throws_with([&] { analysis::load_case(r, big); }, {"--force-large", "3.3e+09"}));
  EXPECT_NO_THROW(analysis::load_case(r, {"random.mc_samples=100000", "run.force_large=true"}));
  EXPECT_TRUE(test::throws_with([&] { analysis::load_case(r, {"random.mc_samples=2000000", "run.force_large=true"}); },
                                {"[2, 1000000]"}));
  EXPECT_TRUE(test::throws_with([&] { analysis::load_case(r, {"run.force_large=maybe"}); }, {"run.force_large", "maybe"}));
}

TEST(Reliability2, AnEmptyDfBranchIsNothingFoundNotBadInput) {
  // Weak list: shoot and validate gave exit 2 (bad input) for a case whose DF locus is empty,
  // where hunting gives 1 (nothing found). Below the linear critical speed (126.29 ft/s) the
  // Table 2-1 wheelset has no limit cycle.
  const std::string c = case_path("wheelset_deadband.ini") + " --set p_max=100 --quiet --out /tmp/dfcont_rel2_empty_" + std::to_string(::getpid());
  std::string err;
  EXPECT_EQ(test::cli("hunting " + c + "a", &err), 1) << err;
  EXPECT_EQ(test::cli("shoot " + c + "b", &err), 1) << err;
  EXPECT_NE(err.find("no points to start from"), std::string::npos) << err;
  for (const char* x : {"a", "b"}) fs::remove_all("/tmp/dfcont_rel2_empty_" + std::to_string(::getpid()) + x);
}

TEST(Reliability2, ACriticalSpeedIsAFoldOrTheHopfNeverABound) {
  // Item 10: delta_R = 9 (ft) gave nonlinear_critical_speed 95.53 ft/s with exit 0: the A_max
  // bound row, the locus still falling in speed there.
  const fs::path out = scratch("bound");
  std::string err;
  EXPECT_EQ(test::cli("hunting " + case_path("wheelset_deadband.ini") + " --set delta_R=9 --quiet --out " + (out / "a").string(), &err), 1);
  EXPECT_NE(err.find("no nonlinear critical speed"), std::string::npos) << err;
  EXPECT_NE(err.find("reached amplitude = 0.12"), std::string::npos) << err;
  // And a note that a 9 ft flange clearance is no rail vehicle's.
  EXPECT_NE(err.find("breakpoint at 9 ft"), std::string::npos) << err;
  EXPECT_NE(err.find("in the case's units"), std::string::npos) << err;
  const auto j = read_json(out / "a" / "summary.json");
  EXPECT_TRUE(j["results"]["nonlinear_critical_speed"]["value"].is_null());
  EXPECT_NE(j["results"]["nonlinear_critical_speed"]["note"].get<std::string>().find("no fold"), std::string::npos);
  // The shipped case has its fold (tests/data/golden: 131.4697 ft/s).
  EXPECT_EQ(test::cli("hunting " + case_path("wheelset_deadband.ini") + " --quiet --out " + (out / "b").string(), &err), 0) << err;
  const auto k = read_json(out / "b" / "summary.json");
  EXPECT_NEAR(k["results"]["nonlinear_critical_speed"]["value"].get<double>(), 131.4697, 1e-3);
  fs::remove_all(out);
}

TEST(Reliability2, PathsWithANulAreRefusedNotCut) {
  // Item 9: ".../wheelset_deadband.ini\0junk" opened wheelset_deadband.ini.
  const std::string p = case_path("wheelset_deadband.ini") + std::string("\0junk", 5);
  EXPECT_TRUE(test::throws_with([&] { io::CaseConfig c(p, {}); }, {"NUL byte"}));
  EXPECT_TRUE(test::throws_with([&] { io::read_table(std::string(DFCONT_SOURCE_DIR) + "/cases/data/x.csv" + std::string("\0y", 2)); },
                                {"NUL byte"}));
}

TEST(Reliability2, MessagesEscapeBytesThatAreNotText) {
  // Weak list: a binary case file echoed 0x9b (a terminal's CSI) in its message.
  EXPECT_EQ(io::shown("a\x9b[31mb"), "a\\x9b[31mb");
  EXPECT_EQ(io::shown("\xc2\x9b"), "\\xc2\\x9b");         // C1 control as UTF-8
  EXPECT_EQ(io::shown("1 \xc2\xb5m \xe2\x80\x93"), "1 \xc2\xb5m \xe2\x80\x93");  // micro sign, en dash
  const fs::path dir = scratch("binary");
  std::ofstream(dir / "b.ini", std::ios::binary) << "[model]\ntype = rayleigh\nzeta = 0.1\n[rayleigh]\nalpha = 1\n\x9b\x31m = 1\n";
  std::string err;
  EXPECT_EQ(test::cli("keys " + (dir / "b.ini").string(), &err), 2);
  EXPECT_NE(err.find("\\x9b"), std::string::npos) << err;
  EXPECT_EQ(err.find('\x9b'), std::string::npos) << err;
  fs::remove_all(dir);
}

TEST(Reliability2, CaseAndTableFilesHaveASizeCap) {
  // Weak list: /dev/zero as a case file reached 5.9 GB in 40 s.
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(test::throws_with([] { io::CaseConfig c("/dev/zero", {}); }, {"/dev/zero", "larger than 16 MiB"}));
  EXPECT_TRUE(test::throws_with([] { io::read_table("/dev/zero"); }, {"larger than 256 MiB"}));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);
}

TEST(Reliability2, AnOutputDirectoryIsLockedForTheWholeRun) {
  // Item 7: two runs with different command lines into one --out both said "wrote" (8 of 8).
  const fs::path out = scratch("lock");
  const std::string dir = (out / "d").string();
  {
    const io::OutputClaim held = io::claim_output_dir(dir, "dfcont hunting held-by-this-test");
    std::string err;
    EXPECT_EQ(test::cli("hunting " + case_path("rayleigh.ini") + " --quiet --out " + dir, &err), 2);
    EXPECT_NE(err.find("in use by another run"), std::string::npos) << err;
    EXPECT_NE(err.find("pid " + std::to_string(::getpid()) + ": dfcont hunting held-by-this-test"), std::string::npos) << err;
  }
  // Released with its holder: the claim made the directory and nothing was written, so it went.
  EXPECT_FALSE(fs::exists(dir));
  // The stamp comes with the results, not before them: a run refused after the claim (a bad
  // --method is found once the case is read) leaves no directory holding only a stamp.
  std::string err;
  EXPECT_EQ(test::cli("hunting " + case_path("wheelset_deadband.ini") + " --method bogus --quiet --out " + dir, &err), 2);
  EXPECT_FALSE(fs::exists(dir)) << err;
  EXPECT_EQ(test::cli("hunting " + case_path("wheelset_deadband.ini") + " --quiet --out " + dir, &err), 0) << err;
  std::ifstream stamp(dir + "/.dfcont-run");
  std::string line;
  std::getline(stamp, line);
  EXPECT_NE(line.find("--out " + dir), std::string::npos) << line;
  // A second command line is still refused once the first has written.
  EXPECT_EQ(test::cli("hunting " + case_path("wheelset_deadband.ini") + " --set V=200 --quiet --out " + dir, &err), 2);
  EXPECT_NE(err.find("holds the results of"), std::string::npos) << err;
  // df now claims (and checks before computing) like every other command.
  EXPECT_EQ(test::cli("df deadband --set K=3 --set delta=1 --quiet --out " + dir, &err), 2);
  EXPECT_NE(err.find("holds the results of"), std::string::npos) << err;
  fs::remove_all(out);
}

TEST(Reliability2, ASignalWhileWritingLeavesTheOldSetAndNoTemporary) {
  // Item 8: SIGTERM in the write phase left an 82 MB timehistory.csv.tmp.PID for ever.
  const fs::path out = scratch("signal");
  const std::string dir = (out / "s").string();
  const std::string cmd = std::string(DFCONT_CLI) + " simulate " + case_path("wheelset_deadband.ini") +
                          " --samples 200000 --t-end 20 --quiet --out " + dir + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const auto before = fs::file_size(dir + "/timehistory.csv");
  ASSERT_GT(before, std::uintmax_t{1} << 20);  // more than one write chunk
  // The same run again, told to send itself SIGTERM after its first chunk.
  const int rc = std::system(("DFCONT_FAULT=sigterm-in-write " + cmd).c_str());
  // system() reports the shell's status: the child died of SIGTERM (128 + 15 from sh).
  EXPECT_TRUE((WIFSIGNALED(rc) && WTERMSIG(rc) == SIGTERM) || (WIFEXITED(rc) && WEXITSTATUS(rc) == 128 + SIGTERM)) << rc;
  EXPECT_EQ(temporaries(out), 0);
  EXPECT_EQ(fs::file_size(dir + "/timehistory.csv"), before);
  EXPECT_TRUE(fs::exists(dir + "/timehistory.svg"));
  fs::remove_all(out);
}

TEST(Reliability2, ProgressSinksBelongToTheThreadThatInstalledThem) {
  // Item 2: one process-global sink, saved and restored as if calls nested: with two Python
  // threads each passing a callback, one got the other's events, and a later call used a sink
  // already gone (segfault).
  std::vector<std::string> seen[2];
  auto worker = [&](int k) {
    auto fn = std::make_shared<io::ProgressSinkFn>();
    fn->fn = [&, k](const io::ProgressEvent& e) { seen[k].push_back(e.label); };
    const io::ProgressSink sink(fn);
    io::Progress bar("thread " + std::to_string(k), 200, false);
    for (int i = 1; i <= 200; ++i) {
      bar.step(i);
      std::this_thread::yield();
    }
  };
  std::thread a(worker, 0), b(worker, 1);
  a.join();
  b.join();
  for (int k = 0; k < 2; ++k) {
    ASSERT_EQ(seen[k].size(), 200u);
    for (const auto& l : seen[k]) EXPECT_EQ(l, "thread " + std::to_string(k));
  }
  EXPECT_EQ(io::ProgressSink::current(), nullptr);
  // A thread working for another takes its sink on explicitly (a study's pool does).
  int got = 0;
  auto fn = std::make_shared<io::ProgressSinkFn>();
  fn->fn = [&](const io::ProgressEvent&) { ++got; };
  const io::ProgressSink mine(fn);
  std::thread([inherited = io::ProgressSink::current()] {
    const io::ProgressSink s(inherited);
    io::Progress("pool", 3, true).step(3);
  }).join();
  EXPECT_EQ(got, 1);
}

TEST(Reliability2, AFullDiskWhileThePngIsRenderedFailsTheSetAndKeepsTheOldOne) {
  // Weak list: the PNG's write failing on a full disk gave exit 0, deleted the old PNG and
  // blamed rsvg-convert. A 32 kB tmpfs holds the CSV and SVG of a small df table, not the PNG.
  if (std::system("command -v rsvg-convert >/dev/null 2>&1") != 0) GTEST_SKIP() << "no rsvg-convert";
  const fs::path dir = scratch("full");
  if (std::system(("mount -t tmpfs -o size=32k tmpfs " + dir.string() + " 2>/dev/null").c_str()) != 0)
    GTEST_SKIP() << "cannot mount a small tmpfs here";
  std::ofstream(dir / "df.png") << "OLD";
  std::string err;
  const int rc = test::cli("df deadband --set K=3 --set delta=1 --points 20 --quiet --out " + dir.string(), &err);
  std::string old;
  std::getline(std::ifstream(dir / "df.png"), old);  // closed before the unmount
  const int tmps = temporaries(dir);
  const bool csv = fs::exists(dir / "df.csv");
  EXPECT_EQ(std::system(("umount " + dir.string()).c_str()), 0);
  EXPECT_EQ(rc, 2) << err;
  EXPECT_NE(err.find("disk full"), std::string::npos) << err;
  EXPECT_EQ(old, "OLD");
  EXPECT_EQ(tmps, 0);
  EXPECT_FALSE(csv);  // the set is written whole or not at all
  fs::remove_all(dir);
}
