// dfcont random CASE: random response by statistical linearization (both solvers) and PSDs.
#include <boost/program_options.hpp>
#include <cmath>
#include <iostream>

#include "dfcont/analysis/case.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/record_writer.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;

int run_random(const std::vector<std::string>& args) {
  po::options_description opts("dfcont random CASE [options]");
  std::string sweep;
  opts.add_options()("sweep", po::value(&sweep),
                     "LOW,HIGH: continue the fixed point in the model parameter (its unit, e.g. ft/s); writes DIR/sweep.csv");
  const auto a = parse_case_args("random", args, opts,
                                 "Writes DIR/summary.json, DIR/psd.csv and DIR/psd.svg.\n"
                                 "Example: dfcont random cases/wheelset_random.ini --set class=6\n");
  if (!a) return 0;
  analysis::Case c = analysis::load_case(a->case_path, a->sets);
  const auto claim = claim_output(*a);
  analysis::require_section(c, a->case_path, "random");
  c.random->quiet = a->quiet;
  const model::Model& m = c.model;
  std::vector<double> range;
  if (!sweep.empty()) {
    range = io::parse_number_list(sweep, "--sweep");
    if (range.size() != 2 || !(range[0] > 0.0 && range[1] > range[0]))
      throw Error("--sweep '" + sweep + "' must be LOW,HIGH with 0 < LOW < HIGH (" + m.parameter() + ")");
  }
  if (!a->quiet) std::cerr << "random: solving the statistical-linearization fixed point\n";
  const analysis::RandomResult r = analysis::random_response(m, *c.random);
  const io::Json prov = io::Json::object().set("provenance", provenance(*a, m));
  io::write_record(analysis::random_record(m, *c.random, r), a->out_dir, prov);
  if (!sweep.empty()) {
    const core::BranchRecord b = analysis::random_branch(m, *c.random, range[0], range[1]);
    io::write_record(b, a->out_dir, prov);
    std::cout << "wrote " << a->out_dir << "/sweep.csv, sweep.json and sweep.svg (" << b.rows.size() << " rows)\n";
  }
  const auto& fd = r.frequency;
  std::cout << "wrote " << a->out_dir << "/summary.json, psd.csv and psd.svg (";
  if (fd.substitution_from >= 0)
    std::cout << fd.substitution_from << " Newton iterations, then " << fd.iterations - fd.substitution_from
              << " of substitution: Newton stalled)\n";
  else
    std::cout << fd.iterations << (c.random->substitution ? " substitution" : " Newton") << " iterations)\n";
  if (r.lyapunov_run && !r.lyapunov.converged) {
    std::cerr << "dfcont random: the Lyapunov solver did not converge (" << r.lyapunov.why
              << "); the frequency-domain results are written, the cross-check is missing\n";
    return 1;
  }
  return 0;
}

}  // namespace dfcont::cli
