#pragma once
// Equivalent conicity (EN 15302) of a rolling-radius-difference table over a list of amplitudes,
// as a record for the one writer: columns amplitude, tan_gamma_e, y_min, y_max. No I/O here
// beyond reading the table.
#include <string>
#include <vector>

#include "dfcont/core/branch_record.hpp"
#include "dfcont/geometry/conicity.hpp"

namespace dfcont::analysis {

struct ConicityOptions {
  std::string y_column = "y", dr_column = "dr";
  std::string unit;                // length unit of the table ("mm", "ft"); "" when not said
  std::vector<double> amplitudes;  // empty: 50 from 1 % to 45 % of the table's span
};

// Reads the table (its y and Δr columns) and tabulates tanγe; amplitudes the table cannot hold
// are counted in the result amplitudes_outside_table (with the first reason in its note).
core::BranchRecord conicity_record(const std::string& table, const ConicityOptions& o);
// The same from Δr(y) in memory (`source` names it in the record and in messages).
core::BranchRecord conicity_record(const std::vector<double>& y, const std::vector<double>& dr, const std::string& source,
                                   const ConicityOptions& o);

}  // namespace dfcont::analysis
