#pragma once
// One result type for every method: named columns with units, rows (branch points and located
// special points, labelled), per-row spectrum and unstable count, branches with their stop
// reasons, and headline results. io::write_record turns it into CSV, JSON and a plot; the CLI,
// tests and (later) Python read it by column name.
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

#include "dfcont/core/continuation.hpp"

namespace dfcont::core {

struct Row {
  int branch = 0;
  std::string label;  // empty for a regular point; a special kind ("fold", "bound", ...) otherwise
  std::vector<double> values;  // one per column
  VectorXd x;                  // the problem's unknowns (restarts, validation)
  double residual = 0.0;
  Spectrum spectrum;
};

struct SpecialRecord {
  SpecialKind kind = SpecialKind::fold;
  std::string detail;  // the monitor's name, or a classification
  int branch = 0;
  std::size_t row = 0;  // index into rows
  std::vector<std::pair<std::string, double>> values;  // classification numbers (jumps_to_amplitude)
};

struct BranchInfo {
  int id = 0;
  std::string description;               // "from A = 0.01 ft", "A_R = 0.5"
  std::string stop_reason, start_stop_reason;  // ends of the branch (start_: traced both ways)
  std::size_t rows = 0;
  std::size_t start_row = 0;  // index into rows of the start point
  int newton = 0, residual_evals = 0;
  std::vector<std::pair<std::string, double>> values;  // the branch's fixed values, hysteresis interval
};

// A headline result for summary.json: a number with a unit, or a note.
struct Scalar {
  std::string name;
  std::optional<double> value;
  std::string unit, note;
};

// Another method's curve drawn beside a record's own (the DF branch beside the exact one).
struct Overlay {
  struct Point {
    int branch;
    double x, y;
    bool stable;
  };
  std::string label;  // "DF": legend entries "DF stable", "DF unstable"
  std::vector<Point> points;
};

// How the record is drawn: y against x, per branch, stable solid and unstable dashed.
struct PlotSpec {
  std::string title, x, y;              // column names
  std::vector<std::string> extra_y;     // further columns on the same axes (tables: PSDs)
  bool log_x = false, log_y = false;
  std::string x_label, y_label;         // empty: "name (unit)"
  std::vector<std::string> x_marks;     // results drawn as markers on the x axis (linear critical speed)
};

struct BranchRecord {
  std::string analysis, model, units;  // "hunting", model name, the model's unit system
  std::string table = "branch", summary = "summary", plot_file;  // file stems: TABLE.csv, SUMMARY.json, PLOT_FILE.svg
  std::vector<Column> columns;
  std::vector<Row> rows;
  std::vector<SpecialRecord> specials;
  std::vector<BranchInfo> branches;
  std::vector<Scalar> results;
  std::string stability;  // the stability interface's name ("" when none)
  double tolerance = 0.0;  // residual tolerance every row met
  PlotSpec plot;
  std::vector<Overlay> overlays;  // drawn first, in grey
  std::string series_label;       // legend prefix of the record's own curve ("exact": "exact stable")

  int column(const std::string& name) const;  // error naming the columns when absent
  std::vector<double> values(const std::string& name, bool with_specials = false) const;
  double value(std::size_t row, const std::string& name) const;
  const Scalar* result(const std::string& name) const;
  double number(const std::string& name) const;  // a result's value; error when absent or empty
  void set(std::string name, std::optional<double> v, std::string unit = "", std::string note = "");
  std::vector<const Row*> rows_of(SpecialKind kind) const;
  std::vector<const Row*> points() const;  // regular rows (no special label)
};

// An empty record of a problem's columns: what it is (analysis, model, unit system), its file
// stems (TABLE.csv, PLOT_FILE.svg) and the residual tolerance its rows meet.
BranchRecord make_record(const Problem& p, std::string analysis, std::string model, std::string units,
                         std::string table, std::string plot_file, double tolerance);

// Appends a traced branch: each point's row from the problem's record(), located special points
// as labelled rows in order along the branch. Returns the new branch id.
int append_branch(BranchRecord& r, const Problem& p, const Branch& b, std::string description);
// Draws another record's regular points (its columns x and y) beside r's own, in grey, with
// their stability; `label` prefixes the legend ("DF": "DF stable", "DF unstable").
void add_overlay(BranchRecord& r, const BranchRecord& other, const std::string& x, const std::string& y, std::string label);
// Columns of a record from its problem (call once, before append_branch).
void set_columns(BranchRecord& r, const Problem& p);

}  // namespace dfcont::core
