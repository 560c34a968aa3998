#pragma once
// Restarts from a saved result (--start): a row of a hunting locus's branch.csv, or one of its
// folds from summary.json, read back and turned into the start of a new continuation, in the
// same parameter or in another one (the saved parameter is then held at the row's value).
#include <string>
#include <utility>
#include <vector>

#include "dfcont/analysis/hunting.hpp"

namespace dfcont::analysis {

struct SavedRow {
  std::string source;     // "DIR/branch.csv row 12", for messages and branch descriptions
  std::string parameter;  // the saved locus's parameter (its first column)
  std::vector<std::pair<std::string, double>> values;  // the row's columns
  double value(const std::string& column) const;       // error naming the source when absent
};

// SPEC is PATH:ROW, PATH a branch.csv or its result directory, ROW a 0-based row of the table
// (the `row` of summary.json's special points), `fold` (the lowest fold: the nonlinear critical
// speed) or `foldK` (the K-th fold, 1-based, in summary.json's order). The record must be a
// hunting locus (summary.json's analysis). Errors name the file, the spec and what is wrong.
SavedRow read_saved_row(const std::string& spec);

// The overrides a restart needs before the case is read: when the model continues a different
// parameter than the saved locus, the saved one is held at the row's value ("V=131.4").
std::vector<std::string> restart_overrides(const SavedRow& row, const std::string& model_parameter);

// The start point in the model read with those overrides: the row's first harmonics (amp_ and
// phase_deg_ of every DOF), frequency, and the parameter's value (the row's, or the model's own
// value of the new parameter).
HuntingOptions::Start restart_point(const SavedRow& row, const model::Model& m);

}  // namespace dfcont::analysis
