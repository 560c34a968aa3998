#include <string>
#include <vector>

#include "dfcont/cli/commands.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return dfcont::cli::dispatch(args);
}
