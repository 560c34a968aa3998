#include "dfcont/io/table.hpp"
#include "dfcont/io/text.hpp"

#include <algorithm>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "dfcont/error.hpp"

namespace dfcont::io {

namespace {
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(trim(item));
  return out;
}
}  // namespace

const std::vector<std::string>& Table::text_column(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return text[i];
  throw Error(source + ": no column '" + name + "'");
}

const std::vector<double>& Table::column(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return columns[i];
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  throw Error(source + ": no column '" + name + "' (columns: " + known + ")");
}

Table read_table(const std::string& path, const std::vector<std::string>& text_columns) {
  const auto bytes = read_file(path, kMaxTableBytes, path + " (a table file)");
  if (!bytes) throw Error(path + ": cannot open table file");
  std::istringstream in(*bytes);
  Table t;
  t.source = path;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string s = trim(line);
    if (s.empty() || s[0] == '#') continue;
    const auto cells = split(s);
    if (t.names.empty()) {
      t.names = cells;
      t.columns.assign(cells.size(), {});
      t.text.assign(cells.size(), {});
      continue;
    }
    if (cells.size() != t.names.size())
      throw Error(path + ":" + std::to_string(lineno) + ": expected " + std::to_string(t.names.size()) +
                  " values, found " + std::to_string(cells.size()));
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (std::find(text_columns.begin(), text_columns.end(), t.names[i]) != text_columns.end()) {
        t.text[i].push_back(cells[i]);
        continue;
      }
      double v = 0.0;
      if (!parse_double(cells[i], v))
        throw Error(path + ":" + std::to_string(lineno) + ": column '" + t.names[i] + "' value '" + shown(cells[i]) +
                    "' is not a number");
      if (!std::isfinite(v))
        throw Error(path + ":" + std::to_string(lineno) + ": column '" + t.names[i] + "' value '" + shown(cells[i]) +
                    "' is not finite");
      t.columns[i].push_back(v);
    }
  }
  if (t.names.empty()) throw Error(path + ": empty table (no header line)");
  return t;
}

}  // namespace dfcont::io
