// dfcont optimize CASE: the best nonlinear critical speed over named parameters, by Ipopt on the
// fold surface of the hunting locus.
#include <boost/program_options.hpp>
#include <iostream>

#include "dfcont/analysis/case.hpp"
#include "dfcont/analysis/design.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/record_writer.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;

namespace {

std::string joined(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (const auto& e : v) s += (s.empty() ? "" : sep) + e;
  return s;
}

// The case's [optimize] settings with the command line's in their place.
analysis::DesignOptions design_options(const analysis::Case& c, const CaseArgs& a, const std::vector<std::string>& vary,
                                       const std::vector<std::string>& cons) {
  analysis::DesignOptions d = c.design.value_or(analysis::DesignOptions{});
  const bool mx = a.vm.count("maximize"), mn = a.vm.count("minimize");
  if (mx && mn) throw Error("--maximize and --minimize: give one");
  if (mx || mn) {
    d.maximize = mx;
    d.objective = a.vm[mx ? "maximize" : "minimize"].as<std::string>();
  }
  if (!vary.empty()) d.vary = analysis::parse_vary_list(joined(vary, ","), "--vary");
  if (!cons.empty()) d.constraints = analysis::parse_constraint_list(joined(cons, ";"), "--constraint");
  if (a.vm.count("tol")) d.tol = a.vm["tol"].as<double>();
  if (!(d.tol > 0 && d.tol < 1)) throw Error("--tol " + fmt(d.tol) + " must be in (0, 1)");
  d.quiet = a.quiet;
  return d;
}

}  // namespace

int run_optimize(const std::vector<std::string>& args) {
  po::options_description opts("dfcont optimize CASE [options]");
  std::vector<std::string> vary, cons;
  opts.add_options()("maximize", po::value<std::string>(), "OBJECTIVE: nonlinear_critical_speed (the default goal)")(
      "minimize", po::value<std::string>(), "OBJECTIVE: the same, minimised")(
      "vary", po::value(&vary)->composing(), "NAME=[LO,HI]: a model parameter Ipopt moves within [LO, HI] (repeat for more)")(
      "constraint", po::value(&cons)->composing(),
      "'EXPR <= V', 'EXPR >= V' or 'LO <= EXPR <= HI': EXPR of model parameters and the fold's results "
      "(amplitude, frequency_hz, amp_DOF...) (repeat for more)")(
      "tol", po::value<double>(), "Ipopt's tolerance (default [optimize] tol, 1e-8)");
  auto a = parse_case_args("optimize", args, opts,
                           "Replaces the case's [optimize] vary and constraints when given.\n"
                           "Writes DIR/iterations.csv (Ipopt's iterates), DIR/summary.json (optimum, KKT residuals,\n"
                           "the locus retraced at the optimum) and DIR/iterations.svg.\n"
                           "Example: dfcont optimize cases/wheelset_deadband.ini --vary K_psi=[50000,300000] "
                           "--vary K_y=[5000,40000] --constraint 'frequency_hz <= 3'\n");
  if (!a) return 0;
  const analysis::Case c = analysis::load_case(a->case_path, a->sets);
  analysis::require_section(c, a->case_path, "hunting");
  const analysis::DesignOptions d = design_options(c, *a, vary, cons);
  // Computed before the output directory is claimed: a bad parameter name or constraint (found
  // only once the fold problem exists) leaves no directory behind, and the run takes a second.
  const core::BranchRecord r = analysis::optimize_design(c.model, *c.hunting, d);
  const auto claim = claim_output(*a);
  io::write_record(r, a->out_dir, io::Json::object().set("provenance", provenance(*a, c.model)));
  const std::string status = r.result("status")->note;
  const auto* v = r.result("nonlinear_critical_speed");
  std::cout << "wrote " << a->out_dir << "/iterations.csv, summary.json and iterations.svg; " << status;
  if (v->value) std::cout << "; nonlinear critical speed " << fmt(*v->value, v->unit);
  std::cout << "\n";
  return status.rfind("ok", 0) == 0 ? 0 : 1;
}

}  // namespace dfcont::cli
