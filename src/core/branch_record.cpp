#include "dfcont/core/branch_record.hpp"

#include "dfcont/error.hpp"

namespace dfcont::core {

int BranchRecord::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i].name == name) return static_cast<int>(i);
  std::string known;
  for (const auto& c : columns) known += (known.empty() ? "" : ", ") + c.name;
  throw Error(analysis + " result has no column '" + name + "' (columns: " + known + ")");
}

std::vector<double> BranchRecord::values(const std::string& name, bool with_specials) const {
  const auto k = static_cast<std::size_t>(column(name));
  std::vector<double> v;
  for (const auto& r : rows)
    if (with_specials || r.label.empty()) v.push_back(r.values[k]);
  return v;
}

double BranchRecord::value(std::size_t row, const std::string& name) const {
  return rows.at(row).values[static_cast<std::size_t>(column(name))];
}

const Scalar* BranchRecord::result(const std::string& name) const {
  for (const auto& s : results)
    if (s.name == name) return &s;
  return nullptr;
}

double BranchRecord::number(const std::string& name) const {
  const Scalar* s = result(name);
  if (!s || !s->value) throw Error(analysis + " result has no value '" + name + "'");
  return *s->value;
}

void BranchRecord::set(std::string name, std::optional<double> v, std::string unit, std::string note) {
  for (auto& s : results)
    if (s.name == name) {
      s = {std::move(name), v, std::move(unit), std::move(note)};
      return;
    }
  results.push_back({std::move(name), v, std::move(unit), std::move(note)});
}

std::vector<const Row*> BranchRecord::rows_of(SpecialKind kind) const {
  std::vector<const Row*> out;
  for (const auto& s : specials)
    if (s.kind == kind) out.push_back(&rows[s.row]);
  return out;
}

std::vector<const Row*> BranchRecord::points() const {
  std::vector<const Row*> out;
  for (const auto& r : rows)
    if (r.label.empty() || r.label == kind_name(SpecialKind::bound)) out.push_back(&r);  // a bound ends a branch
  return out;
}

void set_columns(BranchRecord& r, const Problem& p) { r.columns = p.columns(); }

BranchRecord make_record(const Problem& p, std::string analysis, std::string model, std::string units,
                         std::string table, std::string plot_file, double tolerance) {
  BranchRecord r;
  r.analysis = std::move(analysis);
  r.model = std::move(model);
  r.units = std::move(units);
  r.table = std::move(table);
  r.plot_file = std::move(plot_file);
  r.tolerance = tolerance;
  set_columns(r, p);
  return r;
}

namespace {
Row make_row(const Problem& p, const Point& pt, int branch, std::string label) {
  Row row;
  row.branch = branch;
  row.label = std::move(label);
  p.record(pt.x, row.values);
  row.x = pt.x;
  row.residual = pt.residual;
  row.spectrum = pt.spectrum;
  return row;
}
}  // namespace

int append_branch(BranchRecord& r, const Problem& p, const Branch& b, std::string description) {
  const int id = static_cast<int>(r.branches.size());
  const std::size_t first = r.rows.size();
  std::size_t next = 0, start_row = first;  // next special to place
  for (std::size_t i = 0; i < b.points.size(); ++i) {
    if (i == b.start) start_row = r.rows.size();
    std::string label;
    for (const auto& s : b.specials)
      if (s.on_point && s.after == i) label = kind_name(s.kind);
    r.rows.push_back(make_row(p, b.points[i], id, label));
    if (!label.empty())
      for (const auto& s : b.specials)
        if (s.on_point && s.after == i) r.specials.push_back({s.kind, s.name, id, r.rows.size() - 1, {}});
    for (; next < b.specials.size() && b.specials[next].after <= i; ++next) {
      const Special& s = b.specials[next];
      if (s.on_point) continue;
      r.rows.push_back(make_row(p, s.point, id, kind_name(s.kind)));
      r.specials.push_back({s.kind, s.name, id, r.rows.size() - 1, {}});
    }
  }
  BranchInfo info;
  info.id = id;
  info.description = std::move(description);
  info.stop_reason = b.points.empty() ? "start point: " + b.stop_reason : b.stop_reason;
  info.start_stop_reason = b.start_stop_reason;
  info.rows = r.rows.size() - first;
  info.start_row = start_row;
  info.newton = b.newton_total;
  info.residual_evals = b.residual_evals;
  r.branches.push_back(info);
  return id;
}

void add_overlay(BranchRecord& r, const BranchRecord& other, const std::string& x, const std::string& y, std::string label) {
  Overlay ov{std::move(label), {}};
  const auto kx = static_cast<std::size_t>(other.column(x)), ky = static_cast<std::size_t>(other.column(y));
  for (const Row* row : other.points()) ov.points.push_back({row->branch, row->values[kx], row->values[ky], row->spectrum.stable()});
  r.overlays.push_back(std::move(ov));
}

}  // namespace dfcont::core
