#include "dfcont/io/text.hpp"

#include <cstdio>
#include <cstdlib>

namespace dfcont::io {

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

std::string shown(const std::string& s) {
  constexpr std::size_t kMax = 80;
  std::string out;
  for (std::size_t i = 0; i < s.size() && i < kMax; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (s.size() > kMax) out += "... (" + std::to_string(s.size()) + " bytes)";
  return out;
}

std::size_t control_byte(const std::string& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if ((c < 0x20 && c != '\t') || c == 0x7f) return i + 1;
  }
  return 0;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

}  // namespace dfcont::io
