// dfcont simulate CASE: time integration of the case's model (the exact nonlinear equations).
#include <algorithm>
#include <boost/program_options.hpp>
#include <cmath>
#include <iostream>

#include "dfcont/analysis/simulate.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/output.hpp"
#include "dfcont/io/svg_plot.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;


int run_simulate(const std::vector<std::string>& args) {
  po::options_description opts("dfcont simulate CASE [options]");
  std::string y0_text;
  analysis::SimulateOptions so;
  opts.add_options()("t-end", po::value(&so.t_end)->default_value(10.0), "end time (s)")(
      "y0", po::value(&y0_text), "initial positions q1,...,qn in the DOF units (or positions and velocities, 2n values; velocities per s)")(
      "frequency", po::value(&so.frequency), "input frequency (rad/s); with --amplitude")(
      "amplitude", po::value(&so.amplitude), "input amplitude A_R, in the input units")(
      "samples", po::value(&so.samples)->default_value(4000), "output samples");
  const auto a = parse_case_args("simulate", args, opts,
                                 "Writes DIR/timehistory.csv and DIR/timehistory.svg.\n"
                                 "Example: dfcont simulate cases/wheelset_deadband.ini --set V=200 --y0 0.03,0 --t-end 5\n");
  if (!a) return 0;
  const std::string& out_dir = a->out_dir;
  if (a->vm.count("y0")) so.y0 = io::parse_number_list(y0_text, "--y0");
  so.quiet = a->quiet;
  so.force_large = a->force_large;
  const analysis::Case c = analysis::load_case(a->case_path, a->sets);
  so.check(c.model);
  if (so.frequency == 0.0 && c.forced && !a->quiet)
    std::cerr << "dfcont simulate: note: no --frequency and --amplitude: the input is zero (the case's [forced] "
                 "sweep is not simulated; give a frequency and amplitude to force it)\n";
  const auto claim = claim_output(*a);
  const model::Model& m = c.model;
  const int n = m.n();
  const analysis::TimeHistory h = analysis::simulate_case(c, so);
  std::vector<std::string> head = {"t"};
  for (const auto& d : m.dofs()) head.push_back(d);
  for (const auto& d : m.dofs()) head.push_back(d + "_dot");
  io::Csv csv(head, {"dfcont simulate: model " + m.name() + " at " + m.parameter() + " = " +
                         fmt(m.parameter_value()) + "; units: " + m.units()});
  std::vector<io::Series> series(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    io::Series& s = series[static_cast<std::size_t>(j)];
    s.label = m.dofs()[static_cast<std::size_t>(j)];
    s.color = io::palette(static_cast<std::size_t>(j));
    s.x = h.t;
    for (Eigen::Index k = 0; k < h.y.rows(); ++k) s.y.push_back(h.y(k, j));
  }
  for (Eigen::Index k = 0; k < h.y.rows(); ++k) {
    std::vector<double> row = {h.t[static_cast<std::size_t>(k)]};
    for (int i = 0; i < 2 * n; ++i) row.push_back(h.y(k, i));
    csv.row(row);
  }
  // One panel per unit (lateral displacements and yaw angles do not share an axis), labelled
  // with its DOFs.
  std::vector<std::string> units, names;
  std::vector<int> panel(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const std::string& u = m.dof_unit(j);
    const auto k = static_cast<std::size_t>(std::find(units.begin(), units.end(), u) - units.begin());
    if (k == units.size()) units.push_back(u), names.push_back("");
    names[k] += (names[k].empty() ? "" : ", ") + m.dofs()[static_cast<std::size_t>(j)];
    panel[static_cast<std::size_t>(j)] = static_cast<int>(k);
  }
  auto label = [&](std::size_t k) {
    const bool angle = units[k] == "rad" || units[k] == "deg";
    const bool few = std::count(names[k].begin(), names[k].end(), ',') < 3;
    return io::axis_label(few ? names[k] : angle ? "angles" : "displacements", units[k]);
  };
  io::SvgPlot plot("Time history: " + m.name(), "time (s)", label(0));
  for (std::size_t k = 1; k < units.size(); ++k) plot.add_panel(label(k));
  for (int j = 0; j < n; ++j) {
    auto& s = series[static_cast<std::size_t>(j)];
    s.panel = panel[static_cast<std::size_t>(j)];
    plot.add(s);
  }
  io::ensure_dir(out_dir);
  io::write_set({{out_dir + "/timehistory.csv", csv.str()}, {out_dir + "/timehistory.svg", plot.str()}});
  std::cout << "wrote " << out_dir << "/timehistory.csv and timehistory.svg (" << so.samples + 1 << " samples, "
            << h.events << " switching events, " << h.steps << " steps)\n";
  return 0;
}

}  // namespace dfcont::cli
