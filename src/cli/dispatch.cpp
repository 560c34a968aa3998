#include <boost/program_options.hpp>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <exception>
#include <iostream>
#include <optional>

#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/case_file.hpp"
#include "dfcont/io/output.hpp"
#include "dfcont/io/provenance.hpp"
#include "dfcont/io/text.hpp"

namespace dfcont::cli {

std::string case_stem(const std::string& case_path) {
  std::string stem = case_path.substr(case_path.find_last_of('/') + 1);
  return stem.substr(0, stem.find_last_of('.'));
}

std::string default_out_dir(const std::string& command, const std::string& case_path) {
  return "out/" + command + "/" + case_stem(case_path);
}

const std::vector<Command>& commands() {
  static const std::vector<Command> list = {
      {"df", "tabulate an element's describing functions (SIDF, bias, Gaussian) to CSV + SVG", run_df},
      {"hunting", "hunting loci: limit-cycle amplitude versus speed by continuation, folds, stability", run_hunting},
      {"forced", "forced response versus frequency or input amplitude: jump resonances, fold curve, cusp", run_forced},
      {"random", "random response by statistical linearization: Lyapunov and frequency domain, PSDs", run_random},
      {"simulate", "time integration of the model's exact nonlinear equations (CVODE, switching events)", run_simulate},
      {"shoot", "exact periodic orbits by shooting, continued from the DF branch: Floquet multipliers, folds", run_shoot},
      {"validate", "DF results against simulation: points along a branch, ramp-down, frequency sweeps", run_validate},
      {"keys", "every key a case's model and sections accept, with its value or default", run_keys},
      {"plot", "several result directories on one figure (loci, responses, PSDs), a colour each", run_plot},
      {"conicity", "equivalent conicity after EN 15302 from a rolling-radius-difference table", run_conicity},
      {"geometry", "wheel/rail contact geometry from profiles: dr, contact angles, roll, conicity, DFs", run_geometry},
      {"study", "one analysis over a grid of parameter values, in parallel: result table and families of curves", run_study},
      {"optimize", "the best nonlinear critical speed over model parameters (Ipopt on the hunting fold surface)", run_optimize},
  };
  return list;
}

namespace {
// Parses with the positional arguments in `hidden`; abbreviations are not accepted (--ipop must
// not run as --ipopt) and a misspelling gets a suggestion.
boost::program_options::variables_map store_args(const std::vector<std::string>& args,
                                                 const boost::program_options::options_description& opts,
                                                 const boost::program_options::options_description& hidden,
                                                 const boost::program_options::positional_options_description& pos) {
  namespace po = boost::program_options;
  po::options_description all;
  all.add(opts).add(hidden);
  po::variables_map vm;
  const int style = po::command_line_style::default_style & ~po::command_line_style::allow_guessing;
  try {
    po::store(po::command_line_parser(args).options(all).positional(pos).style(style).run(), vm);
  } catch (const po::unknown_option& e) {
    std::vector<std::string> names;
    for (const auto& o : opts.options()) names.push_back("--" + o->long_name());
    throw Error("unknown option '" + e.get_option_name() + "'" + io::did_you_mean(e.get_option_name(), names));
  }
  po::notify(vm);
  return vm;
}
}  // namespace

boost::program_options::variables_map parse_args(const std::vector<std::string>& args,
                                                 const boost::program_options::options_description& opts,
                                                 const std::string& positional_name, std::string& positional) {
  namespace po = boost::program_options;
  po::options_description hidden;
  hidden.add_options()(positional_name.c_str(), po::value(&positional));
  po::positional_options_description pos;
  pos.add(positional_name.c_str(), 1);
  return store_args(args, opts, hidden, pos);
}

boost::program_options::variables_map parse_args(const std::vector<std::string>& args,
                                                 const boost::program_options::options_description& opts,
                                                 const std::string& positional_name, std::vector<std::string>& positionals) {
  namespace po = boost::program_options;
  po::options_description hidden;
  hidden.add_options()(positional_name.c_str(), po::value(&positionals)->composing());
  po::positional_options_description pos;
  pos.add(positional_name.c_str(), -1);
  return store_args(args, opts, hidden, pos);
}

std::optional<CaseArgs> parse_case_args(const std::string& command, const std::vector<std::string>& args,
                                        boost::program_options::options_description& own, const std::string& help_tail) {
  namespace po = boost::program_options;
  CaseArgs a;
  own.add_options()("help", "this text")("set", po::value(&a.sets)->composing(),
                                         "override a case key: section.key=value or key=value")(
      "out", po::value(&a.out_dir), "output directory (default out/COMMAND/CASE; never one another command line wrote)")(
      "parameter", po::value<std::string>(), "NAME: continue this base parameter of a vehicle model (sets model.parameter)")(
      "quiet", "no progress on stderr")(
      "force-large", "run sizes above the work and memory limits (the refusal gives the estimate)");
  a.vm = parse_args(args, own, "case", a.case_path);
  if (a.vm.count("help")) {
    std::cout << own << "\n" << help_tail;
    return std::nullopt;
  }
  if (a.case_path.empty()) throw Error("no CASE file given (see dfcont " + command + " --help)");
  a.quiet = a.vm.count("quiet") > 0;
  a.force_large = a.vm.count("force-large") > 0;
  if (a.force_large) a.sets.push_back(std::string(io::CaseConfig::kForceLarge) + "=true");
  if (a.vm.count("parameter")) a.sets.push_back("model.parameter=" + a.vm["parameter"].as<std::string>());
  if (a.out_dir.empty()) a.out_dir = default_out_dir(command, a.case_path);
  io::check_writable(a.out_dir);  // before the computation, not after it
  a.command_line = "dfcont " + command;
  for (const auto& s : args)
    if (s != "--quiet") a.command_line += " " + s;
  return a;
}

bool print_help(const boost::program_options::variables_map& vm, const boost::program_options::options_description& opts,
                const std::string& text) {
  if (!vm.count("help")) return false;
  std::cout << opts << "\n" << text;
  return true;
}

io::OutputClaim claim_output(const CaseArgs& a) { return io::claim_output_dir(a.out_dir, a.command_line); }

void add_harmonic_options(boost::program_options::options_description& own) {
  namespace po = boost::program_options;
  own.add_options()("harmonics", po::value<int>(),
                    "H: harmonic balance with a bias and H harmonics per DOF, Hill stability (0: the DF)")(
      "samples", po::value<int>(), "N: AFT samples per period (default: aliasing-free for polynomial laws, else 512)");
}

void harmonic_sets(CaseArgs& a, const std::string& section) {
  for (const char* k : {"harmonics", "samples"})
    if (a.vm.count(k)) a.sets.push_back(section + "." + k + "=" + std::to_string(a.vm[k].as<int>()));
}

io::Json provenance(const CaseArgs& a, const model::Model& m) {
  return io::provenance({a.command_line, a.case_path, std::nullopt, a.sets}, m.data_files);
}

namespace {
void usage(std::ostream& os) {
  os << "dfcont " << DFCONT_VERSION
     << " - describing-function analysis of nonlinear rail-vehicle dynamics\n\n"
        "usage: dfcont COMMAND [options]   (dfcont COMMAND --help for its options)\n\ncommands:\n";
  for (const auto& c : commands()) os << "  " << c.name << std::string(10 - c.name.size(), ' ') << c.summary << "\n";
  os << "\noptions:\n  --help     this text\n  --version  print the version\n";
}
}  // namespace

int dispatch(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    usage(args.empty() ? std::cerr : std::cout);
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version") {
    std::cout << "dfcont " << DFCONT_VERSION << "\n";
    return 0;
  }
  for (const auto& c : commands()) {
    if (c.name != args[0]) continue;
    try {
      return c.run(std::vector<std::string>(args.begin() + 1, args.end()));
    } catch (const dfcont::NothingFound& e) {
      std::cerr << "dfcont " << c.name << ": " << e.what() << "\n";
      return 1;
    } catch (const dfcont::Error& e) {
      std::cerr << "dfcont " << c.name << ": error: " << e.what() << "\n";
      return 2;
    } catch (const boost::program_options::error& e) {
      std::cerr << "dfcont " << c.name << ": error: " << e.what() << " (see dfcont " << c.name << " --help)\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "dfcont " << c.name << ": internal error: " << e.what() << "\n";
      return 3;
    }
  }
  std::vector<std::string> names;
  for (const auto& c : commands()) names.push_back(c.name);
  std::cerr << "dfcont: unknown command '" << args[0] << "'" << io::did_you_mean(args[0], names) << "\n\n";
  usage(std::cerr);
  return 2;
}

}  // namespace dfcont::cli
