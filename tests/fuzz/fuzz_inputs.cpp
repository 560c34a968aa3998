// libFuzzer targets for the input languages besides the case loader (fuzz_case.cpp), one binary
// each, chosen by DFCONT_FUZZ_TARGET: a study file (its grid, derived expressions and templates),
// a point table read as a table and as a wheel and a rail profile, and the CLI's argument vector.
// A dfcont::Error is the expected answer to bad input; anything else (a crash, a sanitizer
// report, another exception escaping) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "dfcont/analysis/study.hpp"
#include "dfcont/cli/commands.hpp"
#include "dfcont/error.hpp"
#include "dfcont/geometry/profile.hpp"
#include "dfcont/io/case_file.hpp"
#include "dfcont/io/table.hpp"

namespace {
std::string scratch_file(const char* ext) {
  return "/tmp/dfcont_fuzz_" + std::to_string(::getpid()) + ext;
}
void write(const std::string& path, const std::uint8_t* data, std::size_t size) {
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
}

// A study file as text beside the shipped cases (its base and lookup resolve there).
void study(const std::string& text) {
  dfcont::io::CaseConfig cfg = dfcont::io::CaseConfig::from_text(text, "fuzz_study.ini", DFCONT_SOURCE_DIR "/cases", {});
  const dfcont::analysis::Study s = dfcont::analysis::read_study(cfg);
  cfg.finish();
  (void)dfcont::analysis::study_points(s);
}

void table(const std::uint8_t* data, std::size_t size) {
  const std::string p = scratch_file(".csv");
  write(p, data, size);
  (void)dfcont::io::read_table(p, {"label"});
  for (bool rail : {false, true}) {
    try {
      (void)dfcont::geometry::read_profile(p, {rail, !rail}, rail);
    } catch (const dfcont::Error&) {
    }
  }
}

// One argument per line; the output always goes to a directory that cannot be made, so a command
// that parses its options is refused before it computes or writes anything.
void argv(const std::string& text) {
  std::vector<std::string> args;
  std::string cur;
  for (char c : text) {
    if (c == '\n') args.push_back(cur), cur.clear();
    else cur += c;
  }
  if (!cur.empty()) args.push_back(cur);
  if (args.size() > 64) return;
  for (auto& a : args)
    if (a.rfind("cases/", 0) == 0) a = DFCONT_SOURCE_DIR "/" + a;
  args.push_back("--out");
  args.push_back("/proc/dfcont_fuzz/never");
  (void)dfcont::cli::dispatch(args);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 20000) return 0;  // inputs are small; long ones only slow the search
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
#if DFCONT_FUZZ_TARGET == 1
    study(text);
#elif DFCONT_FUZZ_TARGET == 2
    table(data, size);
#elif DFCONT_FUZZ_TARGET == 3
    argv(text);
#else
#error "DFCONT_FUZZ_TARGET: 1 study, 2 table, 3 argv"
#endif
  } catch (const dfcont::Error&) {
  }
  return 0;
}
