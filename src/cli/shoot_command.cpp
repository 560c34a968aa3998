// dfcont shoot CASE: exact periodic orbits of the model's hybrid ODE by shooting, continued from
// a point of the DF branch, with Floquet multipliers, folds and bifurcations.
#include <boost/program_options.hpp>
#include <iostream>

#include "dfcont/analysis/case.hpp"
#include "dfcont/analysis/shooting.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/record_writer.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;

int run_shoot(const std::vector<std::string>& args) {
  po::options_description opts("dfcont shoot CASE [options]");
  std::string analysis, derivatives;
  analysis::ShootOptions so;
  opts.add_options()("analysis", po::value(&analysis),
                     "hunting | forced (default: the case's [hunting] section, else [forced])")(
      "segments", po::value(&so.segments)->default_value(1), "shooting segments M (multiple shooting for unstable orbits)")(
      "derivatives", po::value(&derivatives)->default_value("sensitivities"),
      "monodromy from CVODES sensitivities with saltation (sensitivities) or from differences of the flow (differences)")(
      "rtol", po::value<double>(), "CVODES relative tolerance (default: [simulate] shoot_rtol, 1e-10)")(
      "max-points", po::value<int>(), "largest number of orbits per direction (default: [simulate] shoot_max_points, 300)");
  const auto a = parse_case_args("shoot", args, opts,
                                 "Writes DIR/branch.csv (parameter, period, amp_ and h1_ per DOF, stable, max_multiplier,\n"
                                 "residual), DIR/summary.json (folds, bifurcations, stop reasons) and DIR/branch.svg\n"
                                 "(the exact branch with the DF branch in grey).\n"
                                 "Example: dfcont shoot cases/wheelset_deadband.ini\n");
  if (!a) return 0;
  analysis::Case c = analysis::load_case(a->case_path, a->sets);
  so.rtol = a->vm.count("rtol") ? a->vm["rtol"].as<double>() : c.sim.shoot_rtol;
  so.steps.max_points = a->vm.count("max-points") ? a->vm["max-points"].as<int>() : c.sim.shoot_max_points;
  so.adams = c.sim.shoot_adams;
  if (analysis.empty()) analysis = c.hunting ? "hunting" : "forced";
  if (analysis != "hunting" && analysis != "forced")
    throw Error("--analysis '" + analysis + "' must be hunting or forced");
  if (derivatives == "sensitivities") so.derivatives = simulation::Derivatives::sensitivities;
  else if (derivatives == "differences") so.derivatives = simulation::Derivatives::differences;
  else throw Error("--derivatives '" + derivatives + "' must be sensitivities or differences");
  if (so.segments < 1 || so.segments > 1000) throw Error("--segments " + std::to_string(so.segments) + " must be in 1..1000");
  if (!(so.rtol >= 1e-14 && so.rtol <= 1e-4)) throw Error("--rtol " + fmt(so.rtol) + " must be in [1e-14, 1e-4]");
  if (so.steps.max_points < 2 || so.steps.max_points > 100000)
    throw Error("--max-points " + std::to_string(so.steps.max_points) + " must be in [2, 100000]");
  so.steps.check();
  so.quiet = a->quiet;
  analysis::require_section(c, a->case_path, analysis);
  const auto claim = claim_output(*a);  // only once the input is known to be good: a refused run leaves no directory
  core::BranchRecord r;
  // Exact orbits start from the DF branch, whatever method the case prefers.
  if (c.hunting) c.hunting->harmonics.reset();
  if (c.forced) c.forced->harmonics.reset();
  if (analysis == "hunting") {
    c.hunting->quiet = true;
    r = analysis::shoot_hunting(c.model, *c.hunting, analysis::trace_hunting(c.model, *c.hunting), so);
  } else {
    c.forced->quiet = true;
    r = analysis::shoot_forced(c.model, *c.forced, analysis::trace_forced(c.model, *c.forced), so);
  }
  io::write_record(r, a->out_dir, io::Json::object().set("provenance", provenance(*a, c.model)));
  std::cout << "wrote " << a->out_dir << "/branch.csv, summary.json and branch.svg (" << r.rows.size() << " rows)\n";
  for (const auto& s : r.specials)
    if (s.kind != core::SpecialKind::bound)
      std::cout << "  " << core::kind_name(s.kind) << (s.detail.empty() ? "" : " (" + s.detail + ")") << " at "
                << r.columns[0].name << " = " << fmt(r.rows[s.row].values[0]) << "\n";
  if (const auto* cs = r.result("exact_critical_speed"); cs && cs->value)
    std::cout << "  exact critical speed " << fmt(*cs->value) << " " << cs->unit << "\n";
  return r.points().empty() ? 1 : 0;
}

}  // namespace dfcont::cli
