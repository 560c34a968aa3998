// dfcont conicity TABLE: equivalent conicity after EN 15302 from a rolling-radius difference.
#include <boost/program_options.hpp>
#include <iostream>

#include "dfcont/analysis/conicity.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/case_file.hpp"
#include "dfcont/io/output.hpp"
#include "dfcont/io/provenance.hpp"
#include "dfcont/io/record_writer.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;

int run_conicity(const std::vector<std::string>& args) {
  po::options_description opts("dfcont conicity TABLE.csv [options]");
  analysis::ConicityOptions o;
  std::string amplitudes, out_dir;
  opts.add_options()("help", "this text")("y", po::value(&o.y_column)->default_value("y"), "lateral displacement column")(
      "dr", po::value(&o.dr_column)->default_value("dr"), "rolling-radius difference column (rL - rR, same unit as y)")(
      "unit", po::value(&o.unit), "the table's length unit (mm, ft), for the column headers and axes")(
      "amplitudes", po::value(&amplitudes), "A1,A2,...: amplitudes (half peak-to-peak, the table's unit); default 50 up to "
                                            "45 % of the table's span")(
      "out", po::value(&out_dir), "output directory (default out/conicity/TABLE)")("quiet", "no progress on stderr");
  std::string table;
  const auto vm = parse_args(args, opts, "table", table);
  if (print_help(vm, opts, "The wheelset's kinematic oscillation on the table's dr(y) (linear between its points),\n"
                         "its wavelength from the exact period integral, tan(gamma_e) = e r0 (2 pi / wavelength)^2\n"
                         "(EN 15302). Writes DIR/conicity.csv, DIR/summary.json and DIR/conicity.svg.\n"
                         "Example: dfcont conicity cases/data/synthetic_wheelrail.csv --unit ft\n")) return 0;
  if (table.empty()) throw Error("no TABLE given (see dfcont conicity --help)");
  if (!amplitudes.empty()) o.amplitudes = io::parse_number_list(amplitudes, "--amplitudes");
  for (double A : o.amplitudes)
    if (!(A > 0.0)) throw Error("--amplitudes: " + fmt(A) + " must be > 0");
  if (out_dir.empty()) out_dir = "out/conicity/" + case_stem(table);
  std::string command_line = "dfcont conicity";
  for (const auto& s : args)
    if (s != "--quiet") command_line += " " + s;
  io::check_writable(out_dir);
  const core::BranchRecord r = analysis::conicity_record(table, o);
  const auto claim = io::claim_output_dir(out_dir, command_line);
  io::write_record(r, out_dir,
                   io::Json::object().set("provenance", io::provenance({command_line, table, std::nullopt, {}}, {table})));
  std::cout << "wrote " << out_dir << "/conicity.csv, summary.json and conicity.svg (" << r.rows.size() << " amplitudes)\n";
  return 0;
}

}  // namespace dfcont::cli
