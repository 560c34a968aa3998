#pragma once
// Numeric CSV tables: a header line of column names, '#' comments, one row per line.
#include <string>
#include <vector>

namespace dfcont::io {

struct Table {
  std::string source;  // file path, for messages
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  // Column by name; throws naming the file and the known columns.
  const std::vector<double>& column(const std::string& name) const;
};

// Reads a table; every malformed line, non-number or NaN is an error naming file and line.
Table read_table(const std::string& path);

}  // namespace dfcont::io
