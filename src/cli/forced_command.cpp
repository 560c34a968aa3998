// dfcont forced CASE: forced-response branches with jump resonances, and the fold curve.
#include <boost/program_options.hpp>
#include <iostream>

#include "dfcont/analysis/forced.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/record_writer.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;

int run_forced(const std::vector<std::string>& args) {
  po::options_description opts("dfcont forced CASE [options]");
  std::string sweep;
  opts.add_options()("sweep", po::value(&sweep), "frequency | amplitude (overrides forced.sweep)")(
      "two-parameter", "trace the fold curve in (frequency, input amplitude) and its cusp");
  add_harmonic_options(opts);
  auto a = parse_case_args("forced", args, opts,
                                 "Writes DIR/branch.csv, DIR/summary.json and DIR/response.svg;\n"
                                 "with --two-parameter DIR/folds.csv, DIR/summary.json and DIR/folds.svg.\n"
                                 "Example: dfcont forced cases/duffing_hardening.ini --set amplitude=0.2,0.5\n");
  if (!a) return 0;
  harmonic_sets(*a, "forced");
  std::vector<std::string> sets = a->sets;
  if (!sweep.empty()) sets.push_back("forced.sweep=" + sweep);
  analysis::ForcedCase fc = analysis::load_forced_case(a->case_path, sets);
  const auto claim = claim_output(*a);
  fc.options.quiet = a->quiet;
  const bool two = a->vm.count("two-parameter") > 0;
  const core::BranchRecord r = two ? analysis::fold_curve(fc.model, fc.options) : analysis::trace_forced(fc.model, fc.options);
  io::write_record(r, a->out_dir, io::Json::object().set("provenance", provenance(*a, fc.model)));
  std::cout << "wrote " << a->out_dir << "/" << r.table << ".csv, summary.json and " << r.plot_file << ".svg ("
            << r.rows.size() << " rows, " << r.specials.size() << " special points)\n";
  return r.rows.empty() ? 1 : 0;
}

}  // namespace dfcont::cli
