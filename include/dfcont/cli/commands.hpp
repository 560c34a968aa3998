#pragma once
// CLI subcommands. Each takes its own arguments (after the subcommand name) and
// returns the process exit code; user errors are dfcont::Error, printed by main.
#include <boost/program_options.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "dfcont/io/output.hpp"
#include "dfcont/model/model.hpp"

namespace dfcont::cli {

struct Command {
  std::string name;
  std::string summary;
  std::function<int(const std::vector<std::string>& args)> run;
};

const std::vector<Command>& commands();

// Parses a subcommand's options plus one positional argument stored in `positional`.
boost::program_options::variables_map parse_args(const std::vector<std::string>& args,
                                                 const boost::program_options::options_description& opts,
                                                 const std::string& positional_name, std::string& positional);
// Same, with any number of positional arguments.
boost::program_options::variables_map parse_args(const std::vector<std::string>& args,
                                                 const boost::program_options::options_description& opts,
                                                 const std::string& positional_name, std::vector<std::string>& positionals);

// --help: prints the options, then `text` (what the command writes, an example); true when asked.
bool print_help(const boost::program_options::variables_map& vm, const boost::program_options::options_description& opts,
                const std::string& text);

// What every CASE command shares: the case path, --set overrides, --out, --quiet.
struct CaseArgs {
  std::string case_path, out_dir;
  std::string command_line;  // as typed, for the output directory's stamp
  std::vector<std::string> sets;
  bool quiet = false;
  bool force_large = false;  // --force-large, also passed to the case as run.force_large = true
  boost::program_options::variables_map vm;
};
// Adds --help, --set, --out and --quiet to `own`, parses, and prints `own` with `help_tail`
// for --help (then returns nothing). A missing CASE is an error naming the command.
std::optional<CaseArgs> parse_case_args(const std::string& command, const std::vector<std::string>& args,
                                        boost::program_options::options_description& own, const std::string& help_tail);

// Claims the output directory once the case has been read (so bad input is reported as such):
// a directory another command line wrote is never silently replaced.
[[nodiscard]] io::OutputClaim claim_output(const CaseArgs& a);

// --harmonics H and --samples N (harmonic balance instead of the first-harmonic DF); after
// parsing, harmonic_sets() turns them into SECTION.harmonics / SECTION.samples overrides.
void add_harmonic_options(boost::program_options::options_description& own);
void harmonic_sets(CaseArgs& a, const std::string& section);

// What produced a result, for summary.json: the case file, its overrides, the resolved data files.
io::Json provenance(const CaseArgs& a, const model::Model& m);

int run_df(const std::vector<std::string>& args);
int run_hunting(const std::vector<std::string>& args);
int run_conicity(const std::vector<std::string>& args);
int run_geometry(const std::vector<std::string>& args);
int run_study(const std::vector<std::string>& args);
int run_optimize(const std::vector<std::string>& args);
int run_forced(const std::vector<std::string>& args);
int run_simulate(const std::vector<std::string>& args);
int run_random(const std::vector<std::string>& args);
int run_validate(const std::vector<std::string>& args);
int run_keys(const std::vector<std::string>& args);
int run_shoot(const std::vector<std::string>& args);
int run_plot(const std::vector<std::string>& args);

// STEM for a case file path/STEM.ini.
std::string case_stem(const std::string& case_path);
// out/COMMAND/STEM: each command's results in their own place.
std::string default_out_dir(const std::string& command, const std::string& case_path);

// Entry point shared by main() and the CLI tests: argv without the program name.
int dispatch(const std::vector<std::string>& args);

}  // namespace dfcont::cli
