// Every plot the CLI draws for the shipped cases, checked for what a report needs (issue 16):
// axis labels with their units (never the case's unit list), tick and other labels inside the
// canvas, legends that cross no data path, y labels that fit their panel. The SVG is read back
// with its own small parser here, not with the plotting code.
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "dfcont/io/svg_plot.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace {

struct Text {
  std::string cls, content, anchor = "start";
  double x = 0, y = 0, size = 12;
  bool rotated = false;
};
struct Rect {
  double x, y, w, h;
};
struct Svg {
  double width = 0, height = 0;
  std::vector<Text> texts;
  std::vector<Rect> legends, frames;
  std::vector<std::vector<std::pair<double, double>>> paths;
};

double attr(const std::string& tag, const std::string& name, double fallback = 0) {
  std::smatch m;
  if (std::regex_search(tag, m, std::regex("\\s" + name + "=\"([-0-9.e]+)\""))) return std::stod(m[1]);
  return fallback;
}

Svg parse(const std::string& s) {
  Svg svg;
  std::smatch m;
  EXPECT_TRUE(std::regex_search(s, m, std::regex("<svg [^>]*width=\"([0-9.]+)\" height=\"([0-9.]+)\"")));
  svg.width = std::stod(m[1]), svg.height = std::stod(m[2]);
  const std::regex text("<text class=\"([a-z-]+)\"([^>]*)>(.*?)</text>");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), text); it != std::sregex_iterator(); ++it) {
    Text t;
    t.cls = (*it)[1];
    const std::string tag = (*it)[2];
    t.content = std::regex_replace(std::string((*it)[3]), std::regex("<[^>]+>"), "");  // tspans: their text
    t.x = attr(tag, "x"), t.y = attr(tag, "y"), t.size = attr(tag, "font-size", 12);
    std::smatch a;
    if (std::regex_search(tag, a, std::regex("text-anchor=\"([a-z]+)\""))) t.anchor = a[1];
    if (std::regex_search(tag, a, std::regex("translate\\(([-0-9.]+),([-0-9.]+)\\) rotate"))) {
      t.x = std::stod(a[1]), t.y = std::stod(a[2]), t.rotated = true;
    }
    svg.texts.push_back(t);
  }
  const std::regex rect("<rect class=\"(legend|frame)\"([^>]*)>");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), rect); it != std::sregex_iterator(); ++it) {
    const std::string tag = (*it)[2];
    const Rect r{attr(tag, "x"), attr(tag, "y"), attr(tag, "width"), attr(tag, "height")};
    ((*it)[1] == "legend" ? svg.legends : svg.frames).push_back(r);
  }
  // Paths by hand: libstdc++'s recursive regex overflows the stack on a long path.
  const std::string open = "<path class=\"data\" d=\"";
  for (std::size_t at = s.find(open); at != std::string::npos; at = s.find(open, at + 1)) {
    const std::size_t b = at + open.size(), e = s.find('"', b);
    std::istringstream d(s.substr(b, e - b));
    std::vector<std::pair<double, double>> pts;
    std::string tok;
    while (d >> tok) {
      const std::size_t start = tok.find_first_of("-0123456789.", tok[0] == 'M' || tok[0] == 'L' || tok[0] == 'l' ? 1 : 0);
      const std::size_t comma = tok.find(',');
      if (tok[0] == 'l' || start == std::string::npos || comma == std::string::npos) continue;  // relative moves: one point
      pts.push_back({std::stod(tok.substr(start, comma - start)), std::stod(tok.substr(comma + 1))});
    }
    svg.paths.push_back(pts);
  }
  return svg;
}

// Width of a text in DejaVu Sans: about 0.6 of the font size per character (an estimate).
double width(const Text& t) { return 0.6 * t.size * static_cast<double>(t.content.size()); }

// Does the segment a-b pass through the rectangle? Sampled every half pixel.
bool crosses(const Rect& r, std::pair<double, double> a, std::pair<double, double> b) {
  const double len = std::hypot(b.first - a.first, b.second - a.second);
  const int n = std::max(1, static_cast<int>(2.0 * len));
  for (int i = 0; i <= n; ++i) {
    const double x = a.first + (b.first - a.first) * i / n, y = a.second + (b.second - a.second) * i / n;
    if (x > r.x && x < r.x + r.w && y > r.y && y < r.y + r.h) return true;
  }
  return false;
}

// The structural checks every plot must pass; `with_units`: every axis label names a unit.
void check_plot(const fs::path& file, bool with_units) {
  std::ifstream in(file);
  ASSERT_TRUE(in) << file;
  std::stringstream ss;
  ss << in.rdbuf();
  const Svg svg = parse(ss.str());
  const std::string where = file.string();
  ASSERT_FALSE(svg.frames.empty()) << where;
  int titles = 0, axis_labels = 0;
  for (const Text& t : svg.texts) {
    if (t.cls == "title") ++titles;
    if (t.cls == "axis-label") {
      ++axis_labels;
      EXPECT_FALSE(t.content.empty()) << where;
      EXPECT_EQ(t.content.find("lb, slug"), std::string::npos) << where << ": a unit list as a label: " << t.content;
      if (with_units) {
        EXPECT_TRUE(std::regex_search(t.content, std::regex("\\(.+\\)$"))) << where << ": " << t.content;
      }
    }
    if (t.rotated) {  // a y label fits beside its panel
      EXPECT_LE(width(t), svg.frames.front().h + 20) << where << ": " << t.content;
      continue;
    }
    const double w = width(t);
    const double x0 = t.anchor == "end" ? t.x - w : t.anchor == "middle" ? t.x - w / 2 : t.x;
    EXPECT_GE(x0, -1.0) << where << ": " << t.cls << " '" << t.content << "' starts left of the canvas";
    EXPECT_LE(x0 + w, svg.width + 1.0) << where << ": " << t.cls << " '" << t.content << "' ends right of the canvas";
    EXPECT_GE(t.y - t.size, -1.0) << where << ": " << t.cls << " '" << t.content << "' above the canvas";
    EXPECT_LE(t.y, svg.height + 1.0) << where << ": " << t.cls << " '" << t.content << "' below the canvas";
  }
  // Special-point labels never overprint one another (a crowded plot drops labels instead).
  std::vector<const Text*> labels;
  for (const Text& t : svg.texts)
    if (t.cls == "marker-label") labels.push_back(&t);
  for (std::size_t i = 0; i < labels.size(); ++i)
    for (std::size_t j = i + 1; j < labels.size(); ++j) {
      const Text &a = *labels[i], &b = *labels[j];
      const bool apart = a.x + width(a) <= b.x || b.x + width(b) <= a.x || a.y <= b.y - b.size || b.y <= a.y - a.size;
      EXPECT_TRUE(apart) << where << ": '" << a.content << "' overprints '" << b.content << "'";
    }
  EXPECT_EQ(titles, 1) << where;
  EXPECT_EQ(axis_labels, static_cast<int>(svg.frames.size()) + 1) << where << ": an x label and a y label per panel";
  for (const Rect& r : svg.legends) {
    EXPECT_GE(r.x, 0.0) << where;
    EXPECT_LE(r.x + r.w, svg.width) << where;
    for (const auto& p : svg.paths)
      for (std::size_t i = 1; i < p.size(); ++i)
        ASSERT_FALSE(crosses(r, p[i - 1], p[i])) << where << ": the legend at (" << r.x << ", " << r.y << ") covers data";
  }
}

struct PlotRun {
  std::string name, args;
  bool with_units;
};

std::string cases_dir() { return std::string(DFCONT_SOURCE_DIR) + "/cases"; }

bool dimensionless(const fs::path& c) {
  std::ifstream in(c);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str().find("units = dimensionless") != std::string::npos || ss.str().find("type = rayleigh") != std::string::npos;
}

// Every analysis section of every shipped case, run as a user would (random response with
// integrals to 1e-6 instead of 1e-12: the plots' structure does not depend on the last digits,
// and the freight cars' 9-DOF fixed points take seconds instead of minutes).
std::vector<PlotRun> shipped_runs() {
  std::vector<PlotRun> runs;
  std::vector<fs::path> cases;
  for (const auto& e : fs::directory_iterator(cases_dir()))
    if (e.path().extension() == ".ini") cases.push_back(e.path());
  std::sort(cases.begin(), cases.end());
  for (const auto& c : cases) {
    std::ifstream in(c);
    std::stringstream ss;
    ss << in.rdbuf();
    for (const char* a : {"hunting", "forced", "random"})
      if (ss.str().find(std::string("\n[") + a + "]") != std::string::npos)
        runs.push_back({std::string(a) + "_" + c.stem().string(),
                        std::string(a) + " " + c.string() + (std::string(a) == "random" ? " --set random.rel_tol=1e-6" : ""),
                        !dimensionless(c)});
  }
  runs.push_back({"simulate_freight_car_loaded", "simulate " + cases_dir() + "/freight_car_loaded.ini", true});
  runs.push_back({"simulate_wheelset_deadband", "simulate " + cases_dir() + "/wheelset_deadband.ini", true});
  runs.push_back({"df_deadband", "df deadband --set K=3 --set delta=1", false});
  return runs;
}

void PrintTo(const PlotRun& r, std::ostream* os) { *os << r.name; }

class Plots : public ::testing::TestWithParam<PlotRun> {};

TEST_P(Plots, AreFitForAReport) {
  const PlotRun& r = GetParam();
  const fs::path out = fs::temp_directory_path() / ("dfcont_plots_" + std::to_string(::getpid()) + "_" + r.name);
  fs::remove_all(out);
  std::string err;
  // Exit 1 (a locus without a critical speed, cut off at A_max) still writes its plots.
  const int rc = dfcont::test::cli(r.args + " --quiet --out " + out.string(), &err);
  ASSERT_TRUE(rc == 0 || rc == 1) << rc << " " << r.args << "\n" << err;
  int svgs = 0;
  for (const auto& e : fs::directory_iterator(out))
    if (e.path().extension() == ".svg") {
      ++svgs;
      check_plot(e.path(), r.with_units);
    }
  EXPECT_EQ(svgs, 1) << r.args;
  if (r.name.rfind("simulate", 0) != 0 && r.name.rfind("df_", 0) != 0) EXPECT_GE(dfcont::test::expect_outputs_match_schemas(out), 1);
  fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(Shipped, Plots, ::testing::ValuesIn(shipped_runs()),
                         [](const ::testing::TestParamInfo<PlotRun>& i) { return i.param.name; });

// The parser above, on plots made here: a legend with room in a corner stays inside; one with
// data in every corner goes outside the frame; both cross no data.
TEST(PlotLayout, LegendsAvoidData) {
  namespace io = dfcont::io;
  const fs::path dir = fs::temp_directory_path() / ("dfcont_plot_layout_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  io::Series line{{0, 1, 2, 3}, {0, 1, 2, 3}, "rising"};
  io::SvgPlot free_corner("t", "x (s)", "y (m)");
  free_corner.add(line);
  std::ofstream(dir / "a.svg") << free_corner.str();
  io::SvgPlot crowded("t", "x (s)", "y (m)");  // level lines every 0.25 m: no gap as tall as the legend
  for (int k = 0; k <= 12; ++k) crowded.add({{0, 3}, {0.25 * k, 0.25 * k}, "level " + std::to_string(k)});
  std::ofstream(dir / "b.svg") << crowded.str();
  for (const char* f : {"a.svg", "b.svg"}) check_plot(dir / f, true);
  std::ifstream a(dir / "a.svg"), b(dir / "b.svg");
  std::stringstream sa, sb;
  sa << a.rdbuf(), sb << b.rdbuf();
  const Svg A = parse(sa.str()), B = parse(sb.str());
  ASSERT_EQ(A.legends.size(), 1u);
  ASSERT_EQ(B.legends.size(), 1u);
  const Rect& fa = A.frames.front();
  EXPECT_LT(A.legends[0].x + A.legends[0].w, fa.x + fa.w) << "room in a corner: the legend stays inside the frame";
  const Rect& fb = B.frames.front();
  EXPECT_GT(B.legends[0].x, fb.x + fb.w) << "no corner free: the legend goes to the right of the frame";
  EXPECT_GT(B.width, A.width) << "and the canvas widens for it";
  fs::remove_all(dir);
}

// Logarithmic axes label their decades as powers of ten.
TEST(PlotLayout, LogAxesHaveDecadeTicks) {
  EXPECT_EQ(dfcont::io::decade_ticks(-15.2, -1.8), (std::vector<double>{-14, -12, -10, -8, -6, -4, -2}));
  EXPECT_EQ(dfcont::io::decade_ticks(-0.3, 2.0), (std::vector<double>{0, 1, 2}));
  // Less than two decades: 1, 2 and 5 times the powers of ten (log10 2 = 0.30103).
  const auto t = dfcont::io::decade_ticks(-0.2, 0.9);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_NEAR(t[1], 0.30103, 1e-5);
}

}  // namespace
