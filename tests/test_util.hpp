#pragma once
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "dfcont/core/branch_record.hpp"
#include "dfcont/elements/catalog.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/table.hpp"
#include "dfcont/models/builtin_models.hpp"

namespace dfcont::test {

// Checks every JSON file in dir against its schema in docs/schemas (test_schemas.cpp); returns
// how many there were.
int expect_outputs_match_schemas(const std::filesystem::path& dir);

// The rows of a CSV file written by dfcont (a header of column names after '#' comments), cell
// text by column name ("nan" cells included, which io::read_table refuses).
inline std::vector<std::map<std::string, std::string>> csv_rows(const std::filesystem::path& p) {
  std::ifstream in(p);
  auto cells = [](const std::string& l) {
    std::vector<std::string> c;
    std::stringstream ss(l);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    return c;
  };
  std::vector<std::string> head;
  std::vector<std::map<std::string, std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (head.empty()) {
      head = cells(line);
      continue;
    }
    const auto c = cells(line);
    std::map<std::string, std::string> r;
    for (std::size_t i = 0; i < head.size() && i < c.size(); ++i) r[head[i]] = c[i];
    rows.push_back(r);
  }
  return rows;
}

// A model from case keys given as overrides only (no file): `base` then `extra`, all keys used.
// The rows of an EN 15302 long-format table (tests/data/en15302/FILE: case, ...) grouped by case,
// each numeric column by name.
inline std::map<std::string, std::map<std::string, std::vector<double>>> en15302_by_case(const std::string& file) {
  const io::Table t =
      io::read_table(std::string(DFCONT_TEST_DATA) + "/en15302/" + file, {"case", "right_wheel", "left_wheel", "rail"});
  std::map<std::string, std::map<std::string, std::vector<double>>> out;
  const auto& c = t.text_column("case");
  for (std::size_t k = 0; k < t.names.size(); ++k)
    if (!t.columns[k].empty())
      for (std::size_t i = 0; i < c.size(); ++i) out[c[i]][t.names[k]].push_back(t.columns[k][i]);
  return out;
}

inline model::Model model_from_sets(std::vector<std::string> base, const std::vector<std::string>& extra) {
  base.insert(base.end(), extra.begin(), extra.end());
  io::CaseConfig cfg("", base);
  auto m = models::build_model(cfg);
  cfg.finish();
  return m;
}

// |a - b| <= rel * max(|a|, |b|, floor): relative error with an absolute floor for zeros.
inline ::testing::AssertionResult near_rel(double a, double b, double rel, double floor = 1e-300) {
  const double scale = std::max({std::fabs(a), std::fabs(b), floor});
  if (std::fabs(a - b) <= rel * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs " << b << ": relative error " << std::fabs(a - b) / scale
                                       << " > " << rel;
}

// Relative error of a complex gain: |a - b| <= rel * max(|a|, |b|, floor).
inline ::testing::AssertionResult near_rel_c(std::complex<double> a, std::complex<double> b, double rel,
                                             double floor = 1e-300) {
  const double scale = std::max({std::abs(a), std::abs(b), floor});
  if (std::abs(a - b) <= rel * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs " << b << ": relative error " << std::abs(a - b) / scale
                                       << " > " << rel;
}

inline elements::ElementPtr make(const std::string& kind, std::map<std::string, std::string> p) {
  return elements::make_element(kind, "test_" + kind, p);
}

// Runs f, expects dfcont::Error whose message contains every given fragment.
template <class F>
::testing::AssertionResult throws_with(F&& f, std::initializer_list<std::string> fragments) {
  try {
    f();
  } catch (const dfcont::Error& e) {
    const std::string msg = e.what();
    for (const auto& frag : fragments)
      if (msg.find(frag) == std::string::npos)
        return ::testing::AssertionFailure() << "message '" << msg << "' lacks '" << frag << "'";
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "no dfcont::Error thrown";
}

// An empty scratch directory PREFIX_NAME_PID under the system's temporary directory.
inline std::filesystem::path scratch_dir(const std::string& prefix, const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path p = fs::temp_directory_path() / (prefix + "_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// Runs the dfcont binary with `args` (a shell command line); returns its exit status and, when
// asked, what it printed on stderr. One file per process and call: ctest runs tests in parallel.
inline int cli(const std::string& args, std::string* err = nullptr) {
  namespace fs = std::filesystem;
  static int calls = 0;
  const std::string errfile = (fs::temp_directory_path() / ("dfcont_cli_err_" + std::to_string(::getpid()) + "_" +
                                                            std::to_string(++calls) + ".txt")).string();
  const int rc = std::system((std::string(DFCONT_CLI) + " " + args + " >/dev/null 2>" + errfile).c_str());
  if (err) {
    std::ifstream in(errfile);
    std::stringstream ss;
    ss << in.rdbuf();
    *err = ss.str();
  }
  fs::remove(errfile);
  return WEXITSTATUS(rc);
}

// Rows of a branch record read by column name, for assertions: `x` is the record's parameter
// (or frequency), `A` the amplitude column.
struct RowView {
  int branch = 0;
  double x = 0.0, A = 0.0, w = 0.0, AR = 0.0, residual = 0.0;
  bool stable = false;
  Eigen::VectorXd unknowns;
};
inline RowView view(const core::BranchRecord& r, const core::Row& row, const std::string& x) {
  auto v = [&](const char* c) { return row.values[static_cast<std::size_t>(r.column(c))]; };
  RowView o;
  o.branch = row.branch;
  o.x = row.values[static_cast<std::size_t>(r.column(x))];
  o.A = v("amplitude");
  o.w = v("omega");
  for (const auto& c : r.columns)
    if (c.name == "input_amplitude") o.AR = v("input_amplitude");
  o.residual = row.residual;
  o.stable = row.spectrum.stable();
  o.unknowns = row.x;
  return o;
}
// Regular points (bound ends included), in branch order.
inline std::vector<RowView> points(const core::BranchRecord& r, const std::string& x) {
  std::vector<RowView> out;
  for (const core::Row* row : r.points()) out.push_back(view(r, *row, x));
  return out;
}
// Located special points of the given kinds.
inline std::vector<RowView> specials(const core::BranchRecord& r, const std::string& x,
                                     std::initializer_list<core::SpecialKind> kinds) {
  std::vector<RowView> out;
  for (const auto& s : r.specials)
    for (auto k : kinds)
      if (s.kind == k) out.push_back(view(r, r.rows[s.row], x));
  return out;
}

}  // namespace dfcont::test
