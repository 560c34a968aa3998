#pragma once
// What produced a result, for every summary.json: dfcont's version and build commit, the command
// line (or Python call), the case (file path, or the name a case given as text goes by) with the
// FNV-1a hash of its bytes, the overrides, the data files the model read, and the date (UTC).
#include <optional>
#include <string>
#include <vector>

#include "dfcont/io/output.hpp"

namespace dfcont::io {

struct Source {
  std::string command_line;
  std::string case_path;             // a file, or a name for case_text
  std::optional<std::string> case_text;  // the case given as text (hashed instead of the file)
  std::vector<std::string> overrides;
};

Json provenance(const Source& s, const std::vector<std::string>& data_files);
// FNV-1a (64 bit) of bytes, in hex: identifies the exact case a result came from.
std::string fnv1a64(const std::string& bytes);
std::string build_commit();

}  // namespace dfcont::io
