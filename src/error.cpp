#include "dfcont/error.hpp"

#include <charconv>
#include <cmath>

namespace dfcont {

std::string fmt(double v) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string fmt(double v, const std::string& unit) { return unit.empty() ? fmt(v) : fmt(v) + " " + unit; }

void require_finite(double v, const std::string& who, const std::string& name) {
  if (std::isfinite(v)) return;
  std::string msg = who;  // built by append: GCC 12 warns falsely (-Wrestrict) on the '+' chain here
  msg.append(": parameter '").append(name).append("' = ").append(fmt(v)).append(" is not a finite number");
  throw Error(msg);
}

}  // namespace dfcont
