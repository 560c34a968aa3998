#include <string>
#include <vector>

#include "dfcont/cli/commands.hpp"
#include "dfcont/io/output.hpp"

int main(int argc, char** argv) {
  dfcont::io::install_signal_cleanup();
  std::vector<std::string> args(argv + 1, argv + argc);
  return dfcont::cli::dispatch(args);
}
