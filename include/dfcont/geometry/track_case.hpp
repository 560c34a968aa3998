#pragma once
// A wheel/rail geometry case (cases/geometry_*.ini): wheel and rail profiles, track set-up and
// the lateral displacements to tabulate. Its table feeds the tabulated wheel/rail elements
// directly: a wheelset case may name the geometry case where it would name a table.
#include <string>
#include <vector>

#include "dfcont/geometry/contact.hpp"
#include "dfcont/io/case_file.hpp"
#include "dfcont/io/table.hpp"

namespace dfcont::geometry {

struct TrackCase {
  TrackSetup setup;
  std::vector<double> y;           // lateral displacements, mm
  std::vector<double> amplitudes;  // for the equivalent conicity, mm
  std::string unit = "mm";         // length unit of the written tables
  std::string description;         // the profiles and set-up in one line
};

// Reads [wheel], [rail], [track] and [table]; every bad value names file and key.
TrackCase read_track_case(io::CaseConfig& cfg);
// mm -> unit factor for mm, m, in, ft; errors name `what`.
double per_mm(const std::string& unit, const std::string& what);

// The seed's geometry table (y, dr = r_left - r_right, ddelta = delta_left - delta_right, phi)
// in `unit`, plus the contact columns, for one contact state per y.
io::Table contact_table(const std::vector<ContactState>& states, const std::string& unit, const std::string& source);
// The geometry case at `path` with `overrides` ("track.gauge=1422.4"), tabulated in `unit`
// ("" = the case's own); computed once per process for each (file contents, unit, overrides),
// different ones in parallel.
const io::Table& contact_table_for(const std::string& path, const std::string& unit,
                                   const std::vector<std::string>& overrides = {});

}  // namespace dfcont::geometry
