#include "dfcont/analysis/study.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include "dfcont/analysis/case.hpp"
#include "dfcont/analysis/forced.hpp"
#include "dfcont/analysis/hunting.hpp"
#include "dfcont/analysis/random.hpp"
#include "dfcont/analysis/shooting.hpp"
#include "dfcont/elements/catalog.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/progress.hpp"
#include "dfcont/io/provenance.hpp"
#include "dfcont/io/record_writer.hpp"
#include "dfcont/io/svg_plot.hpp"
#include "dfcont/io/table.hpp"
#include "dfcont/io/text.hpp"
#include "dfcont/models/expressions.hpp"

namespace dfcont::analysis {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  for (std::size_t a = 0, b; a <= text.size(); a = b + 1) {
    b = std::min(text.find(',', a), text.size());
    out.push_back(io::trim(text.substr(a, b - a)));
  }
  return out;
}

bool as_number(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == '\0' && std::isfinite(v);
}

std::string number_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

Study read_study(io::CaseConfig& cfg) {
  Study s;
  s.path = cfg.path();
  s.base = elements::resolve_data_path(cfg.text("study.base"), cfg.dir());
  if (!fs::exists(s.base)) throw Error(cfg.where() + ": key 'study.base' = '" + cfg.text("study.base") + "': no such case file");
  s.analysis = cfg.choice("study.analysis", {"hunting", "forced", "random", "shoot"});
  s.zip = cfg.choice("study.combine", {"product", "zip"}, std::string("product")) == "zip";
  s.threads = cfg.integer("study.threads", 0);
  cfg.require(s.threads >= 0 && s.threads <= 256, "study.threads", s.threads, "must be in 0..256 (0: every core)");
  const std::string lookup = cfg.text("study.lookup", "");
  if (!lookup.empty()) s.lookup = elements::resolve_data_path(lookup, cfg.dir());
  for (const auto& c : split_list(cfg.text("study.lookup_text", "")))
    if (!c.empty()) s.lookup_text.push_back(c);
  for (auto& [name, values] : cfg.take_section_in_order("grid")) {
    StudyAxis a{name, split_list(values)};
    for (const auto& v : a.values)
      if (v.empty()) throw Error(cfg.where() + ": key 'grid." + name + "' = '" + values + "': an empty value");
    s.grid.push_back(std::move(a));
  }
  if (s.grid.empty()) throw Error(cfg.where() + ": a study needs a [grid] with at least one name = values");
  if (s.zip)
    for (const auto& a : s.grid)
      if (a.values.size() != s.grid.front().values.size())
        throw Error(cfg.where() + ": combine = zip needs lists of one length ('" + s.grid.front().name + "' has " +
                    std::to_string(s.grid.front().values.size()) + ", '" + a.name + "' " + std::to_string(a.values.size()) + ")");
  s.derived = cfg.take_section_in_order("derived");
  s.sets = cfg.take_section_in_order("set");
  if (s.sets.empty()) throw Error(cfg.where() + ": a study needs a [set] section: the base-case keys each point sets");
  for (const auto& c : split_list(cfg.text("plot.curves", ""))) {
    if (c.empty()) continue;
    if (std::none_of(s.grid.begin(), s.grid.end(), [&](const StudyAxis& a) { return a.name == c; }))
      throw Error(cfg.where() + ": key 'plot.curves': '" + c + "' is not a grid name");
    s.curves.push_back(c);
  }
  return s;
}

namespace {

// The lookup row whose key columns (the grid names it has) equal the point's values.
void look_up(const io::Table& t, StudyPoint& p, const std::string& where) {
  std::vector<std::size_t> keys;
  for (std::size_t k = 0; k < t.names.size(); ++k)
    if (std::any_of(p.values.begin(), p.values.end(), [&](const auto& v) { return v.first == t.names[k]; })) keys.push_back(k);
  if (keys.empty()) throw Error(where + ": the lookup table " + t.source + " has no column named after a grid name");
  const std::size_t rows = t.text[keys[0]].size();
  int found = -1;
  for (std::size_t i = 0; i < rows; ++i) {
    bool all = true;
    for (std::size_t k : keys) {
      const std::string& want = std::find_if(p.values.begin(), p.values.end(), [&](const auto& v) { return v.first == t.names[k]; })->second;
      // The key columns are read as text: equal as numbers when both are, else as words.
      double a = 0.0, b = 0.0;
      const std::string& cell = t.text[k][i];
      all = all && (as_number(want, a) && as_number(cell, b) ? std::fabs(a - b) <= 1e-9 * std::max(1.0, std::fabs(a))
                                                             : cell == want);
    }
    if (!all) continue;
    if (found >= 0) throw Error(where + ": " + t.source + " has two rows for point " + p.label);
    found = static_cast<int>(i);
  }
  if (found < 0) throw Error(where + ": " + t.source + " has no row for point " + p.label);
  for (std::size_t k = 0; k < t.names.size(); ++k)
    if (std::find(keys.begin(), keys.end(), k) == keys.end() && !(t.columns[k].empty() && t.text[k].empty()))
      p.values.emplace_back(t.names[k], t.columns[k].empty() ? t.text[k][static_cast<std::size_t>(found)]
                                                             : number_text(t.columns[k][static_cast<std::size_t>(found)]));
}

// [derived] name = expression of the numeric names before it, by muParser.
void derive(const Study& s, StudyPoint& p) {
  models::SymbolTable table;
  for (const auto& [n, v] : p.values) {
    double x = 0.0;
    if (as_number(v, x)) table.declare(n, "value", s.path), table.slot(n) = x;
  }
  for (const auto& [n, text] : s.derived) {
    const std::string where = s.path + ": [derived] " + n + " (point " + p.label + ")";
    const models::Expression e(table, text, where);
    const double v = e.value();
    table.declare(n, "derived", where);
    table.slot(n) = v;
    p.values.emplace_back(n, number_text(v));
  }
}

// A [set] template with every {name} replaced by the point's value.
std::string fill(const std::string& key, const std::string& text, const StudyPoint& p, const std::string& path) {
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    if (text[i] != '{') { out += text[i++]; continue; }
    const std::size_t close = text.find('}', i);
    if (close == std::string::npos) throw Error(path + ": [set] " + key + " = '" + text + "': an unclosed '{'");
    const std::string name = text.substr(i + 1, close - i - 1);
    const auto it = std::find_if(p.values.begin(), p.values.end(), [&](const auto& v) { return v.first == name; });
    if (it == p.values.end()) {
      std::string known;
      for (const auto& v : p.values) known += (known.empty() ? "" : ", ") + v.first;
      throw Error(path + ": [set] " + key + " = '" + text + "': no value named '" + name + "' (names: " + known + ")");
    }
    out += it->second;
    i = close + 1;
  }
  return out;
}

}  // namespace

std::vector<StudyPoint> study_points(const Study& s) {
  constexpr std::size_t kMaxPoints = 100000;
  std::size_t n = s.zip ? s.grid.front().values.size() : 1;
  // The product checked factor by factor: it overflowed before the cap (a 6.3e20-point grid ran 4).
  if (!s.zip) {
    double product = 1.0;
    for (const auto& a : s.grid) product *= static_cast<double>(a.values.size());
    if (product > static_cast<double>(kMaxPoints))
      throw Error(s.path + ": the grid has " + fmt(product) + " points (at most " + std::to_string(kMaxPoints) + ")");
    for (const auto& a : s.grid) n *= a.values.size();
  }
  if (n > kMaxPoints) throw Error(s.path + ": the grid has " + std::to_string(n) + " points (at most 100000)");
  std::optional<io::Table> lookup;
  if (!s.lookup.empty()) lookup = io::read_table(s.lookup, [&] {
      std::vector<std::string> text = s.lookup_text;
      for (const auto& a : s.grid) text.push_back(a.name);
      return text;
    }());
  std::vector<StudyPoint> out;
  for (std::size_t i = 0; i < n; ++i) {
    StudyPoint p;
    p.id = static_cast<int>(i);
    std::size_t rest = i;
    for (std::size_t k = s.grid.size(); k-- > 0;) {  // the first axis varies slowest
      const auto& a = s.grid[k];
      const std::size_t j = s.zip ? i : rest % a.values.size();
      if (!s.zip) rest /= a.values.size();
      p.values.insert(p.values.begin(), {a.name, a.values[j]});
    }
    for (const auto& [name, v] : p.values) p.label += (p.label.empty() ? "" : " ") + name + "=" + v;
    if (lookup) look_up(*lookup, p, s.path);
    derive(s, p);
    for (const auto& [key, text] : s.sets) p.sets.push_back(key + "=" + fill(key, text, p, s.path));
    out.push_back(std::move(p));
  }
  return out;
}

core::BranchRecord point_record(const std::string& analysis, const std::string& base, const std::vector<std::string>& sets,
                                std::vector<std::string>* files) {
  core::BranchRecord r;
  if (analysis == "hunting") {
    HuntingCase hc = load_hunting_case(base, sets);
    hc.options.quiet = true;
    r = trace_hunting(hc.model, hc.options);
    if (files) *files = hc.model.data_files;
  } else if (analysis == "forced") {
    ForcedCase fc = load_forced_case(base, sets);
    fc.options.quiet = true;
    r = trace_forced(fc.model, fc.options);
    if (files) *files = fc.model.data_files;
  } else {
    Case c = load_case(base, sets);
    if (files) *files = c.model.data_files;
    if (analysis == "random") {
      require_section(c, base, "random");
      c.random->quiet = true;
      r = random_record(c.model, *c.random, random_response(c.model, *c.random));
    } else if (analysis == "shoot") {
      ShootOptions so;
      so.quiet = true;
      if (c.hunting) {
        c.hunting->quiet = true;
        c.hunting->harmonics.reset();
        r = shoot_hunting(c.model, *c.hunting, trace_hunting(c.model, *c.hunting), so);
      } else {
        require_section(c, base, "forced");
        c.forced->quiet = true;
        c.forced->harmonics.reset();
        r = shoot_forced(c.model, *c.forced, trace_forced(c.model, *c.forced), so);
      }
    } else {
      throw Error("study analysis '" + analysis + "' must be hunting, forced, random or shoot");
    }
  }
  return r;
}

io::Json outcome_json(const PointOutcome& o) {
  io::Json res = io::Json::object();
  for (const auto& r : o.results) {
    io::Json v = io::Json::object();
    v.set("value", r.value ? io::Json(*r.value) : io::Json(nullptr));
    if (!r.unit.empty()) v.set("unit", r.unit);
    if (!r.note.empty()) v.set("note", r.note);
    res.set(r.name, v);
  }
  return io::Json::object().set("id", o.id).set("status", o.status).set("reason", o.reason).set("dir", o.dir).set(
      "seconds", o.seconds).set("results", res);
}

PointOutcome outcome_from_json(const io::Json::Native& j) {
  PointOutcome o;
  o.id = j.at("id").get<int>();
  o.status = j.at("status").get<std::string>();
  o.reason = j.at("reason").get<std::string>();
  o.dir = j.at("dir").get<std::string>();
  o.seconds = j.value("seconds", 0.0);
  for (const auto& [name, v] : j.at("results").items()) {
    core::Scalar s{name, std::nullopt, v.value("unit", ""), v.value("note", "")};
    if (v.contains("value") && v.at("value").is_number()) s.value = v.at("value").get<double>();
    o.results.push_back(s);
  }
  return o;
}

namespace {

std::string point_dir(int id) {
  char b[32];
  std::snprintf(b, sizeof b, "points/%03d", id);
  return b;
}

// What a point computes, and nothing of how the study was started (threads, --quiet): its
// directory's stamp, so that a rerun started otherwise still reuses it.
std::string point_stamp(const Study& s, const StudyPoint& p) {
  std::string c = "dfcont study point " + std::to_string(p.id) + ": " + s.analysis + " " + s.base;
  for (const auto& x : p.sets) c += " --set " + x;
  return c;
}

// A point's stamp or summary (empty when missing), through the readers' one bounded file read.
std::string read_file(const fs::path& p) { return io::read_file(p.string(), io::kMaxTableBytes, p.string()).value_or(""); }

// A point whose directory was stamped by this very point and holds a summary with what the
// study reads of it (results, branches, the plot spec and its table): reused. (A summary
// without a plot key, edited or from an older release, was an internal error at the plots.)
bool complete(const fs::path& dir, const std::string& command) {
  if (!fs::exists(dir / ".dfcont-run") || !fs::exists(dir / "summary.json")) return false;
  std::string stamp = read_file(dir / ".dfcont-run");
  while (!stamp.empty() && (stamp.back() == '\n' || stamp.back() == '\r')) stamp.pop_back();
  if (stamp != command) return false;
  const auto j = io::Json::Native::parse(read_file(dir / "summary.json"), nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("results") || !j.contains("branches") || !j.contains("plot"))
    return false;
  const auto& plot = j.at("plot");
  for (const char* k : {"x", "y", "x_label", "y_label", "table"})
    if (!plot.contains(k) || !plot.at(k).is_string()) return false;
  return fs::exists(dir / plot.at("table").get<std::string>());
}

std::string stop_reasons(const core::BranchRecord& r) {
  std::string out;
  for (const auto& b : r.branches) out += (out.empty() ? "" : "; ") + b.stop_reason;
  return out;
}

PointOutcome run_point(const Study& s, const StudyPoint& p, const std::string& out, const StudyRunOptions& o) {
  PointOutcome res;
  res.id = p.id;
  res.dir = point_dir(p.id);
  const fs::path dir = fs::path(out) / res.dir;
  const std::string command = point_stamp(s, p);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    if (complete(dir, command)) {
      const auto j = io::Json::Native::parse(read_file(dir / "summary.json"));
      PointOutcome again = outcome_from_json(io::Json::Native{{"id", p.id}, {"status", "reused"}, {"reason", ""},
                                                              {"dir", res.dir}, {"results", j.at("results")}});
      std::string reasons;
      for (const auto& b : j.at("branches")) reasons += (reasons.empty() ? "" : "; ") + b.value("stop_reason", std::string());
      again.reason = reasons;
      return again;
    }
    std::vector<std::string> files;
    const core::BranchRecord r = point_record(s.analysis, s.base, p.sets, &files);
    // The study owns its points' directories: one an edited study computed differently, or one
    // left incomplete, is replaced (its stamp refused it before, and the point failed, exit 0).
    std::error_code ec;
    if (fs::exists(dir, ec)) fs::remove_all(dir, ec);
    const auto claim = io::claim_output_dir(dir.string(), command);
    const std::string line = o.command_line + " (point " + std::to_string(p.id) + ")";
    io::write_record(r, dir.string(),
                     io::Json::object().set("provenance", io::provenance({line, s.base, std::nullopt, p.sets}, files)));
    res.status = r.points().empty() ? "empty" : "ok";  // empty: the analysis found nothing (no limit cycle)
    res.reason = stop_reasons(r);
    res.results = r.results;
  } catch (const std::exception& e) {
    res.status = "failed";
    res.reason = e.what();
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace

std::vector<PointOutcome> run_study_points(const Study& s, const std::vector<StudyPoint>& points, const std::string& out,
                                           const StudyRunOptions& o) {
  std::vector<std::size_t> owned;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!o.mine || o.mine(points[i].id)) owned.push_back(i);
  int threads = o.threads > 0 ? o.threads : s.threads > 0 ? s.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(1, std::min<int>(threads, static_cast<int>(owned.size())));
  std::vector<PointOutcome> res(owned.size());
  std::atomic<std::size_t> next{0};
  std::mutex progress;
  std::size_t done = 0;
  const auto sink = io::ProgressSink::current();  // the caller's, for the pool's threads too
  auto work = [&] {
    const io::ProgressSink inherited(sink);
    for (std::size_t k; (k = next++) < owned.size();) {
      const StudyPoint& p = points[owned[k]];
      res[k] = run_point(s, p, out, o);
      if (o.quiet) continue;
      std::lock_guard<std::mutex> lock(progress);
      char t[32];
      std::snprintf(t, sizeof t, "%.2f s", res[k].seconds);
      std::cerr << "study: [" << ++done << "/" << owned.size() << "] point " << p.id << " " << res[k].status << " (" << t
                << "): " << p.label << (res[k].status == "failed" ? ": " + res[k].reason : "") << "\n";
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  return res;
}

namespace {

std::string csv_cell(std::string s) {
  std::replace(s.begin(), s.end(), ',', ';');
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

// One figure per combination of the other grid names, one curve per value of `curve`, each
// point's record drawn as its own plot spec says (x, y from its summary.json).
std::vector<std::pair<std::string, std::string>> family_plots(const Study& s, const std::vector<StudyPoint>& points,
                                                              const std::vector<PointOutcome>& outcomes,
                                                              const std::string& out, const std::string& curve) {
  std::map<std::string, std::vector<std::size_t>> figures;  // the other names' values -> points
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::string key;
    for (const auto& nv : points[i].values)
      if (nv.first != curve && std::any_of(s.grid.begin(), s.grid.end(), [&](const StudyAxis& a) { return a.name == nv.first; }))
        key += (key.empty() ? "" : " ") + nv.first + "=" + nv.second;
    figures[key].push_back(i);
  }
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& [key, members] : figures) {
    std::unique_ptr<io::SvgPlot> plot;
    std::size_t colour = 0;
    for (std::size_t i : members) {
      const PointOutcome& o = outcomes[i];
      if (o.status == "failed") continue;
      const fs::path dir = fs::path(out) / o.dir;
      const auto j = io::Json::Native::parse(read_file(dir / "summary.json"));
      const auto& spec = j.at("plot");
      const std::string x = spec.at("x").get<std::string>(), y = spec.at("y").get<std::string>();
      if (!plot)
        plot = std::make_unique<io::SvgPlot>(s.analysis + ": " + (key.empty() ? "all points" : key) + ", by " + curve,
                                             spec.at("x_label").get<std::string>(), spec.at("y_label").get<std::string>());
      const io::Table t = io::read_table((dir / spec.at("table").get<std::string>()).string(), {"label"});
      const auto value = std::find_if(points[i].values.begin(), points[i].values.end(), [&](const auto& v) { return v.first == curve; });
      const auto& br = t.column("branch");
      for (std::size_t a = 0; a < br.size();) {  // one series per branch, the point's colour
        io::Series ser;
        ser.color = io::palette(colour);
        ser.label = a == 0 ? curve + " = " + value->second : "";
        std::size_t b = a;
        for (; b < br.size() && br[b] == br[a]; ++b) ser.x.push_back(t.column(x)[b]), ser.y.push_back(t.column(y)[b]);
        plot->add(ser);
        a = b;
      }
      ++colour;
    }
    if (!plot) continue;
    std::string name = "plots/by_" + curve + (key.empty() ? "" : "__" + key);
    std::replace(name.begin(), name.end(), ' ', '_');
    files.push_back({out + "/" + name + ".svg", plot->str()});
  }
  return files;
}

}  // namespace

void write_study(const Study& s, const std::vector<StudyPoint>& points, const std::vector<PointOutcome>& outcomes,
                 const std::string& out, const io::Json& provenance) {
  // Result columns: every numeric result any point has, in first-seen order.
  std::vector<std::string> names, units;
  for (const auto& o : outcomes)
    for (const auto& r : o.results)
      if (std::find(names.begin(), names.end(), r.name) == names.end()) names.push_back(r.name), units.push_back(r.unit);
  std::vector<std::string> head = {"point", "status"};
  for (const auto& a : s.grid) head.push_back(a.name);
  head.insert(head.end(), {"dir", "reason", "seconds"});
  head.insert(head.end(), names.begin(), names.end());
  std::string unit_line = "units:";
  for (std::size_t k = 0; k < names.size(); ++k)
    if (!units[k].empty()) unit_line += " " + names[k] + " [" + units[k] + "]";
  io::Csv csv(head, {"dfcont study " + s.path + ": " + s.analysis + " of " + s.base, unit_line + " seconds [s]"});
  io::Json pts = io::Json::array();
  int ok = 0, empty = 0, failed = 0, reused = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const StudyPoint& p = points[i];
    const PointOutcome& o = outcomes[i];
    ok += o.status == "ok", empty += o.status == "empty", failed += o.status == "failed", reused += o.status == "reused";
    std::vector<std::string> text = {std::to_string(p.id), o.status};
    for (std::size_t k = 0; k < s.grid.size(); ++k) text.push_back(csv_cell(p.values[k].second));
    text.insert(text.end(), {o.dir, csv_cell(o.reason)});
    std::vector<double> v = {o.seconds};
    for (const auto& n : names) {
      const auto it = std::find_if(o.results.begin(), o.results.end(), [&](const core::Scalar& r) { return r.name == n; });
      v.push_back(it != o.results.end() && it->value ? *it->value : std::nan(""));
    }
    csv.row(text, v);
    io::Json vals = io::Json::object(), sets = io::Json::array();
    for (const auto& [n, x] : p.values) vals.set(n, x);
    for (const auto& x : p.sets) sets.push(x);
    io::Json j = outcome_json(o);
    j.set("values", vals).set("sets", sets);
    pts.push(j);
  }
  io::Json grid = io::Json::object();
  for (const auto& a : s.grid) {
    io::Json v = io::Json::array();
    for (const auto& x : a.values) v.push(x);
    grid.set(a.name, v);
  }
  io::Json j = io::Json::object();
  j.set("schema", "study").set("study", s.path).set("base", s.base).set("analysis", s.analysis).set(
      "combine", s.zip ? "zip" : "product");
  j.set("grid", grid).set("counts", io::Json::object().set("points", points.size()).set("ok", ok).set("empty", empty).set("reused", reused).set(
                                       "failed", failed));
  j.set("points", pts).set("provenance", provenance);
  std::vector<std::pair<std::string, std::string>> files = {{out + "/study.csv", csv.str()}, {out + "/study.json", j.dump()}};
  for (const auto& c : s.curves) {
    auto f = family_plots(s, points, outcomes, out, c);
    files.insert(files.end(), f.begin(), f.end());
  }
  if (!s.curves.empty()) io::ensure_dir(out + "/plots");
  io::write_set(files);
}

}  // namespace dfcont::analysis
