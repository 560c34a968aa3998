#include "dfcont/analysis/conicity.hpp"

#include "dfcont/error.hpp"
#include "dfcont/io/table.hpp"

namespace dfcont::analysis {

core::BranchRecord conicity_record(const std::string& table, const ConicityOptions& o) {
  const io::Table t = io::read_table(table, {"label"});
  return conicity_record(t.column(o.y_column), t.column(o.dr_column), table, o);
}

core::BranchRecord conicity_record(const std::vector<double>& y, const std::vector<double>& dr_values,
                                   const std::string& table, const ConicityOptions& o) {
  const geometry::RollingRadiusDifference dr(y, dr_values, table);
  std::vector<double> amps = o.amplitudes;
  if (amps.empty()) {
    const double span = y.back() - y.front();
    for (int k = 0; k < 50; ++k) amps.push_back(span * (0.01 + 0.44 * k / 49.0));
  }
  core::BranchRecord r;
  r.analysis = "conicity";
  r.model = table;
  r.units = o.unit.empty() ? "units of the table" : o.unit;
  r.table = "conicity";
  r.plot_file = "conicity";
  r.columns = {{"amplitude", o.unit}, {"tan_gamma_e", ""}, {"y_min", o.unit}, {"y_max", o.unit}};
  r.plot = {"Equivalent conicity (EN 15302): " + table, "amplitude", "tan_gamma_e", {}, false, false,
            "", "equivalent conicity tan(gamma_e)", {}};
  int outside = 0;
  std::string why;
  for (double A : amps) {
    const geometry::Conicity c = dr.conicity(A);
    if (!c.ok) {
      if (outside++ == 0) why = "amplitude " + fmt(A) + ": " + c.why;
      continue;
    }
    core::Row row;
    row.values = {A, c.tan_gamma_e, c.y_min, c.y_max};
    r.rows.push_back(row);
  }
  core::BranchInfo b;
  b.description = "kinematic oscillation y'' = -dr(y) / (2 e r0), exact period";
  b.rows = r.rows.size();
  b.stop_reason = outside ? std::to_string(outside) + " amplitudes outside the table" : "every amplitude computed";
  r.branches.push_back(b);
  r.set("amplitudes_outside_table", outside, "", why);
  if (r.rows.empty()) throw Error(table + ": no amplitude fits the table (" + why + ")");
  return r;
}

}  // namespace dfcont::analysis
