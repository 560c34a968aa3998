#include "dfcont/io/provenance.hpp"
#include "dfcont/io/text.hpp"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>

namespace dfcont::io {

// build_commit() is generated at build time (cmake/commit.cmake).

std::string fnv1a64(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (char c : bytes) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  char b[20];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

namespace {
std::string file_bytes(const std::string& path) { return read_file(path, kMaxTableBytes, path).value_or(""); }

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}
}  // namespace

Json provenance(const Source& s, const std::vector<std::string>& data_files) {
  Json sets = Json::array(), files = Json::array();
  for (const auto& o : s.overrides) sets.push(o);
  for (const auto& f : data_files) files.push(f);
  return Json::object()
      .set("version", DFCONT_VERSION)
      .set("build_commit", build_commit())
      .set("command_line", s.command_line)
      .set("case", s.case_path)
      .set("case_fnv1a64", fnv1a64(s.case_text ? *s.case_text : file_bytes(s.case_path)))
      .set("overrides", sets)
      .set("data_files", files)
      .set("date_utc", utc_now());
}

}  // namespace dfcont::io
