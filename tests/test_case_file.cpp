// Case files (Boost.Program_options INI) and --set overrides.
#include <filesystem>
#include <fstream>

#include "dfcont/io/case_file.hpp"
#include "test_util.hpp"

using dfcont::io::CaseConfig;
using dfcont::test::throws_with;

namespace {
std::string write_ini(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}
}  // namespace

TEST(CaseFile, ReadsOverridesAndRejectsUnknownKeys) {
  const auto f = write_ini("dfcont_case1.ini", "[model]\nV = 100 # ft/s\nname = wheelset\n[flange]\nK = 1e6\n[yaw]\nK = 5\n");
  {
    CaseConfig c(f, {"model.V=120", "name=ws"});
    EXPECT_EQ(c.num("model.V"), 120.0);
    EXPECT_EQ(c.text("model.name"), "ws");
    EXPECT_EQ(c.num("flange.K"), 1e6);
    EXPECT_EQ(c.num("yaw.K"), 5.0);
    EXPECT_EQ(c.num("model.speed_max", 300.0), 300.0);
    EXPECT_NO_THROW(c.finish());
  }
  {
    CaseConfig c(f, {});
    c.num("model.V");
    c.text("model.name");
    c.num("flange.K");
    EXPECT_TRUE(throws_with([&] { c.finish(); }, {f, "unknown key 'yaw.K'"}));
  }
  EXPECT_TRUE(throws_with([&] { CaseConfig c(f, {"K=3"}); }, {"--set K", "ambiguous", "flange.K", "yaw.K"}));
  {
    CaseConfig c(f, {"model.typo=3"});
    c.num("model.V"), c.text("model.name"), c.num("flange.K"), c.num("yaw.K");
    EXPECT_TRUE(throws_with([&] { c.finish(); }, {"unknown key 'model.typo'", "--set"}));
  }
  {
    CaseConfig c(f, {"bogus=3"});
    c.num("model.V"), c.text("model.name"), c.num("flange.K"), c.num("yaw.K");
    EXPECT_TRUE(throws_with([&] { c.finish(); }, {"--set bogus=3", "unknown key"}));
  }
  {
    CaseConfig c(f, {"model.V=nan"});
    EXPECT_TRUE(throws_with([&] { c.num("model.V"); }, {f, "model.V", "nan", "finite"}));
  }
  {
    CaseConfig c(f, {});
    EXPECT_TRUE(throws_with([&] { c.num("model.name"); }, {f, "model.name", "'wheelset'", "not a number"}));
    EXPECT_TRUE(throws_with([&] { c.num("model.missing"); }, {f, "missing key 'model.missing'"}));
  }
}

TEST(CaseFile, MalformedFiles) {
  const auto bad = write_ini("dfcont_case_bad.ini", "[model]\nthis line has no equals sign\n");
  EXPECT_TRUE(throws_with([&] { CaseConfig c(bad, {}); }, {bad}));
  const auto dup = write_ini("dfcont_case_dup.ini", "[model]\nV = 1\nV = 2\n");
  EXPECT_TRUE(throws_with([&] { CaseConfig c(dup, {}); }, {dup, "'model.V' is given twice"}));
  EXPECT_TRUE(throws_with([&] { CaseConfig c("/nonexistent/x.ini", {}); }, {"/nonexistent/x.ini", "cannot open"}));
  EXPECT_TRUE(throws_with([&] { CaseConfig c("", {"novalue"}); }, {"--set 'novalue'", "key=value"}));
  const auto lst = write_ini("dfcont_case_list.ini", "[run]\nspeeds = 1, 2.5,3\nbad = 1,,2\n");
  CaseConfig c(lst, {});
  EXPECT_EQ(c.list("run.speeds"), (std::vector<double>{1, 2.5, 3}));
  EXPECT_TRUE(throws_with([&] { c.list("run.bad"); }, {"run.bad", "not a finite number"}));
}

TEST(CaseFile, ChoicesAndNumberLists) {
  CaseConfig cfg("", {"a.mode=fast", "a.bad=slow", "a.xs=1, 2.5,3", "a.trail=1,2,", "a.hole=1,,2", "a.nan=1,nan"});
  EXPECT_EQ(cfg.choice("a.mode", {"fast", "exact"}), "fast");
  EXPECT_EQ(cfg.choice("a.none", {"fast", "exact"}, "exact"), "exact");
  EXPECT_TRUE(throws_with([&] { cfg.choice("a.bad", {"fast", "exact", "both"}); },
                          {"key 'a.bad' = 'slow'", "must be fast, exact or both"}));
  EXPECT_EQ(cfg.list("a.xs"), (std::vector<double>{1.0, 2.5, 3.0}));
  // A trailing or doubled comma is a missing number, not something to drop silently.
  EXPECT_TRUE(throws_with([&] { cfg.list("a.trail"); }, {"a.trail", "empty item"}));
  EXPECT_TRUE(throws_with([&] { cfg.list("a.hole"); }, {"a.hole", "item ''"}));
  EXPECT_TRUE(throws_with([&] { cfg.list("a.nan"); }, {"a.nan", "'nan'"}));
  EXPECT_TRUE(throws_with([] { dfcont::io::parse_number_list("0.03,x", "--y0"); }, {"--y0", "'x'"}));
}
