#include "dfcont/io/text.hpp"

#include "dfcont/error.hpp"

#include <algorithm>
#include <cctype>
#include <vector>

#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace dfcont::io {

std::optional<bool> parse_flag(const std::string& s) {
  if (s == "true" || s == "yes" || s == "on" || s == "1") return true;
  if (s == "false" || s == "no" || s == "off" || s == "0") return false;
  return std::nullopt;
}

bool parse_double(const std::string& s, double& out) {
  const char* begin = s.c_str();
  const char* last = begin + s.size();
  while (begin < last && (*begin == ' ' || *begin == '\t')) ++begin;
  if (begin == last) return false;
  char* end = nullptr;
  out = std::strtod(begin, &end);
  if (end == begin) return false;
  while (end < last && (*end == ' ' || *end == '\t')) ++end;
  return end == last;
}

namespace {
// Length of the well-formed UTF-8 sequence at s[i], 0 when the bytes there are not one.
std::size_t utf8_length(const std::string& s, std::size_t i) {
  const unsigned char c = static_cast<unsigned char>(s[i]);
  const std::size_t n = c >= 0xf0 && c <= 0xf4 ? 4 : c >= 0xe0 ? 3 : c >= 0xc2 && c < 0xe0 ? 2 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  if (c == 0xc2 && static_cast<unsigned char>(s[i + 1]) < 0xa0) return 0;  // C1 controls
  for (std::size_t k = 1; k < n; ++k)
    if ((static_cast<unsigned char>(s[i + k]) & 0xc0) != 0x80) return 0;
  return n;
}

void escape(std::string& out, unsigned char c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "\\x%02x", c);
  out += buf;
}
}  // namespace

// Control bytes and bytes outside well-formed UTF-8 (a binary file's 0x9b is a terminal's CSI)
// are escaped, so a message never drives the terminal.
std::string shown(const std::string& s, std::size_t kMax) {
  std::string out;
  for (std::size_t i = 0; i < s.size() && i < kMax;) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7f) {
      escape(out, c);
      ++i;
    } else if (c < 0x80) {
      out += static_cast<char>(c);
      ++i;
    } else if (const std::size_t n = utf8_length(s, i); n > 0) {
      out.append(s, i, n);
      i += n;
    } else {
      escape(out, c);
      ++i;
    }
  }
  if (s.size() > kMax) out += "... (" + std::to_string(s.size()) + " bytes)";
  return out;
}

std::optional<std::string> read_file(const std::string& path, std::size_t max_bytes, const std::string& label) {
  // The OS would open the path cut at the NUL: another file than the one named.
  if (path.find('\0') != std::string::npos) throw Error(shown(label) + ": the path has a NUL byte");
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::string out;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    out.append(buf, static_cast<std::size_t>(in.gcount()));
    if (out.size() > max_bytes) throw Error(label + ": larger than " + std::to_string(max_bytes >> 20) + " MiB");
  }
  return out;
}

std::size_t control_byte(const std::string& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if ((c < 0x20 && c != '\t') || c == 0x7f) return i + 1;
  }
  return 0;
}

namespace {
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}
}  // namespace

std::string closest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    if (c == word) continue;
    const std::size_t e = edit_distance(word, c);
    if (e < d) d = e, best = c;
  }
  return best;
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string c = closest(word, candidates);
  return c.empty() ? "" : " (did you mean '" + c + "'?)";
}

bool is_name(const std::string& s) {
  return !s.empty() && std::isalpha(static_cast<unsigned char>(s[0])) &&
         std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

std::string_view trim_view(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::string trim(const std::string& s) { return std::string(trim_view(s)); }

std::vector<std::string> unit_list(const std::string& text, std::size_t n, const std::string& where) {
  std::vector<std::string> u;
  if (trim(text).empty()) return std::vector<std::string>(n, "");
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    u.push_back(trim(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (u.size() == 1) return std::vector<std::string>(n, u.front());
  if (u.size() != n)
    throw Error(where + " has " + std::to_string(u.size()) + " units for " + std::to_string(n) +
                " items (give one for all or one each)");
  return u;
}

}  // namespace dfcont::io
