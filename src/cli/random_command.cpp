// dfcont random CASE: random response by statistical linearization (both solvers) and PSDs.
#include <boost/program_options.hpp>
#include <cmath>
#include <iostream>

#include "dfcont/analysis/case.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/output.hpp"
#include "dfcont/io/svg_plot.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;

namespace {

io::Json solution_json(const analysis::RandomResult& r, const problems::RandomResponse::Solution& s) {
  io::Json j = io::Json::object();
  j.set("converged", s.converged).set("iterations", s.iterations).set("residual", s.residual);
  if (!s.why.empty()) j.set("note", s.why);
  if (s.sigma.size()) {
    io::Json sig = io::Json::object();
    for (std::size_t i = 0; i < r.unknowns.size(); ++i) sig.set(r.unknowns[i].label, s.sigma(static_cast<int>(i)));
    j.set("sigmas", sig);
  }
  return j;
}

io::Json summary(const model::Model& m, const analysis::RandomOptions& o, const analysis::RandomResult& r) {
  io::Json j = io::Json::object();
  j.set("model", m.name()).set("units", m.units()).set(m.parameter(), m.parameter_value());
  io::Json in = io::Json::object();
  if (o.input.kind == problems::RandomInput::Kind::white)
    in.set("kind", "white").set("Q", o.input.Q).set("spectrum", "S = Q/pi, one-sided in w (rad/s)");
  else if (o.input.kind == problems::RandomInput::Kind::spatial)
    in.set("kind", "spatial").set("spectrum", "one-sided S(Omega) per rad per model length, S(w) = S(w/V)/V");
  else
    in.set("kind", "track").set("K", o.input.K).set("w0", o.input.w0).set("spectrum", "S = K V/(w0^2 + w^2), one-sided in w (rad/s)");
  in.set("units", o.input_units);
  j.set("input", in);
  j.set("frequency_domain", solution_json(r, r.frequency));
  j.set("lyapunov", solution_json(r, r.lyapunov));
  io::Json rms = io::Json::object();
  for (int i = 0; i < m.n(); ++i) {
    rms.set(m.dofs()[static_cast<std::size_t>(i)], r.stats.rms_q(i));
    rms.set(m.dofs()[static_cast<std::size_t>(i)] + "_dot", r.stats.rms_qdot(i));
  }
  for (std::size_t e = 0; e < m.elements.size(); ++e)
    rms.set("input of " + m.elements[e].element->name(), r.stats.rms_input(static_cast<int>(e)));
  j.set("rms", rms);
  j.set("converged", r.frequency.converged && (!r.lyapunov_run || r.lyapunov.converged));
  return j;
}

}  // namespace

int run_random(const std::vector<std::string>& args) {
  po::options_description opts("dfcont random CASE [options]");
  std::vector<std::string> sets;
  std::string case_path, out_dir, sweep;
  opts.add_options()("help", "this text")("set", po::value(&sets)->composing(), "override a case key")(
      "out", po::value(&out_dir), "output directory (default out/CASE)")("quiet", "no progress on stderr")(
      "sweep", po::value(&sweep), "LOW,HIGH: continue the fixed point in the model parameter; writes DIR/sweep.csv");
  const po::variables_map vm = parse_args(args, opts, "case", case_path);
  if (vm.count("help")) {
    std::cout << opts << "\nWrites DIR/summary.json, DIR/psd.csv and DIR/psd.svg.\n"
                         "Example: dfcont random cases/wheelset_random.ini --set class=6\n";
    return 0;
  }
  if (case_path.empty()) throw Error("no CASE file given (see dfcont random --help)");
  const analysis::Case c = analysis::load_case(case_path, sets);
  if (!c.random) throw Error(case_path + ": no [random] section");
  const model::Model& m = c.model;
  std::vector<double> range;
  if (!sweep.empty()) {
    range = io::parse_number_list(sweep, "--sweep");
    if (range.size() != 2 || !(range[0] > 0.0 && range[1] > range[0]))
      throw Error("--sweep '" + sweep + "' must be LOW,HIGH with 0 < LOW < HIGH (" + m.parameter() + ")");
  }
  if (!vm.count("quiet")) std::cerr << "random: solving the statistical-linearization fixed point\n";
  const analysis::RandomResult r = analysis::random_response(m, *c.random);
  std::vector<std::string> head = {"omega"};
  for (const auto& d : m.dofs()) head.push_back("S_" + d);
  for (const auto& d : m.dofs()) head.push_back("S_" + d + "_ddot");
  for (const auto& e : m.elements) head.push_back("S_input_" + e.element->name());
  io::Csv csv(head, {"dfcont random: one-sided PSDs in (unit)^2/(rad/s), omega in rad/s; model " + m.name() +
                         "; units: " + m.units()});
  io::SvgPlot plot("Response PSD: " + m.name(), "log10 frequency (rad/s)", "log10 PSD of the DOFs (one-sided)");
  std::vector<io::Series> ser(static_cast<std::size_t>(m.n()));
  for (int j = 0; j < m.n(); ++j)
    ser[static_cast<std::size_t>(j)].label = m.dofs()[static_cast<std::size_t>(j)],
    ser[static_cast<std::size_t>(j)].color = io::palette(static_cast<std::size_t>(j));
  for (std::size_t i = 0; i < r.psd_w.size(); ++i) {
    std::vector<double> row = {r.psd_w[i]};
    for (int k = 0; k < r.psd.cols(); ++k) row.push_back(r.psd(static_cast<int>(i), k));
    csv.row(row);
    for (int j = 0; j < m.n(); ++j)
      ser[static_cast<std::size_t>(j)].x.push_back(std::log10(r.psd_w[i])),
          ser[static_cast<std::size_t>(j)].y.push_back(std::log10(std::max(r.psd(static_cast<int>(i), j), 1e-300)));
  }
  for (auto& s : ser) plot.add(s);
  if (out_dir.empty()) out_dir = default_out_dir(case_path);
  io::ensure_dir(out_dir);
  io::write_atomic(out_dir + "/psd.csv", csv.str());
  io::write_atomic(out_dir + "/psd.svg", plot.str());
  io::write_atomic(out_dir + "/summary.json", summary(m, *c.random, r).dump());
  if (!sweep.empty()) {
    const analysis::RandomBranch b = analysis::random_branch(m, *c.random, range[0], range[1]);
    std::vector<std::string> h = {m.parameter()};
    for (const auto& u : r.unknowns) h.push_back(u.label);
    io::Csv sc(h, {"dfcont random --sweep: statistical-linearization sigmas continued in " + m.parameter() +
                       "; units: " + m.units() + "; branch ends: " + b.stop_reasons.front() + " | " +
                       b.stop_reasons.back()});
    for (const auto& p : b.points) {
      std::vector<double> row = {p.p};
      for (int i = 0; i < p.sigma.size(); ++i) row.push_back(p.sigma(i));
      sc.row(row);
    }
    io::write_atomic(out_dir + "/sweep.csv", sc.str());
    std::cout << "wrote " << out_dir << "/sweep.csv (" << b.points.size() << " points, " << b.folds << " folds)\n";
  }
  std::cout << "wrote " << out_dir << "/summary.json, psd.csv and psd.svg (" << r.frequency.iterations
            << (c.random->substitution ? " substitution" : " Newton") << " iterations)\n";
  return 0;
}

}  // namespace dfcont::cli
