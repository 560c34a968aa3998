#pragma once
// Numeric CSV tables: a header line of column names, '#' comments, one row per line.
#include <string>
#include <vector>

namespace dfcont::io {

struct Table {
  std::string source;  // file path, for messages
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;      // empty for a text column
  std::vector<std::vector<std::string>> text;    // the cells of text columns (empty for numeric ones)
  // Column by name; throws naming the file and the known columns.
  const std::vector<double>& column(const std::string& name) const;
  const std::vector<std::string>& text_column(const std::string& name) const;
};

// Reads a table; every malformed line, non-number or NaN is an error naming file and line.
// Columns named in `text_columns` (e.g. a branch table's "label") keep their cells as text.
Table read_table(const std::string& path, const std::vector<std::string>& text_columns = {});

}  // namespace dfcont::io
