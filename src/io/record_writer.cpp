#include "dfcont/io/record_writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dfcont/error.hpp"
#include "dfcont/io/svg_plot.hpp"

namespace dfcont::io {

namespace {

// Diagnostic names of the first row that has a spectrum (the same for every row of a record).
std::vector<std::string> diagnostic_names(const core::BranchRecord& r) {
  for (const auto& row : r.rows)
    if (row.spectrum.known()) {
      std::vector<std::string> n;
      for (const auto& d : row.spectrum.diagnostics) n.push_back(d.first);
      return n;
    }
  return {};
}

// A number for a plot label: four significant digits.
std::string short_num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

bool has_stability(const core::BranchRecord& r) { return !r.stability.empty(); }


}  // namespace

std::string point_label(std::string kind, const std::string& x_name, double x, const std::string& x_unit) {
  std::replace(kind.begin(), kind.end(), '_', ' ');
  return kind + " at " + x_name + " = " + short_num(x) + (x_unit.empty() ? "" : " " + x_unit);
}

RecordTable record_table(const core::BranchRecord& r) {
  const bool st = has_stability(r);
  const std::vector<std::string> diag = diagnostic_names(r);
  RecordTable t;
  t.header = {"branch", "point", "label"};
  std::string units = "units:";
  for (const auto& c : r.columns) {
    t.header.push_back(c.name);
    if (!c.unit.empty()) units += " " + c.name + " [" + c.unit + "]";
  }
  if (st) {
    t.header.insert(t.header.end(), {"stable", "unstable"});
    t.header.insert(t.header.end(), diag.begin(), diag.end());
  }
  const bool branchy = r.tolerance > 0.0;
  if (branchy) t.header.insert(t.header.end(), {"residual", "converged"});
  t.comments = {"dfcont " + r.analysis + ": model " + r.model + "; model units: " + r.units, units,
                st ? "stable, unstable: " + r.stability + " (unstable = number of unstable directions)" : "",
                branchy ? "converged: residual <= " + fmt(r.tolerance) : ""};
  int last = -1, idx = 0;
  for (const auto& row : r.rows) {
    if (row.branch != last) idx = 0, last = row.branch;
    std::vector<double> v = row.values;
    if (st) {
      v.push_back(row.spectrum.stable() ? 1.0 : 0.0);
      v.push_back(row.spectrum.known() ? row.spectrum.unstable : std::nan(""));
      for (std::size_t k = 0; k < diag.size(); ++k)
        v.push_back(k < row.spectrum.diagnostics.size() ? row.spectrum.diagnostics[k].second : std::nan(""));
    }
    if (branchy) v.insert(v.end(), {row.residual, row.residual <= r.tolerance ? 1.0 : 0.0});
    t.branch.push_back(row.branch);
    t.point.push_back(idx++);
    t.label.push_back(row.label);
    t.values.push_back(std::move(v));
  }
  return t;
}

std::string record_csv(const core::BranchRecord& r) {
  const RecordTable t = record_table(r);
  Csv csv(t.header, t.comments);
  for (std::size_t i = 0; i < t.values.size(); ++i)
    csv.row({std::to_string(t.branch[i]), std::to_string(t.point[i]), t.label[i]}, t.values[i]);
  return csv.str();
}

Json record_json(const core::BranchRecord& r) {
  Json j = Json::object();
  j.set("schema", "record").set("analysis", r.analysis).set("model", r.model).set("units", r.units);
  if (!r.stability.empty()) j.set("stability", r.stability);
  if (r.tolerance > 0.0) j.set("tolerance", r.tolerance);
  Json res = Json::object();
  for (const auto& s : r.results) {
    Json v = Json::object().set("value", s.value ? Json(*s.value) : Json());
    if (!s.unit.empty()) v.set("unit", s.unit);
    if (!s.note.empty()) v.set("note", s.note);
    res.set(s.name, v);
  }
  j.set("results", res);
  Json cols = Json::array();
  for (const auto& c : r.columns) cols.push(Json::object().set("name", c.name).set("unit", c.unit));
  j.set("columns", cols);
  Json sp = Json::array();
  for (const auto& s : r.specials) {
    Json o = Json::object().set("kind", core::kind_name(s.kind)).set("detail", s.detail).set("branch", s.branch).set(
        "row", s.row);
    Json vals = Json::object();
    for (std::size_t k = 0; k < r.columns.size(); ++k) vals.set(r.columns[k].name, r.rows[s.row].values[k]);
    for (const auto& [name, v] : s.values) vals.set(name, v);
    o.set("values", vals);
    if (r.rows[s.row].spectrum.known()) o.set("unstable", r.rows[s.row].spectrum.unstable);
    sp.push(o);
  }
  j.set("special_points", sp);
  Json br = Json::array();
  for (const auto& b : r.branches) {
    Json o = Json::object().set("id", b.id).set("description", b.description).set("rows", b.rows).set("stop_reason",
                                                                                                      b.stop_reason);
    if (!b.start_stop_reason.empty()) o.set("start_stop_reason", b.start_stop_reason);
    for (const auto& [name, v] : b.values) o.set(name, v);
    o.set("newton_iterations", b.newton).set("residual_evaluations", b.residual_evals);
    br.push(o);
  }
  j.set("branches", br);
  j.set("rows", r.rows.size());
  // How the plot was drawn: `dfcont plot` overlays records from it.
  const core::PlotSpec& p = r.plot;
  Json extra = Json::array();
  for (const auto& e : p.extra_y) extra.push(e);
  j.set("plot", Json::object()
                    .set("file", r.plot_file + ".svg")
                    .set("table", r.table + ".csv")
                    .set("title", p.title)
                    .set("x", p.x)
                    .set("y", p.y)
                    .set("extra_y", extra)
                    .set("x_label", p.x_label.empty() ? p.x : p.x_label)
                    .set("y_label", p.y_label.empty() ? p.y : p.y_label)
                    .set("log_x", p.log_x)
                    .set("log_y", p.log_y));
  return j;
}

namespace {

std::string special_label(const core::BranchRecord& r, const core::SpecialRecord& s, int kx) {
  const std::string what = s.kind == core::SpecialKind::event && !s.detail.empty() ? s.detail : core::kind_name(s.kind);
  const core::Column& c = r.columns[static_cast<std::size_t>(kx)];
  return point_label(what, c.name, r.rows[s.row].values[static_cast<std::size_t>(kx)], c.unit);
}

// Several branches with their own descriptions (input amplitudes, H): a colour each.
bool colour_by_branch(const core::BranchRecord& r) {
  if (r.branches.size() < 2) return false;
  for (std::size_t i = 1; i < r.branches.size(); ++i)
    if (r.branches[i].description != r.branches[0].description) return true;
  return false;
}

void add_own_curve(SvgPlot& plot, const core::BranchRecord& r, int kx, int ky) {
  auto at = [](const core::Row& row, int k) { return row.values[static_cast<std::size_t>(k)]; };
  const std::string pre = r.series_label.empty() ? "" : r.series_label + " ";
  if (!colour_by_branch(r)) {
    std::vector<CurvePoint> pts;
    for (const core::Row* row : r.points()) pts.push_back({row->branch, at(*row, kx), at(*row, ky), row->spectrum.stable()});
    add_stability_runs(plot, pts, pre + "stable", pre + "unstable");
    return;
  }
  for (std::size_t b = 0; b < r.branches.size(); ++b) {
    std::vector<CurvePoint> pts;
    for (const core::Row* row : r.points())
      if (row->branch == r.branches[b].id) pts.push_back({row->branch, at(*row, kx), at(*row, ky), row->spectrum.stable()});
    const std::string& c = palette(b);
    add_stability_runs(plot, pts, pre + r.branches[b].description, "", c, c);
  }
  Series key;  // what dashed means, once for all branches
  key.label = "unstable (dashed)";
  key.color = "#555555";
  key.dashed = true;
  plot.add(key);
}

}  // namespace

std::string record_svg(const core::BranchRecord& r) {
  const core::PlotSpec& p = r.plot;
  const int kx = r.column(p.x), ky = r.column(p.y);
  const core::Column& cx = r.columns[static_cast<std::size_t>(kx)];
  const core::Column& cy = r.columns[static_cast<std::size_t>(ky)];
  SvgPlot plot(p.title, axis_label(p.x_label.empty() ? cx.name : p.x_label, cx.unit),
               axis_label(p.y_label.empty() ? cy.name : p.y_label, cy.unit));
  plot.log_x(p.log_x).log_y(p.log_y);
  auto at = [](const core::Row& row, int k) { return row.values[static_cast<std::size_t>(k)]; };
  for (const auto& ov : r.overlays) {
    std::vector<CurvePoint> pts;
    for (const auto& q : ov.points) pts.push_back({q.branch, q.x, q.y, q.stable});
    add_stability_runs(plot, pts, ov.label + " stable", ov.label + " unstable", "#7f7f7f", "#b0b0b0");
  }
  if (has_stability(r)) {
    add_own_curve(plot, r, kx, ky);
  } else {
    // Table columns (PSDs): one panel per unit.
    std::vector<std::string> ys = {p.y};
    ys.insert(ys.end(), p.extra_y.begin(), p.extra_y.end());
    std::vector<std::string> panel_units = {cy.unit};
    std::vector<std::size_t> in_panel = {0};  // series so far per panel: colours restart per panel
    for (std::size_t i = 0; i < ys.size(); ++i) {
      const int k = r.column(ys[i]);
      const std::string& unit = r.columns[static_cast<std::size_t>(k)].unit;
      auto it = std::find(panel_units.begin(), panel_units.end(), unit);
      int panel = static_cast<int>(it - panel_units.begin());
      if (it == panel_units.end()) {
        panel_units.push_back(unit);
        panel = plot.add_panel(axis_label(p.y_label.empty() ? "value" : p.y_label, unit));
        in_panel.push_back(0);
      }
      Series s;
      s.label = ys[i];
      s.color = palette(in_panel[static_cast<std::size_t>(panel)]++);
      s.panel = panel;
      for (const core::Row* row : r.points()) s.x.push_back(at(*row, kx)), s.y.push_back(at(*row, k));
      plot.add(s);
    }
  }
  // Special points that coincide (a fold and the stability change it causes) share one marker,
  // labelled by what caused it: a stability change only when nothing else is there.
  std::vector<Marker> marks;
  std::vector<bool> only_change;
  for (const auto& s : r.specials) {
    if (s.kind == core::SpecialKind::bound) continue;
    const core::Row& row = r.rows[s.row];
    const bool change = s.kind == core::SpecialKind::stability_change;
    const Marker m{at(row, kx), at(row, ky), special_label(r, s, kx)};
    auto same = [&](const Marker& o) {
      return std::fabs(o.x - m.x) <= 1e-3 * std::max(std::fabs(m.x), 1e-300) &&
             std::fabs(o.y - m.y) <= 1e-3 * std::max(std::fabs(m.y), 1e-300);
    };
    const auto it = std::find_if(marks.begin(), marks.end(), same);
    const auto i = static_cast<std::size_t>(it - marks.begin());
    if (it == marks.end()) marks.push_back(m), only_change.push_back(change);
    else if (only_change[i]) it->label = m.label, only_change[i] = change;
    else if (!change) it->label += "; " + m.label;
    for (const auto& [name, v] : s.values)
      if (name == "jumps_to_amplitude") plot.arrow({at(row, kx), at(row, ky), v});
  }
  for (const auto& m : marks) plot.mark(m);
  for (const auto& name : p.x_marks)
    if (const core::Scalar* s = r.result(name); s && s->value) {
      std::string text = name;
      std::replace(text.begin(), text.end(), '_', ' ');
      plot.reference({*s->value, text + " " + short_num(*s->value) + (s->unit.empty() ? "" : " " + s->unit)});
    }
  return plot.str();
}

void write_record(const core::BranchRecord& r, const std::string& dir, const Json& extra) {
  Json j = record_json(r);
  if (extra.is_object())
    for (const auto& [k, v] : extra.native().items()) j.set(k, Json::from_native(v));
  const std::string csv = record_csv(r), svg = record_svg(r);
  ensure_dir(dir);
  write_set({{dir + "/" + r.table + ".csv", csv}, {dir + "/" + r.summary + ".json", j.dump()},
             {dir + "/" + r.plot_file + ".svg", svg}});
}

}  // namespace dfcont::io
