// dfcont hunting CASE: hunting loci (limit-cycle amplitude versus speed) by continuation, and
// the nonlinear critical speed continued in a second parameter.
#include <boost/program_options.hpp>
#include <iostream>
#include <numbers>

#include "dfcont/analysis/hunting.hpp"
#include "dfcont/analysis/restart.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/record_writer.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;

namespace {

io::Json critical_json(const analysis::CriticalPoint& c, const std::string& unit) {
  io::Json j = io::Json::object();
  j.set("ok", c.ok).set("status", c.status).set("iterations", c.iterations).set("residual", c.residual);
  if (c.ok)
    j.set("speed", c.p).set("speed_unit", unit).set("amplitude", c.A).set("frequency", c.w / (2 * std::numbers::pi))
        .set("frequency_unit", "Hz").set("at_amplitude_bound", c.at_amplitude_bound);
  return j;
}

int two_parameter(const analysis::HuntingCase& hc, const CaseArgs& a, const std::string& name, const std::string& range) {
  const double q0 = hc.model.parameters().get(name);
  std::vector<double> lh = {0.0, 2.0 * q0};
  if (!range.empty()) lh = io::parse_number_list(range, "--range");
  if (lh.size() != 2) throw Error("--range '" + range + "' must be LO,HI");
  const core::BranchRecord r = analysis::hunting_fold_curve(hc.model, hc.options, name, lh[0], lh[1]);
  io::write_record(r, a.out_dir, io::Json::object().set("provenance", provenance(a, hc.model)));
  std::cout << "wrote " << a.out_dir << "/folds.csv, summary.json and folds.svg (" << r.rows.size()
            << " fold points in " << name << ")\n";
  return r.rows.empty() ? 1 : 0;
}

}  // namespace

int run_hunting(const std::vector<std::string>& args) {
  po::options_description opts("dfcont hunting CASE [options]");
  std::string method, second, range, start;
  int steps = 100;
  opts.add_options()("method", po::value(&method)->default_value("continuation"),
                     "continuation (pseudo-arclength, default) | eigen (seed section 4.3, stepped in amplitude)")(
      "steps", po::value(&steps)->default_value(100), "amplitude steps for --method eigen")(
      "ipopt", "also find the nonlinear critical speed by Ipopt (min speed over the DF equations)")(
      "two-parameter", po::value(&second),
      "NAME: continue the nonlinear critical speed (lowest fold) in the model parameter NAME")(
      "range", po::value(&range), "LO,HI of the --two-parameter parameter, in its unit (default 0 to twice its case value)")(
      "start", po::value(&start),
      "PATH:ROW: restart from a saved locus (PATH its branch.csv or directory; ROW a row number, fold or foldK), "
      "in this case's parameter (the saved one held at the row's value when they differ)");
  add_harmonic_options(opts);
  auto a = parse_case_args("hunting", args, opts,
                                 "Writes DIR/branch.csv, DIR/summary.json and DIR/locus.svg;\n"
                                 "with --two-parameter NAME DIR/folds.csv, DIR/summary.json and DIR/folds.svg.\n"
                                 "Example: dfcont hunting cases/wheelset_deadband.ini --two-parameter F0y --range 0,2000 --out out/hunting/F0y\n");
  if (!a) return 0;
  harmonic_sets(*a, "hunting");
  analysis::HuntingCase hc = analysis::load_hunting_case(a->case_path, a->sets);
  if (!start.empty()) {
    if (method == "eigen" || !second.empty()) throw Error("--start restarts a locus by continuation; not with --method eigen or --two-parameter");
    const analysis::SavedRow row = analysis::read_saved_row(start);
    const std::vector<std::string> held = analysis::restart_overrides(row, hc.model.parameter());
    if (!held.empty()) {
      a->sets.insert(a->sets.end(), held.begin(), held.end());
      hc = analysis::load_hunting_case(a->case_path, a->sets);
    }
    hc.options.start = analysis::restart_point(row, hc.model);
  }
  const auto claim = claim_output(*a);
  const model::Model& m = hc.model;
  analysis::HuntingOptions& o = hc.options;
  o.quiet = a->quiet;
  if (method != "continuation" && method != "eigen")
    throw Error("--method '" + method + "' must be continuation or eigen");
  if (o.harmonics && (method == "eigen" || !second.empty() || a->vm.count("ipopt")))
    throw Error("--harmonics traces the locus by continuation; --method eigen, --two-parameter and --ipopt use the DF");
  if (!second.empty()) return two_parameter(hc, *a, second, range);
  const core::BranchRecord r = method == "eigen" ? analysis::eigen_hunting(m, o, steps) : analysis::trace_hunting(m, o);
  io::Json extra = io::Json::object().set("provenance", provenance(*a, m));
  if (a->vm.count("ipopt")) {
    const analysis::CriticalPoint c = analysis::ipopt_critical(m, o);
    if (!o.quiet) std::cerr << "hunting: Ipopt critical " << m.parameter() << ": " << (c.ok ? fmt(c.p) : c.status) << "\n";
    extra.set("ipopt_critical", critical_json(c, r.result("nonlinear_critical_speed")->unit));
  }
  io::write_record(r, a->out_dir, extra);
  std::cout << "wrote " << a->out_dir << "/branch.csv, summary.json and locus.svg (" << r.rows.size() << " rows)\n";
  const core::Scalar* critical = r.result("nonlinear_critical_speed");
  if (critical->value) return 0;
  if (critical->note.rfind("not found: ", 0) == 0) {  // cycles, but the locus ends without a fold
    std::cerr << "dfcont hunting: no nonlinear critical speed: " << critical->note.substr(11) << "\n";
    return 1;
  }
  std::cerr << "dfcont hunting: no limit cycle found;";
  for (const auto& b : r.branches) std::cerr << " branch " << b.id << " (" << b.description << "): " << b.stop_reason << ";";
  std::cerr << "\n";
  return 1;
}

}  // namespace dfcont::cli
