// The CLI as a user runs it: exit codes, files written, messages on bad input.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "dfcont/cli/commands.hpp"
#include "dfcont/io/table.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace {
int run(const std::string& args, std::string* err = nullptr) { return dfcont::test::cli(args, err); }
}  // namespace

TEST(Cli, HelpAndVersion) {
  EXPECT_EQ(run("--help"), 0);
  EXPECT_EQ(run("--version"), 0);
  EXPECT_EQ(run("df --help"), 0);
  EXPECT_EQ(run("df --list"), 0);
  std::string err;
  EXPECT_EQ(run("nosuch", &err), 2);
  EXPECT_NE(err.find("unknown command 'nosuch'"), std::string::npos);
  EXPECT_EQ(run("huntin", &err), 2);
  EXPECT_NE(err.find("did you mean 'hunting'?"), std::string::npos) << err;
}

TEST(Cli, MisspellingsGetSuggestionsAndAbbreviationsAreRejected) {
  const std::string c = std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini";
  std::string err;
  EXPECT_EQ(run("hunting " + c + " --ipop", &err), 2);  // not silently --ipopt
  EXPECT_NE(err.find("unknown option '--ipop' (did you mean '--ipopt'?)"), std::string::npos) << err;
  EXPECT_EQ(run("hunting " + c + " --qiet", &err), 2);
  EXPECT_NE(err.find("did you mean '--quiet'?"), std::string::npos) << err;
  const fs::path none = fs::temp_directory_path() / ("dfcont_bad_" + std::to_string(::getpid())) / "deeper";
  EXPECT_EQ(run("hunting " + c + " --set hunting.p_mx=300 --out " + none.string(), &err), 2);  // a key the reader asks for
  EXPECT_NE(err.find("did you mean 'hunting.p_max'?"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(none.parent_path())) << "bad input left a directory behind";
  EXPECT_EQ(run("hunting " + c + " --set A_strat=0.01", &err), 2);
  EXPECT_NE(err.find("did you mean 'A_start'?"), std::string::npos) << err;
}

TEST(Cli, DfWritesCsvAndSvgForEveryElement) {
  for (const char* kind : {"deadband", "hardening", "stop", "saturation", "coulomb", "spring_coulomb", "jenkins",
                           "cubic", "one_sided", "contact", "tabulated", "wheelrail"}) {
    const fs::path out = fs::temp_directory_path() / (std::string("dfcont_df_") + kind);
    fs::remove_all(out);
    ASSERT_EQ(run(std::string("df ") + kind + " --quiet --points 40 --out " + out.string()), 0) << kind;
    const auto t = dfcont::io::read_table((out / "df.csv").string());
    EXPECT_EQ(t.column("amplitude").size(), 40u) << kind;
    // The CSV carries both paths; they agree (hysteretic: simulated cycle, 1e-6).
    const auto& p = t.column("gain_in_phase");
    const auto& q = t.column("gain_quadrature");
    const auto& n = t.column("numeric_in_phase");
    for (std::size_t i = 0; i < p.size(); ++i)
      EXPECT_TRUE(dfcont::test::near_rel(p[i], n[i], 1e-6, std::hypot(p[i], q[i]) + 1e-300)) << kind << " row " << i;
    EXPECT_TRUE(fs::file_size(out / "df.svg") > 1000) << kind;
  }
}

TEST(Cli, DfExampleFromTheIssue) {
  // dfcont df deadband --set K=3 --set delta=1 tabulates K[1 - f*(delta/A)]: at A = 2 it is 1.173006656867.
  const fs::path out = fs::temp_directory_path() / "dfcont_df_example";
  ASSERT_EQ(run("df deadband --set K=3 --set delta=1 --amin 1 --amax 3 --points 3 --quiet --out " + out.string()), 0);
  const auto t = dfcont::io::read_table((out / "df.csv").string());
  EXPECT_TRUE(dfcont::test::near_rel(t.column("gain_in_phase")[1], 1.173006656867, 1e-12));
}

TEST(Cli, DfBadInput) {
  std::string err;
  EXPECT_EQ(run("df deadband --set K=-1", &err), 2);
  EXPECT_NE(err.find("'K' = -1"), std::string::npos) << err;
  EXPECT_EQ(run("df deadband --set delta=nan", &err), 2);
  EXPECT_NE(err.find("'delta'"), std::string::npos) << err;
  EXPECT_EQ(run("df deadband --set Q=1", &err), 2);
  EXPECT_NE(err.find("unknown parameter 'Q'"), std::string::npos) << err;
  EXPECT_EQ(run("df deadband --amin 2 --amax 1", &err), 2);
  EXPECT_EQ(run("df deadband --bogus", &err), 2);
  EXPECT_EQ(run("df nosuch", &err), 2);
  EXPECT_NE(err.find("unknown element kind"), std::string::npos) << err;
  EXPECT_EQ(run("df tabulated --set file=" + std::string(DFCONT_TEST_DATA) + "/nonmonotone.csv", &err), 2);
  EXPECT_NE(err.find("not strictly increasing"), std::string::npos) << err;
}

TEST(Cli, HuntingWritesBranchSummaryAndPlot) {
  const fs::path out = fs::temp_directory_path() / "dfcont_hunting_cli";
  fs::remove_all(out);
  ASSERT_EQ(run("hunting " + std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini --quiet --out " +
                out.string()),
            0);
  const auto t = dfcont::io::read_table((out / "branch.csv").string(), {"label"});
  EXPECT_GT(t.column("V").size(), 50u);
  EXPECT_NE(std::count(t.text_column("label").begin(), t.text_column("label").end(), "fold"), 0);
  for (const char* c : {"branch", "point", "label", "amplitude", "frequency_hz", "amp_y_w", "phase_deg_psi_w", "stable",
                        "unstable", "re_lambda_plus", "residual", "converged"})
    EXPECT_NO_THROW(t.column(c)) << c;
  std::ifstream js(out / "summary.json");
  std::stringstream ss;
  ss << js.rdbuf();
  for (const char* k : {"\"linear_critical_speed\"", "\"linear_frequency\"", "\"nonlinear_critical_speed\"",
                        "\"special_points\"", "\"fold\"", "\"stability_change\"", "\"branches\"", "\"stop_reason\"",
                        "\"start_stop_reason\"", "\"units\""})
    EXPECT_NE(ss.str().find(k), std::string::npos) << k;
  EXPECT_GT(fs::file_size(out / "locus.svg"), 2000u);
  std::string err;
  EXPECT_EQ(run("hunting " + std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini --set bogus=1", &err), 2);
  EXPECT_NE(err.find("bogus"), std::string::npos) << err;
  EXPECT_EQ(run("hunting /nonexistent.ini", &err), 2);
  EXPECT_NE(err.find("/nonexistent.ini"), std::string::npos) << err;
}

TEST(Cli, HuntingMatrixModelWithIpopt) {
  // The matrix-model case through the CLI, with the Ipopt critical speed in the summary; its
  // value is the traced fold (131.47 ft/s, Table 2-1 wheelset; see test_hunting).
  const fs::path out = fs::temp_directory_path() / ("dfcont_hunting_ipopt_" + std::to_string(::getpid()));
  fs::remove_all(out);
  ASSERT_EQ(run("hunting " + std::string(DFCONT_SOURCE_DIR) + "/cases/matrix_wheelset.ini --ipopt --quiet --out " +
                out.string()),
            0);
  std::ifstream js(out / "summary.json");
  std::stringstream ss;
  ss << js.rdbuf();
  const std::string s = ss.str();
  ASSERT_NE(s.find("\"ipopt_critical\""), std::string::npos);
  const auto at = s.find("\"speed\"", s.find("\"ipopt_critical\""));
  EXPECT_NEAR(std::stod(s.substr(s.find(':', at) + 1)), 131.4697, 1e-3);
  std::string err;
  EXPECT_EQ(run("hunting " + std::string(DFCONT_SOURCE_DIR) + "/cases/matrix_wheelset.ini --set matrix.C=1/W", &err),
            2);
  EXPECT_NE(err.find("matrix.C"), std::string::npos) << err;
  fs::remove_all(out);
}

TEST(Cli, ForcedWritesBranchSummaryPlotAndFoldCurve) {
  // Duffing hardening case; fold values are asserted in test_forced (issue 4 reference numbers).
  const fs::path out = fs::temp_directory_path() / ("dfcont_forced_cli_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string c = std::string(DFCONT_SOURCE_DIR) + "/cases/duffing_hardening.ini";
  ASSERT_EQ(run("forced " + c + " --quiet --out " + out.string()), 0);
  std::ifstream js(out / "summary.json");
  std::stringstream ss;
  ss << js.rdbuf();
  for (const char* k : {"\"special_points\"", "\"jump_up\"", "\"jump_down\"", "\"jumps_to_amplitude\"",
                        "\"peak_amplitude\"", "\"branches\"", "\"stop_reason\"", "\"units\"", "\"hysteresis_from\""})
    EXPECT_NE(ss.str().find(k), std::string::npos) << k;
  const auto t = dfcont::io::read_table((out / "branch.csv").string(), {"label"});
  EXPECT_GT(t.column("omega").size(), 100u);
  EXPECT_GT(fs::file_size(out / "response.svg"), 2000u);
  // Another command line never replaces these results: it is refused, and writes elsewhere.
  std::string refused;
  EXPECT_EQ(run("forced " + c + " --two-parameter --quiet --out " + out.string(), &refused), 2);
  EXPECT_NE(refused.find("holds the results of 'dfcont forced " + c), std::string::npos) << refused;
  EXPECT_TRUE(fs::exists(out / "response.svg"));
  const fs::path folds = out / "folds";
  ASSERT_EQ(run("forced " + c + " --two-parameter --quiet --out " + folds.string()), 0);
  EXPECT_GT(dfcont::io::read_table((folds / "folds.csv").string(), {"label"}).column("omega").size(), 20u);
  {
    std::ifstream fj(folds / "summary.json");
    std::stringstream fs2;
    fs2 << fj.rdbuf();
    EXPECT_NE(fs2.str().find("\"cusp_frequency\""), std::string::npos);
  }
  EXPECT_GT(fs::file_size(folds / "folds.svg"), 1000u);
  std::string err;
  EXPECT_EQ(run("forced " + c + " --sweep sideways", &err), 2);
  EXPECT_NE(err.find("sideways"), std::string::npos) << err;
  fs::remove_all(out);
}

TEST(Cli, SimulateAndValidateWriteTheirFiles) {
  const fs::path out = fs::temp_directory_path() / ("dfcont_sim_cli_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string c = std::string(DFCONT_SOURCE_DIR) + "/cases/rayleigh.ini";
  ASSERT_EQ(run("simulate " + c + " --quiet --t-end 30 --samples 600 --y0 2,0 --out " + out.string()), 0);
  const auto t = dfcont::io::read_table((out / "timehistory.csv").string());
  ASSERT_EQ(t.column("t").size(), 601u);
  // Rayleigh at zeta = 0.1 from y = 2: by t = 30 the cycle has amplitude ~1.16 (validation tests).
  double mx = 0.0;
  for (std::size_t i = 400; i < 601; ++i) mx = std::max(mx, std::fabs(t.column("y")[i]));
  EXPECT_NEAR(mx, 1.16, 0.03);
  EXPECT_GT(fs::file_size(out / "timehistory.svg"), 2000u);
  const fs::path vout = out / "validate";
  ASSERT_EQ(run("validate " + c + " --quiet --points 3 --out " + vout.string()), 0);
  std::ifstream js(vout / "summary.json");
  std::stringstream ss;
  ss << js.rdbuf();
  for (const char* k : {"\"points\"", "\"df_amplitude\"", "\"exact_amplitude\"", "\"amplitude_error\"",
                        "\"df_stability\"", "\"exact_stability\"", "\"verdict\"", "\"max_amplitude_error\"",
                        "\"median_amplitude_error\"", "\"df_nonlinear_critical_speed\"", "\"sim_nonlinear_critical_speed\""})
    EXPECT_NE(ss.str().find(k), std::string::npos) << k;
  EXPECT_TRUE(fs::exists(vout / "validation.csv") && fs::exists(vout / "validation.svg") && fs::exists(vout / "report.md"));
  std::string err;
  EXPECT_EQ(run("simulate " + c + " --y0 1,2,3", &err), 2);
  EXPECT_NE(err.find("--y0"), std::string::npos) << err;
  EXPECT_EQ(run("validate " + c + " --analysis forced", &err), 2);
  EXPECT_NE(err.find("[forced]"), std::string::npos) << err;
  fs::remove_all(out);
}

TEST(Cli, ShootWritesTheExactBranchAndRejectsBadOptions) {
  // The Rayleigh cycle's exact branch: files written, the DF branch drawn beside it; bad options
  // exit 2 naming the option.
  const fs::path out = fs::temp_directory_path() / "dfcont_cli_shoot";
  fs::remove_all(out);
  const std::string c = std::string(DFCONT_SOURCE_DIR) + "/cases/rayleigh.ini";
  ASSERT_EQ(run("shoot " + c + " --quiet --out " + out.string()), 0);
  const auto t = dfcont::io::read_table((out / "branch.csv").string(), {"label"});
  EXPECT_GT(t.column("period").size(), 10u);
  std::ifstream js(out / "summary.json");
  std::stringstream ss;
  ss << js.rdbuf();
  for (const char* k : {"\"stop_reason\"", "\"segments\"", "\"provenance\""})
    EXPECT_NE(ss.str().find(k), std::string::npos) << k;
  std::ifstream sv(out / "branch.svg");
  std::stringstream svg;
  svg << sv.rdbuf();
  EXPECT_NE(svg.str().find("DF stable"), std::string::npos);
  std::string err;
  EXPECT_EQ(run("shoot " + c + " --segments 0", &err), 2);
  EXPECT_NE(err.find("--segments"), std::string::npos) << err;
  EXPECT_EQ(run("shoot " + c + " --derivatives exact", &err), 2);
  EXPECT_NE(err.find("--derivatives"), std::string::npos) << err;
  EXPECT_EQ(run("shoot " + c + " --analysis forced", &err), 2);
  EXPECT_NE(err.find("[forced]"), std::string::npos) << err;
  fs::remove_all(out);
}

TEST(Cli, HarmonicsOptionWritesHarmonicColumnsAndRejectsBadValues) {
  // --harmonics 3 on the forced Duffing: harmonic amplitudes per DOF, Hill stability, H in the
  // plot; bad values exit 2 naming the key.
  const fs::path out = fs::temp_directory_path() / ("dfcont_cli_hb_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string c = std::string(DFCONT_SOURCE_DIR) + "/cases/duffing_hardening.ini";
  ASSERT_EQ(run("forced " + c + " --quiet --harmonics 3 --out " + out.string()), 0);
  const auto t = dfcont::io::read_table((out / "branch.csv").string(), {"label"});
  for (const char* k : {"bias_x", "h2_x", "h3_x", "peak_x"}) EXPECT_GT(t.column(k).size(), 100u) << k;
  std::ifstream sv(out / "response.svg");
  std::stringstream svg;
  svg << sv.rdbuf();
  EXPECT_NE(svg.str().find("H = 3"), std::string::npos);
  std::string err;
  EXPECT_EQ(run("forced " + c + " --harmonics -1 --out " + out.string(), &err), 2);
  EXPECT_NE(err.find("forced.harmonics"), std::string::npos) << err;
  EXPECT_EQ(run("forced " + c + " --harmonics 3 --samples 4 --out " + out.string(), &err), 2);
  EXPECT_NE(err.find("forced.samples"), std::string::npos) << err;
  const std::string w = std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini";
  EXPECT_EQ(run("hunting " + w + " --harmonics 3 --ipopt --out " + out.string(), &err), 2);
  EXPECT_NE(err.find("--harmonics"), std::string::npos) << err;
  fs::remove_all(out);
}

TEST(Cli, RandomWritesSummaryAndPsd) {
  // Seed 3-76 value 10.6936641 for sigma^2 is asserted in test_random; here the files and keys.
  const fs::path out = fs::temp_directory_path() / ("dfcont_random_cli_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string c = std::string(DFCONT_SOURCE_DIR) + "/cases/random_duffing.ini";
  ASSERT_EQ(run("random " + c + " --quiet --out " + out.string()), 0);
  std::ifstream js(out / "summary.json");
  std::stringstream ss;
  ss << js.rdbuf();
  for (const char* k : {"\"rms_x\"", "\"frequency_domain_iterations\"", "\"frequency_domain_converged\"", "\"units\"",
                        "\"lyapunov_sigma_spring\"", "\"frequency_domain_sigma_spring\""})
    EXPECT_NE(ss.str().find(k), std::string::npos) << k;
  const auto t = dfcont::io::read_table((out / "psd.csv").string(), {"label"});
  EXPECT_EQ(t.column("omega").size(), 400u);
  EXPECT_GT(fs::file_size(out / "psd.svg"), 2000u);
  std::string err;
  EXPECT_EQ(run("random " + std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini", &err), 2);
  EXPECT_NE(err.find("[random]"), std::string::npos) << err;
  fs::remove_all(out);
}

TEST(Cli, ProvenanceNamesCommandLineCaseHashAndCommit) {
  const fs::path out = fs::temp_directory_path() / ("dfcont_prov_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string c = std::string(DFCONT_SOURCE_DIR) + "/cases/rayleigh.ini";
  // Exit 1: the Rayleigh cycle exists at every zeta, so the locus runs into p_min without a fold
  // and there is no critical value (the files are written all the same).
  ASSERT_EQ(run("hunting " + c + " --set alpha=0.5 --quiet --out " + (out / "a").string()), 1);
  ASSERT_EQ(run("validate " + std::string(DFCONT_SOURCE_DIR) + "/cases/duffing_softening.ini --points 2 --quiet --out " +
                (out / "b").string()), 0);
  auto text = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  const std::string a = text(out / "a" / "summary.json"), b = text(out / "b" / "summary.json");
  EXPECT_NE(a.find("\"command_line\": \"dfcont hunting " + c + " --set alpha=0.5 --out " + (out / "a").string() + "\""),
            std::string::npos) << a;
  for (const char* k : {"\"build_commit\"", "\"case_fnv1a64\"", "\"overrides\"", "\"version\""}) {
    EXPECT_NE(a.find(k), std::string::npos) << k;
    EXPECT_NE(b.find(k), std::string::npos) << k;  // validate too
  }
  // Two different case files give different hashes (16 hex digits each).
  auto hash = [](const std::string& s) { const auto i = s.find("\"case_fnv1a64\": \""); return s.substr(i + 17, 16); };
  EXPECT_NE(hash(a), hash(b));
  EXPECT_EQ(hash(a).find_first_not_of("0123456789abcdef"), std::string::npos);
  // The commit is the checkout's HEAD at build time (cmake/commit.cmake rewrites it at every
  // build, no reconfigure needed): in a git checkout built after its last commit, git's own answer.
  const fs::path head = out / "head.txt";
  if (std::system(("git -C " + std::string(DFCONT_SOURCE_DIR) + " rev-parse --short HEAD > " + head.string() + " 2>/dev/null").c_str()) == 0) {
    std::string commit = text(head);
    while (!commit.empty() && (commit.back() == '\n' || commit.back() == '\r')) commit.pop_back();
    if (!commit.empty()) EXPECT_NE(a.find("\"build_commit\": \"" + commit + "\""), std::string::npos) << commit;
  }
  fs::remove_all(out);
}

TEST(Cli, KeysListsGivenValuesAndDefaults) {
  // wheelset_deadband.ini gives hunting.p_max = 800 and leaves hunting.tol to its default 1e-12
  // (README: "tol (scaled residual, default 1e-12)"); an override shows as given.
  std::stringstream out;
  auto* old = std::cout.rdbuf(out.rdbuf());
  const int rc = dfcont::cli::dispatch({"keys", std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini", "--set", "K_y=12000"});
  std::cout.rdbuf(old);
  ASSERT_EQ(rc, 0);
  const std::string s = out.str();
  EXPECT_NE(s.find("[hunting]\n"), std::string::npos) << s;
  EXPECT_NE(s.find("p_max = 800    # ft/s, upper end of the continuation range\n"), std::string::npos) << s;
  EXPECT_NE(s.find("tol = 1e-12    # default; Newton residual tolerance"), std::string::npos) << s;
  EXPECT_NE(s.find("A_max = 0.12    # ft, largest limit-cycle amplitude"), std::string::npos) << s;
  EXPECT_NE(s.find("K_y = 12000    # lb/ft,"), std::string::npos) << s;
  EXPECT_NE(s.find("[model]\n"), std::string::npos) << s;
  EXPECT_NE(s.find("type = wheelset_deadband    # "), std::string::npos) << s;
}

TEST(Cli, KeysDocumentsEveryKeyOfEveryShippedCase) {
  // Every key a shipped case reads has a unit or meaning in `dfcont keys` (a comment after it).
  for (const auto& e : fs::directory_iterator(std::string(DFCONT_SOURCE_DIR) + "/cases")) {
    if (e.path().extension() != ".ini") continue;
    std::stringstream out;
    auto* old = std::cout.rdbuf(out.rdbuf());
    const int rc = dfcont::cli::dispatch({"keys", e.path().string()});
    std::cout.rdbuf(old);
    ASSERT_EQ(rc, 0) << e.path();
    std::string line;
    while (std::getline(out, line)) {
      if (line.find(" = ") == std::string::npos) continue;
      EXPECT_NE(line.find("    # "), std::string::npos) << e.path().filename() << ": undocumented key: " << line;
    }
  }
}

TEST(Cli, PlotOverlaysResultsAndRefusesMixedUnits) {
  // Two hunting loci (V in ft/s, amplitude in ft) share a figure; a Duffing response (omega in
  // rad/s) does not share its x axis: the error names both.
  const fs::path base = fs::temp_directory_path() / ("dfcont_plot_cli_" + std::to_string(::getpid()));
  fs::remove_all(base);
  const std::string cases = std::string(DFCONT_SOURCE_DIR) + "/cases/";
  ASSERT_EQ(run("hunting " + cases + "wheelset_deadband.ini --quiet --out " + (base / "a").string()), 0);
  ASSERT_EQ(run("hunting " + cases + "vehicle_wheelset.ini --quiet --out " + (base / "b").string()), 0);
  ASSERT_EQ(run("forced " + cases + "duffing_hardening.ini --quiet --out " + (base / "d").string()), 0);
  ASSERT_EQ(run("plot " + (base / "a").string() + " " + (base / "b").string() + " --out " + (base / "p").string()), 0);
  std::ifstream svg(base / "p" / "plot.svg");
  std::stringstream ss;
  ss << svg.rdbuf();
  EXPECT_NE(ss.str().find("wheelset_deadband (a)"), std::string::npos);
  EXPECT_NE(ss.str().find("V (ft/s)"), std::string::npos);
  EXPECT_TRUE(fs::exists(base / "p" / "plot.json"));
  std::string err;
  EXPECT_EQ(run("plot " + (base / "a").string() + " " + (base / "d").string() + " --out " + (base / "q").string(), &err), 2);
  EXPECT_NE(err.find("x is omega (rad/s), but"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(base / "q")) << "a refused plot writes nothing";
  EXPECT_EQ(run("plot " + (base / "nosuch").string() + " --out " + (base / "r").string(), &err), 2);
  EXPECT_NE(err.find("summary.json: cannot open"), std::string::npos) << err;
  fs::remove_all(base);
}

TEST(Cli, HelpExamplesRun) {
  // The example in each command's --help runs as printed (cases/ paths from the source tree, in
  // a scratch working directory). shoot's and validate's (about a minute each) are left out: the
  // same commands on the same case run in the Shooting and Validation tests.
  const fs::path cwd = fs::temp_directory_path() / ("dfcont_examples_" + std::to_string(::getpid()));
  fs::remove_all(cwd);
  fs::create_directories(cwd);
  const std::string cases = std::string(DFCONT_SOURCE_DIR) + "/cases/";
  for (const char* c : {"hunting", "forced", "random", "simulate", "df", "keys", "plot"}) {
    std::stringstream out;
    auto* old = std::cout.rdbuf(out.rdbuf());
    const int rc = dfcont::cli::dispatch({c, "--help"});
    std::cout.rdbuf(old);
    ASSERT_EQ(rc, 0) << c;
    const std::string help = out.str();
    const auto at = help.find("Example: dfcont ");
    ASSERT_NE(at, std::string::npos) << c << " --help has no example";
    std::string example = help.substr(at + 16, help.find('\n', at) - at - 16);
    for (auto p = example.find("cases/"); p != std::string::npos; p = example.find("cases/", p + cases.size()))
      example.replace(p, 6, cases);
    if (std::string(c) == "plot") {  // the results it overlays
      for (const char* k : {"wheelset_deadband", "vehicle_wheelset"})
        ASSERT_EQ(std::system(("cd " + cwd.string() + " && " + DFCONT_CLI + " hunting " + cases + k + ".ini --quiet >/dev/null").c_str()), 0);
    }
    const std::string cmd = "cd " + cwd.string() + " && " + DFCONT_CLI + " " + example + " >/dev/null 2>&1";
    EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 0) << "dfcont " << example;
  }
  fs::remove_all(cwd);
}
