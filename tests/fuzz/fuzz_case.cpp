// libFuzzer target for the case loader: any bytes as a case file, then the model built from it
// and one residual of each analysis it has. A dfcont::Error is the expected answer to bad input;
// anything else (a crash, a sanitizer report, another exception) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "dfcont/analysis/case.hpp"
#include "dfcont/error.hpp"
#include "dfcont/problems/limit_cycle.hpp"

namespace {
std::string path() {
  static const std::string p = "/tmp/dfcont_fuzz_" + std::to_string(::getpid()) + ".ini";
  return p;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 20000) return 0;  // case files are small; long inputs only slow the search
  if (std::FILE* f = std::fopen(path().c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    const dfcont::analysis::Case c = dfcont::analysis::load_case(path());
    const dfcont::problems::LimitCycle lc(c.model, 0);
    Eigen::VectorXd x = Eigen::VectorXd::Ones(lc.dim()), F;
    lc.residual(x, F);
  } catch (const dfcont::Error&) {
  }
  return 0;
}
