#pragma once
// `dfcont geometry CASE`: the contact geometry of a profile pair as three records for the one
// writer: the geometry table (geometry.csv, the seed's y, dr, ddelta, phi and the contact
// points, angles and gravitational force), the equivalent conicity after EN 15302
// (conicity.csv) and the describing functions 3-15..3-19 of the table (describing_functions.csv).
#include <string>
#include <vector>

#include "dfcont/core/branch_record.hpp"
#include "dfcont/geometry/track_case.hpp"

namespace dfcont::analysis {

struct GeometryRecords {
  core::BranchRecord table, conicity, dfs;
};

GeometryRecords geometry_records(const geometry::TrackCase& c, const std::string& name);
// The point tables (CSV files) the case's profiles came from, each once (provenance).
std::vector<std::string> profile_files(const geometry::TrackCase& c);

}  // namespace dfcont::analysis
