// dfcont keys CASE: every key the case's model and sections accept, with its value or default.
#include <boost/program_options.hpp>
#include <iostream>

#include "dfcont/analysis/case.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"

namespace dfcont::cli {

namespace po = boost::program_options;

int run_keys(const std::vector<std::string>& args) {
  po::options_description opts("dfcont keys CASE [options]");
  std::vector<std::string> sets;
  opts.add_options()("help", "this text")("set", po::value(&sets)->composing(), "override a case key first");
  std::string case_path;
  const auto vm = parse_args(args, opts, "case", case_path);
  if (print_help(vm, opts, "Lists every key the case's model and sections read, as the case gives it or\n"
                         "with the default used (marked), in the case file's INI form, each with its unit\n"
                         "and meaning as a comment.\n"
                         "Example: dfcont keys cases/wheelset_deadband.ini\n")) return 0;
  if (case_path.empty()) throw Error("no CASE file given (see dfcont keys --help)");
  std::string section;
  for (const auto& k : analysis::case_key_docs(case_path, sets)) {
    // A study's [set] keys are base-case keys with dots of their own ("set.wheelset.W").
    const auto dot = k.key.rfind("set.", 0) == 0 ? k.key.find('.') : k.key.rfind('.');
    const std::string s = dot == std::string::npos ? "" : k.key.substr(0, dot);
    if (s != section) std::cout << (section.empty() ? "" : "\n") << "[" << s << "]\n", section = s;
    std::string note = k.is_default ? "default" : "";
    const std::string what = k.unit.empty() || k.unit == "-" ? k.meaning : k.unit + ", " + k.meaning;
    if (!what.empty()) note += (note.empty() ? "" : "; ") + what;
    std::cout << k.key.substr(dot + 1) << " = " << k.value << (note.empty() ? "" : "    # " + note) << "\n";
  }
  return 0;
}

}  // namespace dfcont::cli
