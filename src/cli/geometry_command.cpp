// dfcont geometry CASE: wheel/rail contact geometry of a profile pair, its equivalent conicity
// and its describing functions.
#include <boost/program_options.hpp>
#include <iostream>

#include "dfcont/analysis/geometry.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/provenance.hpp"
#include "dfcont/io/record_writer.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;

int run_geometry(const std::vector<std::string>& args) {
  po::options_description opts("dfcont geometry CASE [options]");
  const auto a = parse_case_args(
      "geometry", args, opts,
      "Rigid contact of the case's wheel and rail profiles for each lateral displacement (roll from\n"
      "both wheels touching), the equivalent conicity after EN 15302 and the describing functions\n"
      "3-15..3-19. Writes DIR/geometry.csv (y, dr, ddelta, phi: the table a wheelset case reads),\n"
      "DIR/summary.json, DIR/conicity.csv, DIR/describing_functions.csv and an SVG/PNG of each.\n"
      "Example: dfcont geometry cases/geometry_s1002_uic60.ini\n");
  if (!a) return 0;
  io::CaseConfig cfg(a->case_path, a->sets);
  const geometry::TrackCase c = geometry::read_track_case(cfg);
  cfg.finish();
  const auto claim = claim_output(*a);
  if (!a->quiet) std::cerr << "geometry: " << c.y.size() << " lateral displacements, " << c.description << "\n";
  const analysis::GeometryRecords r = analysis::geometry_records(c, case_stem(a->case_path));
  const io::Json prov = io::provenance({a->command_line, a->case_path, std::nullopt, a->sets}, analysis::profile_files(c));
  std::vector<std::pair<std::string, std::string>> set;
  for (const core::BranchRecord* rec : {&r.table, &r.conicity, &r.dfs}) {
    io::Json j = io::record_json(*rec);
    j.set("provenance", prov);
    set.push_back({a->out_dir + "/" + rec->table + ".csv", io::record_csv(*rec)});
    set.push_back({a->out_dir + "/" + rec->summary + ".json", j.dump()});
    set.push_back({a->out_dir + "/" + rec->plot_file + ".svg", io::record_svg(*rec)});
  }
  io::write_set(set);
  const auto* fy = r.table.result("flange_contact_y");
  std::cout << "wrote " << a->out_dir << "/geometry.csv (" << r.table.rows.size() << " rows), conicity.csv, "
            << "describing_functions.csv, summary.json and plots";
  if (fy && fy->value) std::cout << "; flange contact from y = " << fmt(*fy->value) << " " << c.unit;
  std::cout << "\n";
  return 0;
}

}  // namespace dfcont::cli
