#pragma once
// CLI subcommands. Each takes its own arguments (after the subcommand name) and
// returns the process exit code; user errors are dfcont::Error, printed by main.
#include <functional>
#include <string>
#include <vector>

namespace dfcont::cli {

struct Command {
  std::string name;
  std::string summary;
  std::function<int(const std::vector<std::string>& args)> run;
};

const std::vector<Command>& commands();

int run_df(const std::vector<std::string>& args);
int run_hunting(const std::vector<std::string>& args);

// Entry point shared by main() and the CLI tests: argv without the program name.
int dispatch(const std::vector<std::string>& args);

}  // namespace dfcont::cli
