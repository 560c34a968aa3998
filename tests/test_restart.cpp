// Restarts from saved loci (--start): the same locus again from its own fold, and a branch in a
// second parameter whose fold lies on the fold curve the fold-augmented problem traces (a
// different method for the same point: a fold in the conicity at fixed V is a fold of the locus
// in V at that conicity, both being where the limit-cycle Jacobian is singular).
#include <nlohmann/json.hpp>

#include "dfcont/io/table.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace dfcont::test {
namespace {

std::string cases() { return std::string(DFCONT_SOURCE_DIR) + "/cases/"; }

nlohmann::json summary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in);
}

double result(const fs::path& dir, const std::string& name) {
  return summary(dir)["results"][name]["value"].get<double>();
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("dfcont_restart_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  return p;
}

void run_ok(const std::string& args) {
  std::string err;
  ASSERT_EQ(cli(args + " --quiet", &err), 0) << args << "\n" << err;
}

}  // namespace

TEST(Restart, FromTheFoldOfASavedLocusTheSameCriticalSpeed) {
  const fs::path a = scratch("a"), b = scratch("b");
  run_ok("hunting " + cases() + "wheelset_deadband.ini --out " + a.string());
  run_ok("hunting " + cases() + "wheelset_deadband.ini --start " + a.string() + ":fold --out " + b.string());
  // Table 2-1 case: the saved run's lowest fold, found again from a start on the fold itself.
  EXPECT_TRUE(near_rel(result(b, "nonlinear_critical_speed"), result(a, "nonlinear_critical_speed"), 1e-7));
  const auto br = summary(b)["branches"];
  ASSERT_EQ(br.size(), 1u);
  EXPECT_NE(br[0]["description"].get<std::string>().find("branch.csv row"), std::string::npos);
  fs::remove_all(a), fs::remove_all(b);
}

TEST(Restart, InASecondParameterItsFoldLiesOnTheFoldCurve) {
  const std::string c = cases() + "vehicle_wheelset.ini";
  const fs::path locus = scratch("locus"), in_f = scratch("lambda"), curve = scratch("curve");
  run_ok("hunting " + c + " --out " + locus.string());
  // A stable point above the fold: amplitude above the fold's, speed 5 % above it.
  const auto t = io::read_table((locus / "branch.csv").string(), {"label"});
  const double vf = result(locus, "nonlinear_critical_speed");
  const auto& V = t.column("V");
  const auto& A = t.column("amplitude");
  const auto& st = t.column("stable");
  std::size_t pick = V.size();
  for (std::size_t i = 0; i < V.size(); ++i)
    if (st[i] == 1.0 && t.text_column("label")[i].empty() && A[i] > 0.0 &&
        (pick == V.size() || std::fabs(V[i] - 1.05 * vf) < std::fabs(V[pick] - 1.05 * vf)))
      pick = i;
  ASSERT_LT(pick, V.size());
  const double vr = V[pick];
  run_ok("hunting " + c + " --parameter lambda --set hunting.p_min=0.001 --set hunting.p_max=1 --start " +
         locus.string() + ":" + std::to_string(pick) + " --out " + in_f.string());
  const auto s = summary(in_f);
  std::vector<double> folds;
  for (const auto& p : s["special_points"])
    if (p["kind"] == "fold") folds.push_back(p["values"]["lambda"].get<double>());
  ASSERT_FALSE(folds.empty()) << "no fold in lambda at V = " << vr;
  // The fold curve lambda -> V of the lowest fold; lambda where it passes V = vr, by linear
  // interpolation between its points (about 1e-3 apart in lambda: the tolerance below).
  run_ok("hunting " + c + " --two-parameter lambda --range 0.01,0.5 --out " + curve.string());
  const auto fc = io::read_table((curve / "folds.csv").string(), {"label"});
  const auto& F = fc.column("lambda");
  const auto& Vc = fc.column("V");
  double f_at = std::nan("");
  for (std::size_t i = 1; i < F.size(); ++i)
    if ((Vc[i - 1] - vr) * (Vc[i] - vr) <= 0.0 && Vc[i] != Vc[i - 1])
      f_at = F[i - 1] + (F[i] - F[i - 1]) * (vr - Vc[i - 1]) / (Vc[i] - Vc[i - 1]);
  ASSERT_TRUE(std::isfinite(f_at)) << "the fold curve does not reach V = " << vr;
  const double nearest = *std::min_element(folds.begin(), folds.end(),
                                           [&](double x, double y) { return std::fabs(x - f_at) < std::fabs(y - f_at); });
  EXPECT_TRUE(near_rel(nearest, f_at, 2e-3)) << "V = " << vr;
  fs::remove_all(locus), fs::remove_all(in_f), fs::remove_all(curve);
}

TEST(Restart, BadStartsAreErrorsNamingTheSpec) {
  const fs::path a = scratch("bad"), f = scratch("forced");
  run_ok("hunting " + cases() + "wheelset_deadband.ini --out " + a.string());
  run_ok("forced " + cases() + "duffing_hardening.ini --out " + f.string());
  const std::string h = "hunting " + cases() + "wheelset_deadband.ini --out " + scratch("x").string() + " --start ";
  const std::vector<std::pair<std::string, std::string>> bad = {
      {a.string(), "expected PATH:ROW"},
      {a.string() + ":100000", "no row 100000"},
      {a.string() + ":-1", "not a row number"},
      {a.string() + ":fold9", "fold 9 asked"},
      {f.string() + ":0", "a restart takes a row of a hunting locus"},
      {(a / "nowhere").string() + ":0", "cannot open"},
  };
  for (const auto& [spec, want] : bad) {
    std::string err;
    EXPECT_EQ(cli(h + spec, &err), 2) << spec;
    EXPECT_NE(err.find(want), std::string::npos) << spec << ": " << err;
  }
  fs::remove_all(a), fs::remove_all(f);
}

}  // namespace dfcont::test
