#pragma once
// The one writer of branch records: TABLE.csv (branch, point, label, the record's columns,
// stability and residual), SUMMARY.json (results with units, special points, branches with
// their stop reasons) and PLOT_FILE.svg. Every analysis's outputs come from here.
#include <string>
#include <vector>

#include "dfcont/core/branch_record.hpp"
#include "dfcont/io/output.hpp"

namespace dfcont::io {

// TABLE.csv in memory: header (branch, point, label, then the numeric columns: the record's,
// stable/unstable and diagnostics, residual/converged), comment lines, and per row its branch,
// point index within the branch, label and numbers. The Python module returns these columns.
struct RecordTable {
  std::vector<std::string> header, comments;
  std::vector<int> branch, point;
  std::vector<std::string> label;
  std::vector<std::vector<double>> values;  // per row, one per header entry after "label"
};
RecordTable record_table(const core::BranchRecord& r);
std::string record_csv(const core::BranchRecord& r);
Json record_json(const core::BranchRecord& r);
std::string record_svg(const core::BranchRecord& r);
// A special point's plot label: "fold at V = 129.1 ft/s" (kind's '_' shown as spaces).
std::string point_label(std::string kind, const std::string& x_name, double x, const std::string& x_unit);
// Writes the three files into `dir` (created); `extra` adds keys to the summary (e.g. Ipopt).
void write_record(const core::BranchRecord& r, const std::string& dir, const Json& extra = Json());

}  // namespace dfcont::io
