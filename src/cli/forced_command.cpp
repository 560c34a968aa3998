// dfcont forced CASE: forced-response branches with jump resonances, and the fold curve.
#include <boost/program_options.hpp>
#include <cmath>
#include <iostream>
#include <numbers>

#include "dfcont/analysis/forced.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/output.hpp"
#include "dfcont/io/svg_plot.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;
using std::numbers::pi;

namespace {

void write_branch_csv(const std::string& path, const model::Model& m, const analysis::ForcedResult& r) {
  std::vector<std::string> head = {"branch", "point", "omega", "frequency_hz", "input_amplitude", "amplitude"};
  for (const auto& d : m.dofs()) head.push_back("amp_" + d), head.push_back("phase_deg_" + d);
  head.insert(head.end(), {"stable", "slow_flow_max_re", "residual"});
  io::Csv csv(head, {"dfcont forced: model " + m.name() + "; units: " + m.units(),
                     "amplitude = output DOF amplitude; phases relative to the input; stable from the slow flow"});
  int idx = 0, last = -1;
  for (const auto& p : r.points) {
    if (p.branch != last) idx = 0, last = p.branch;
    std::vector<double> v = {double(p.branch), double(idx++), p.w, p.w / (2 * pi), p.AR, p.amplitude};
    for (int j = 0; j < m.n(); ++j) v.push_back(std::abs(p.X(j))), v.push_back(std::arg(p.X(j)) * 180 / pi);
    v.insert(v.end(), {p.stability.stable ? 1.0 : 0.0, p.stability.max_re, p.residual});
    csv.row(v);
  }
  io::write_atomic(path, csv.str());
}

io::Json summary_json(const model::Model& m, const analysis::ForcedOptions& o, const analysis::ForcedResult& r) {
  io::Json j = io::Json::object();
  j.set("model", m.name()).set("units", m.units()).set("frequency_units", "rad/s");
  j.set("sweep", o.sweep == problems::Sweep::frequency ? "frequency" : "amplitude");
  j.set("output_dof", m.dofs()[static_cast<std::size_t>(o.output_dof)]);
  io::Json folds = io::Json::array();
  for (const auto& f : r.folds) {
    io::Json fj = io::Json::object().set("frequency", f.w).set("input_amplitude", f.AR).set("amplitude", f.amplitude);
    fj.set("kind", f.kind);
    if (f.kind != "fold") fj.set("jumps_to_amplitude", f.to);
    folds.push(fj);
  }
  j.set("folds", folds);
  j.set("peak", io::Json::object().set("frequency", r.peak.w).set("amplitude", r.peak.amplitude).set(
                    "input_amplitude", r.peak.AR));
  io::Json br = io::Json::array();
  for (const auto& b : r.branches) {
    io::Json bj = io::Json::object()
                      .set(o.sweep == problems::Sweep::frequency ? "input_amplitude" : "frequency", b.AR_or_w)
                      .set("points", b.points)
                      .set("stop_reason", b.stop_reason);
    // Hysteresis interval: between the branch's jump-up and jump-down frequencies.
    double up = 0.0, down = 0.0;
    for (const auto& f : r.folds) {
      if (f.AR != b.AR_or_w) continue;
      if (f.kind == "jump_up") up = f.w;
      if (f.kind == "jump_down") down = f.w;
    }
    if (up > 0.0 && down > 0.0)
      bj.set("hysteresis", io::Json::object().set("from", std::min(up, down)).set("to", std::max(up, down)));
    br.push(bj);
  }
  j.set("branches", br);
  return j;
}

std::string response_svg(const model::Model& m, const analysis::ForcedOptions& o, const analysis::ForcedResult& r) {
  const bool freq = o.sweep == problems::Sweep::frequency;
  io::SvgPlot plot("Forced response: " + m.name(), freq ? "forcing frequency (rad/s)" : "input amplitude",
                   "response amplitude of " + m.dofs()[static_cast<std::size_t>(o.output_dof)]);
  std::vector<io::CurvePoint> pts;
  for (const auto& p : r.points) pts.push_back({p.branch, freq ? p.w : p.AR, p.amplitude, p.stability.stable});
  io::add_stability_runs(plot, pts, "stable", "unstable");
  for (const auto& f : r.folds) {
    plot.mark({freq ? f.w : f.AR, f.amplitude, f.kind});
    if (f.kind != "fold") plot.arrow({f.w, f.amplitude, f.to});
  }
  return plot.str();
}

int two_parameter(const analysis::ForcedCase& fc, const std::string& out_dir) {
  const analysis::FoldCurveResult c = analysis::fold_curve(fc.model, fc.options);
  io::Csv csv({"omega", "input_amplitude", "amplitude"},
              {"dfcont forced --two-parameter: fold (jump) curve of model " + fc.model.name(),
               "cusp: " + (c.cusp_found ? "omega " + fmt(c.cusp.w) + ", input amplitude " + fmt(c.cusp.AR)
                                        : std::string("not found"))});
  io::Series s;
  s.label = "folds (jump points)";
  for (const auto& p : c.points) {
    csv.row({p.w, p.AR, p.amplitude});
    s.x.push_back(p.w), s.y.push_back(p.AR);
  }
  io::SvgPlot plot("Jump region: " + fc.model.name(), "forcing frequency (rad/s)", "input amplitude");
  plot.add(s);
  if (c.cusp_found) plot.mark({c.cusp.w, c.cusp.AR, "cusp"});
  io::ensure_dir(out_dir);
  io::write_atomic(out_dir + "/folds.csv", csv.str());
  io::write_atomic(out_dir + "/folds.svg", plot.str());
  std::cout << "wrote " << out_dir << "/folds.csv and folds.svg (" << c.points.size() << " points"
            << (c.cusp_found ? ", cusp at omega " + fmt(c.cusp.w) + ", input amplitude " + fmt(c.cusp.AR) : "")
            << ")\n";
  return c.points.empty() ? 1 : 0;
}

}  // namespace

int run_forced(const std::vector<std::string>& args) {
  po::options_description opts("dfcont forced CASE [options]");
  std::vector<std::string> sets;
  std::string case_path, out_dir, sweep;
  opts.add_options()("help", "this text")("set", po::value(&sets)->composing(),
                                          "override a case key: section.key=value or key=value")(
      "sweep", po::value(&sweep), "frequency | amplitude (overrides forced.sweep)")(
      "two-parameter", "trace the fold curve in (frequency, input amplitude) and its cusp")(
      "out", po::value(&out_dir), "output directory (default out/CASE)")("quiet", "no progress on stderr");
  const po::variables_map vm = parse_args(args, opts, "case", case_path);
  if (vm.count("help")) {
    std::cout << opts << "\nWrites DIR/branch.csv, DIR/summary.json and DIR/response.svg;\n"
                         "with --two-parameter DIR/folds.csv and DIR/folds.svg.\n"
                         "Example: dfcont forced cases/duffing_hardening.ini --set amplitude=0.2,0.5\n";
    return 0;
  }
  if (case_path.empty()) throw Error("no CASE file given (see dfcont forced --help)");
  if (!sweep.empty()) sets.push_back("forced.sweep=" + sweep);
  analysis::ForcedCase fc = analysis::load_forced_case(case_path, sets);
  fc.options.quiet = vm.count("quiet") > 0;
  if (out_dir.empty()) out_dir = default_out_dir(case_path);
  if (vm.count("two-parameter")) return two_parameter(fc, out_dir);
  const analysis::ForcedResult r = analysis::trace_forced(fc.model, fc.options);
  io::ensure_dir(out_dir);
  write_branch_csv(out_dir + "/branch.csv", fc.model, r);
  io::write_atomic(out_dir + "/summary.json", summary_json(fc.model, fc.options, r).dump());
  io::write_atomic(out_dir + "/response.svg", response_svg(fc.model, fc.options, r));
  std::cout << "wrote " << out_dir << "/branch.csv, summary.json and response.svg (" << r.points.size()
            << " points, " << r.folds.size() << " folds)\n";
  return r.points.empty() ? 1 : 0;
}

}  // namespace dfcont::cli
