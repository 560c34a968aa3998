// dfcont hunting CASE: hunting loci (limit-cycle amplitude versus speed) by continuation.
#include <boost/program_options.hpp>
#include <cmath>
#include <iostream>
#include <numbers>

#include "dfcont/analysis/hunting.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/output.hpp"
#include "dfcont/io/svg_plot.hpp"
#include "dfcont/models/builtin_models.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;
using std::numbers::pi;

namespace {


void write_branch_csv(const std::string& path, const model::Model& m, const analysis::HuntingResult& r) {
  std::vector<std::string> head = {"branch", "point", m.parameter(), "amplitude", "frequency_hz", "omega"};
  for (const auto& d : m.dofs()) head.push_back("amp_" + d), head.push_back("phase_deg_" + d);
  head.insert(head.end(), {"stable", "re_lambda_plus", "re_lambda_minus", "residual"});
  io::Csv csv(head, {"dfcont hunting: model " + m.name() + "; units: " + m.units(),
                     "amplitude = reference DOF amplitude; phases relative to it; stable per seed Table 4-1"});
  int idx = 0, last = -1;
  for (const auto& p : r.points) {
    if (p.branch != last) idx = 0, last = p.branch;
    std::vector<double> v = {double(p.branch), double(idx++), p.p, p.A, p.w / (2 * pi), p.w};
    for (int j = 0; j < m.n(); ++j) v.push_back(std::abs(p.X(j))), v.push_back(std::arg(p.X(j)) * 180 / pi);
    v.insert(v.end(), {p.stability.stable ? 1.0 : 0.0, p.stability.re_plus, p.stability.re_minus, p.residual});
    csv.row(v);
  }
  io::write_atomic(path, csv.str());
}

io::Json critical_json(const analysis::CriticalPoint& c) {
  io::Json j = io::Json::object();
  j.set("ok", c.ok).set("status", c.status).set("iterations", c.iterations).set("residual", c.residual);
  if (c.ok)
    j.set("speed", c.p).set("amplitude", c.A).set("frequency", c.w / (2 * pi)).set("at_amplitude_bound",
                                                                                   c.at_amplitude_bound);
  return j;
}

io::Json summary_json(const model::Model& m, const analysis::HuntingResult& r) {
  io::Json j = io::Json::object();
  j.set("model", m.name()).set("parameter", m.parameter()).set("units", m.units());
  j.set("linear_critical_speed", r.linear.found ? io::Json(r.linear.p) : io::Json());
  j.set("linear_frequency", r.linear.found ? io::Json(r.linear.w / (2 * pi)) : io::Json());
  j.set("linear_frequency_units", "Hz");
  if (!r.linear.found) j.set("linear_note", r.linear.why);
  j.set("nonlinear_critical_speed", r.any ? io::Json(r.nonlinear_critical) : io::Json());
  io::Json folds = io::Json::array();
  for (const auto& f : r.folds)
    folds.push(io::Json::object().set("speed", f.p).set("amplitude", f.A).set("frequency", f.w / (2 * pi)));
  j.set("folds", folds);
  io::Json br = io::Json::array();
  for (const auto& b : r.branches)
    br.push(io::Json::object().set("points", b.points).set("direction", b.direction).set("start_amplitude",
                                                                                         b.start_amplitude).set(
        "stop_reason", b.stop_reason));
  j.set("branches", br);
  j.set("points", r.points.size()).set("newton_iterations", r.newton_total).set("residual_evaluations",
                                                                                r.residual_evals);
  return j;
}

std::string locus_svg(const model::Model& m, const analysis::HuntingResult& r) {
  io::SvgPlot plot("Hunting locus: " + m.name(), m.parameter() + " (" + m.units() + ")",
                   "limit-cycle amplitude of " + m.dofs()[0]);
  std::vector<io::CurvePoint> pts;
  for (const auto& p : r.points) pts.push_back({p.branch, p.p, p.A, p.stability.stable});
  io::add_stability_runs(plot, pts, "stable limit cycle", "unstable limit cycle");
  for (const auto& f : r.folds) plot.mark({f.p, f.A, "fold"});
  if (r.linear.found) plot.mark({r.linear.p, 0.0, "linear critical"});
  return plot.str();
}

}  // namespace

int run_hunting(const std::vector<std::string>& args) {
  po::options_description opts("dfcont hunting CASE [options]");
  std::vector<std::string> sets;
  std::string case_path, out_dir, method;
  int steps = 100;
  opts.add_options()("help", "this text")("set", po::value(&sets)->composing(),
                                          "override a case key: section.key=value or key=value")(
      "out", po::value(&out_dir), "output directory (default out/CASE)")("quiet", "no progress on stderr")(
      "method", po::value(&method)->default_value("continuation"),
      "continuation (pseudo-arclength, default) | eigen (seed section 4.3, stepped in amplitude)")(
      "steps", po::value(&steps)->default_value(100), "amplitude steps for --method eigen")(
      "ipopt", "also find the nonlinear critical speed by Ipopt (min speed over the DF equations)");
  const po::variables_map vm = parse_args(args, opts, "case", case_path);
  if (vm.count("help")) {
    std::cout << opts << "\nWrites DIR/branch.csv, DIR/summary.json and DIR/locus.svg.\n"
                         "Example: dfcont hunting cases/wheelset_deadband.ini --set p_max=250\n";
    return 0;
  }
  if (case_path.empty()) throw Error("no CASE file given (see dfcont hunting --help)");
  analysis::HuntingCase hc = analysis::load_hunting_case(case_path, sets);
  const model::Model& m = hc.model;
  analysis::HuntingOptions& o = hc.options;
  o.quiet = vm.count("quiet") > 0;
  if (out_dir.empty()) out_dir = default_out_dir(case_path);
  if (method != "continuation" && method != "eigen")
    throw Error("--method '" + method + "' must be continuation or eigen");
  const analysis::HuntingResult r =
      method == "eigen" ? analysis::eigen_hunting(m, o, steps) : analysis::trace_hunting(m, o);
  io::Json summary = summary_json(m, r);
  if (vm.count("ipopt")) {
    const analysis::CriticalPoint c = analysis::ipopt_critical(m, o);
    if (!o.quiet) std::cerr << "hunting: Ipopt critical " << m.parameter() << ": " << (c.ok ? fmt(c.p) : c.status) << "\n";
    summary.set("ipopt_critical", critical_json(c));
  }
  io::ensure_dir(out_dir);
  write_branch_csv(out_dir + "/branch.csv", m, r);
  io::write_atomic(out_dir + "/summary.json", summary.dump());
  io::write_atomic(out_dir + "/locus.svg", locus_svg(m, r));
  std::cout << "wrote " << out_dir << "/branch.csv, summary.json and locus.svg (" << r.points.size() << " points)\n";
  return r.any ? 0 : 1;
}

}  // namespace dfcont::cli
