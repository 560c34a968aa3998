// dfcont plot DIR...: several result directories (hunting loci, forced responses, PSDs) on one
// figure, each in its own colour, read back from their summary.json and table.
#include <algorithm>
#include <boost/program_options.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/record_writer.hpp"
#include "dfcont/io/svg_plot.hpp"
#include "dfcont/io/table.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// One result directory as the plot needs it.
struct Source {
  std::string dir, label, x, y, x_label, y_label, x_unit, y_unit, title;
  bool log_x = false, log_y = false;
  io::Table table;
};

json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open (is the directory a dfcont result?)");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw Error(path + ": not valid JSON: " + e.what());
  }
}

std::string text(const json& j, const std::string& key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_string()) throw Error(where + ": key '" + key + "' missing or not text");
  return j[key].get<std::string>();
}

std::string unit_of(const json& summary, const std::string& column, const std::string& where) {
  if (summary.contains("columns") && summary["columns"].is_array())
    for (const auto& c : summary["columns"])
      if (c.is_object() && c.value("name", "") == column) return c.value("unit", "");
  throw Error(where + ": no column '" + column + "' in its \"columns\"");
}

Source read_source(const std::string& dir, const std::string& x, const std::string& y) {
  Source s;
  s.dir = dir;
  const std::string path = (fs::path(dir) / "summary.json").string();
  const json j = read_json(path);
  if (!j.is_object() || !j.contains("plot") || !j["plot"].is_object())
    throw Error(path + ": no \"plot\" description (branch records only: hunting, forced, random, shoot; "
                "or written by an older dfcont)");
  const json& p = j["plot"];
  s.x = x.empty() ? text(p, "x", path + " plot") : x;
  s.y = y.empty() ? text(p, "y", path + " plot") : y;
  s.x_label = x.empty() ? text(p, "x_label", path + " plot") : x;
  s.y_label = y.empty() ? text(p, "y_label", path + " plot") : y;
  s.title = p.value("title", "");
  s.log_x = p.value("log_x", false);
  s.log_y = p.value("log_y", false);
  s.x_unit = unit_of(j, s.x, path);
  s.y_unit = unit_of(j, s.y, path);
  s.label = j.value("model", "") + " (" + fs::path(dir).filename().string() + ")";
  s.table = io::read_table((fs::path(dir) / text(p, "table", path + " plot")).string(), {"label"});
  s.table.column(s.x), s.table.column(s.y);  // errors name the file and its columns
  return s;
}

// Draws one source: regular rows by branch and stability in its colour, special rows as markers.
void draw(io::SvgPlot& plot, const Source& s, const std::string& colour, bool& any_unstable) {
  const auto& xs = s.table.column(s.x);
  const auto& ys = s.table.column(s.y);
  const auto& labels = s.table.text_column("label");
  const bool has_branch = std::find(s.table.names.begin(), s.table.names.end(), "branch") != s.table.names.end();
  const bool has_stable = std::find(s.table.names.begin(), s.table.names.end(), "stable") != s.table.names.end();
  std::vector<io::CurvePoint> pts;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const int branch = has_branch ? static_cast<int>(s.table.column("branch")[i]) : 0;
    const bool stable = !has_stable || s.table.column("stable")[i] != 0.0;
    if (!labels[i].empty()) {
      if (labels[i] != "bound" && labels[i] != "stability_change")
        plot.mark({xs[i], ys[i], io::point_label(labels[i], s.x, xs[i], s.x_unit)});
      continue;
    }
    any_unstable = any_unstable || !stable;
    pts.push_back({branch, xs[i], ys[i], stable});
  }
  io::add_stability_runs(plot, pts, s.label, "", colour, colour);
}

}  // namespace

int run_plot(const std::vector<std::string>& args) {
  po::options_description opts("dfcont plot DIR... [options]");
  std::string out_dir = "out/plot", x, y, title;
  std::vector<std::string> dirs;
  opts.add_options()("help", "this text")("out", po::value(&out_dir), "output directory (default out/plot)")(
      "x", po::value(&x), "column for the x axis (default: each record's own)")(
      "y", po::value(&y), "column for the y axis (default: each record's own)")(
      "title", po::value(&title), "figure title (default: the first record's)")("quiet", "no progress on stderr");
  const po::variables_map vm = parse_args(args, opts, "dir", dirs);
  if (print_help(vm, opts, "Overlays the results in DIR... (each written by hunting, forced, random or shoot) on one\n"
                         "figure, a colour per directory (stable solid, unstable dashed). Their x and y must be\n"
                         "the same quantities in the same units. Writes DIR/plot.svg (PNG beside it with\n"
                         "rsvg-convert) and DIR/plot.json (the sources).\n"
                         "Example: dfcont plot out/hunting/wheelset_deadband out/hunting/vehicle_wheelset\n")) return 0;
  if (dirs.empty()) throw Error("no result directory given (see dfcont plot --help)");
  std::vector<Source> src;
  for (const auto& d : dirs) src.push_back(read_source(d, x, y));
  for (const auto& s : src) {
    if (s.x != src[0].x || s.x_unit != src[0].x_unit)
      throw Error(s.dir + ": x is " + io::axis_label(s.x, s.x_unit) + ", but " + src[0].dir + "'s is " +
                  io::axis_label(src[0].x, src[0].x_unit) + " (give --x to choose a common column)");
    if (s.y_unit != src[0].y_unit)
      throw Error(s.dir + ": y is " + io::axis_label(s.y, s.y_unit) + ", but " + src[0].dir + "'s is " +
                  io::axis_label(src[0].y, src[0].y_unit) + ": different units do not share an axis");
  }
  std::string command_line = "dfcont plot";
  for (const auto& a : args)
    if (a != "--quiet") command_line += " " + a;
  io::check_writable(out_dir);
  const auto claim = io::claim_output_dir(out_dir, command_line);
  if (title.empty()) {
    // The first record's title, or its kind ("Hunting locus") with every source's label.
    title = src[0].title;
    const bool same = std::all_of(src.begin(), src.end(), [&](const Source& s) { return s.title == src[0].title; });
    if (!same || src.size() > 1) {
      title = title.substr(0, title.find(':')) + ":";
      for (std::size_t i = 0; i < src.size(); ++i) title += (i ? ", " : " ") + src[i].label;
    }
  }
  io::SvgPlot plot(title, io::axis_label(src[0].x_label, src[0].x_unit),
                   io::axis_label(src[0].y_label, src[0].y_unit));
  plot.log_x(src[0].log_x).log_y(src[0].log_y);
  bool any_unstable = false;
  io::Json sources = io::Json::array();
  for (std::size_t i = 0; i < src.size(); ++i) {
    draw(plot, src[i], io::palette(i), any_unstable);
    sources.push(io::Json::object().set("dir", src[i].dir).set("label", src[i].label).set("x", src[i].x).set("y", src[i].y));
  }
  if (any_unstable) plot.add({{}, {}, "unstable (dashed)", "#555555", true});
  const io::Json j = io::Json::object()
                         .set("schema", "plot")
                         .set("x", src[0].x)
                         .set("x_unit", src[0].x_unit)
                         .set("y", src[0].y)
                         .set("y_unit", src[0].y_unit)
                         .set("sources", sources)
                         .set("command_line", command_line);
  io::write_set({{out_dir + "/plot.svg", plot.str()}, {out_dir + "/plot.json", j.dump()}});
  std::cout << "wrote " << out_dir << "/plot.svg and plot.json (" << src.size() << " results)\n";
  return 0;
}

}  // namespace dfcont::cli
