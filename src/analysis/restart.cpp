#include "dfcont/analysis/restart.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "dfcont/error.hpp"
#include "dfcont/io/table.hpp"

namespace dfcont::analysis {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json read_summary(const fs::path& p, const std::string& spec) {
  std::ifstream in(p);
  if (!in) throw Error("--start " + spec + ": no " + p.string() + " beside the table (it says what the table is)");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw Error("--start " + spec + ": " + p.string() + " is not JSON (" + e.what() + ")");
  }
  const bool ok = j.is_object() && j.contains("columns") && j["columns"].is_array() && !j["columns"].empty() &&
                  j["columns"][0].contains("name") && j["columns"][0]["name"].is_string() && j.contains("special_points") &&
                  j["special_points"].is_array();
  if (!ok) throw Error("--start " + spec + ": " + p.string() + " is not a dfcont record summary (no columns or special_points)");
  return j;
}

// The ROW part of a spec: a row number, `fold` (the lowest fold) or `foldK` (the K-th).
std::size_t row_index(const std::string& which, const json& summary, const std::string& spec) {
  if (which.rfind("fold", 0) == 0) {
    std::vector<std::pair<double, std::size_t>> folds;  // (parameter, row)
    const std::string p = summary["columns"][0]["name"].get<std::string>();
    for (const auto& s : summary["special_points"])
      if (s.value("kind", "") == "fold" && s.contains("row") && s["row"].is_number_unsigned() && s.contains("values") &&
          s["values"].contains(p) && s["values"][p].is_number())
        folds.push_back({s["values"][p].get<double>(), s["row"].get<std::size_t>()});
    if (folds.empty()) throw Error("--start " + spec + ": the locus has no fold");
    if (which == "fold") return std::min_element(folds.begin(), folds.end())->second;
    std::size_t k = 0;
    try {
      k = std::stoul(which.substr(4));
    } catch (const std::exception&) {
      throw Error("--start " + spec + ": '" + which + "' is not fold or foldK (K = 1, 2, ...)");
    }
    if (k < 1 || k > folds.size())
      throw Error("--start " + spec + ": fold " + std::to_string(k) + " asked, the locus has " + std::to_string(folds.size()));
    return folds[k - 1].second;
  }
  std::size_t used = 0;
  unsigned long v = 0;
  try {
    v = std::stoul(which, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != which.size() || which.empty() || which[0] == '-')
    throw Error("--start " + spec + ": '" + which + "' is not a row number, fold or foldK");
  return v;
}

}  // namespace

double SavedRow::value(const std::string& column) const {
  for (const auto& [k, v] : values)
    if (k == column) return v;
  throw Error("--start: " + source + " has no column '" + column + "'");
}

SavedRow read_saved_row(const std::string& spec) {
  const auto colon = spec.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == spec.size())
    throw Error("--start '" + spec + "': expected PATH:ROW (PATH a branch.csv or its directory; ROW a row number, fold or foldK)");
  fs::path table = spec.substr(0, colon);
  const std::string which = spec.substr(colon + 1);
  if (fs::is_directory(table)) table /= "branch.csv";
  const json summary = read_summary(table.parent_path() / "summary.json", spec);
  if (summary.value("analysis", "") != "hunting")
    throw Error("--start " + spec + ": " + (table.parent_path() / "summary.json").string() + " is a '" +
                summary.value("analysis", "?") + "' record; a restart takes a row of a hunting locus");
  const std::size_t row = row_index(which, summary, spec);
  const io::Table t = io::read_table(table.string(), {"label"});
  const std::size_t rows = t.text_column("label").size();
  if (row >= rows)
    throw Error("--start " + spec + ": " + table.string() + " has " + std::to_string(rows) + " rows, no row " + std::to_string(row));
  SavedRow out;
  out.source = table.string() + " row " + std::to_string(row);
  out.parameter = summary["columns"][0]["name"].get<std::string>();
  for (std::size_t k = 0; k < t.names.size(); ++k)
    if (!t.columns[k].empty()) out.values.push_back({t.names[k], t.columns[k][row]});
  return out;
}

std::vector<std::string> restart_overrides(const SavedRow& row, const std::string& model_parameter) {
  if (row.parameter == model_parameter) return {};
  return {row.parameter + "=" + fmt(row.value(row.parameter))};
}

HuntingOptions::Start restart_point(const SavedRow& row, const model::Model& m) {
  HuntingOptions::Start s;
  s.X.resize(m.n());
  for (int j = 0; j < m.n(); ++j) {
    const std::string& d = m.dofs()[static_cast<std::size_t>(j)];
    const double phase = row.value("phase_deg_" + d) * std::numbers::pi / 180.0;
    s.X(j) = std::polar(row.value("amp_" + d), phase);
  }
  s.w = row.value("omega");
  s.p = row.parameter == m.parameter() ? row.value(m.parameter()) : m.parameter_value();
  s.from = "from " + row.source + (row.parameter == m.parameter() ? "" : " (" + row.parameter + " = " +
                                                                          fmt(row.value(row.parameter)) + " held)");
  return s;
}

}  // namespace dfcont::analysis
