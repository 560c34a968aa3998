// dfcont simulate CASE: time integration of the case's model (the exact nonlinear equations).
#include <algorithm>
#include <boost/program_options.hpp>
#include <cmath>
#include <iostream>

#include "dfcont/analysis/case.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/output.hpp"
#include "dfcont/io/svg_plot.hpp"
#include "dfcont/simulation/integrator.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;


int run_simulate(const std::vector<std::string>& args) {
  po::options_description opts("dfcont simulate CASE [options]");
  std::string y0_text;
  double t_end = 10.0, frequency = 0.0, amplitude = 0.0;
  int samples = 4000;
  opts.add_options()("t-end", po::value(&t_end)->default_value(10.0), "end time (s)")(
      "y0", po::value(&y0_text), "initial positions q1,...,qn in the DOF units (or positions and velocities, 2n values; velocities per s)")(
      "frequency", po::value(&frequency), "input frequency (rad/s); with --amplitude")(
      "amplitude", po::value(&amplitude), "input amplitude A_R, in the input units")(
      "samples", po::value(&samples)->default_value(4000), "output samples");
  const auto a = parse_case_args("simulate", args, opts,
                                 "Writes DIR/timehistory.csv and DIR/timehistory.svg.\n"
                                 "Example: dfcont simulate cases/wheelset_deadband.ini --set V=200 --y0 0.03,0 --t-end 5\n");
  if (!a) return 0;
  const po::variables_map& vm = a->vm;
  const std::string& out_dir = a->out_dir;
  if (!(t_end > 0.0) || !std::isfinite(t_end)) throw Error("--t-end = " + fmt(t_end) + " must be > 0");
  if (samples < 2 || samples > 10000000) throw Error("--samples = " + std::to_string(samples) + " must be in [2, 10000000]");
  if ((frequency != 0.0) != (amplitude != 0.0)) throw Error("--frequency and --amplitude go together");
  const analysis::Case c = analysis::load_case(a->case_path, a->sets);
  claim_output(*a);
  const model::Model& m = c.model;
  const int n = m.n();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n), v = Eigen::VectorXd::Zero(n);
  if (vm.count("y0")) {
    const auto y0 = io::parse_number_list(y0_text, "--y0");
    if (static_cast<int>(y0.size()) != n && static_cast<int>(y0.size()) != 2 * n)
      throw Error("--y0 has " + std::to_string(y0.size()) + " values; model '" + m.name() + "' needs " +
                  std::to_string(n) + " positions (or " + std::to_string(2 * n) + " with velocities)");
    for (int i = 0; i < n; ++i) q(i) = y0[static_cast<std::size_t>(i)];
    if (static_cast<int>(y0.size()) == 2 * n)
      for (int i = 0; i < n; ++i) v(i) = y0[static_cast<std::size_t>(n + i)];
  } else if (c.hunting && !c.hunting->A_start.empty()) {
    q(c.hunting->ref_dof) = c.hunting->A_start.front();
  }
  simulation::HybridOde ode(m, c.sim.ode);
  if (frequency != 0.0) ode.set_input({frequency, amplitude, c.forced ? c.forced->shape : std::vector<double>{}, nullptr});
  simulation::Integrator in(ode, 0.0, ode.initial_state(q, v), c.sim.integrator);
  std::vector<std::string> head = {"t"};
  for (const auto& d : m.dofs()) head.push_back(d);
  for (const auto& d : m.dofs()) head.push_back(d + "_dot");
  io::Csv csv(head, {"dfcont simulate: model " + m.name() + " at " + m.parameter() + " = " +
                         fmt(m.parameter_value()) + "; units: " + m.units()});
  std::vector<io::Series> series(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) series[static_cast<std::size_t>(j)].label = m.dofs()[static_cast<std::size_t>(j)],
                               series[static_cast<std::size_t>(j)].color = io::palette(static_cast<std::size_t>(j));
  for (int k = 0; k <= samples; ++k) {
    const double t = t_end * k / samples;
    if (k > 0) in.advance(t);
    std::vector<double> row = {in.t()};
    for (int i = 0; i < 2 * n; ++i) row.push_back(in.y()[static_cast<std::size_t>(i)]);
    csv.row(row);
    for (int j = 0; j < n; ++j)
      series[static_cast<std::size_t>(j)].x.push_back(in.t()), series[static_cast<std::size_t>(j)].y.push_back(in.y()[static_cast<std::size_t>(j)]);
    if (!vm.count("quiet") && k % (samples / 10 == 0 ? 1 : samples / 10) == 0 && k > 0)
      std::cerr << "simulate: t = " << in.t() << " of " << t_end << " (" << in.events() << " switching events)\n";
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
  io::write_atomic(out_dir + "/timehistory.csv", csv.str());
  io::write_atomic(out_dir + "/timehistory.svg", plot.str());
  std::cout << "wrote " << out_dir << "/timehistory.csv and timehistory.svg (" << samples + 1 << " samples, "
            << in.events() << " switching events, " << in.steps() << " steps)\n";
  return 0;
}

}  // namespace dfcont::cli
