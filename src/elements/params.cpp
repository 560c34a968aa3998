#include "dfcont/elements/params.hpp"
#include "dfcont/io/text.hpp"

#include <cmath>
#include <cstdlib>

#include "dfcont/error.hpp"

namespace dfcont::elements {

namespace {
bool parse_number(const std::string& s, double& out) { return io::parse_double(s, out); }

std::string known_list(const std::vector<ParamSpec>& specs) {
  std::string s;
  for (const auto& p : specs) s += (s.empty() ? "" : ", ") + p.name;
  return s;
}
}  // namespace

Params::Params(std::string owner, const std::vector<ParamSpec>& specs,
               const std::map<std::string, std::string>& given)
    : owner_(std::move(owner)) {
  for (const auto& [key, value] : given) {
    bool known = false;
    for (const auto& p : specs) known = known || p.name == key;
    if (!known) throw Error(owner_ + ": unknown parameter '" + key + "' (known: " + known_list(specs) + ")");
  }
  for (const auto& p : specs) {
    auto it = given.find(p.name);
    const std::string value = it != given.end() ? it->second : p.default_value;
    text_[p.name] = value;
    if (p.domain == Domain::text) continue;  // empty text means "use the documented default"
    if (value.empty()) throw Error(owner_ + ": parameter '" + p.name + "' is required (" + p.help + ")");
    double v = 0.0;
    if (!parse_number(value, v)) throw Error(owner_ + ": parameter '" + p.name + "' = '" + io::shown(value) + "' is not a number");
    if (!std::isfinite(v)) throw Error(owner_ + ": parameter '" + p.name + "' = " + io::shown(value) + " is not a finite number");
    if (p.domain == Domain::positive && !(v > 0.0))
      throw Error(owner_ + ": parameter '" + p.name + "' = " + io::shown(value) + " must be > 0");
    if (p.domain == Domain::nonnegative && !(v >= 0.0))
      throw Error(owner_ + ": parameter '" + p.name + "' = " + io::shown(value) + " must be >= 0");
    num_[p.name] = v;
  }
}

double Params::num(const std::string& name) const {
  auto it = num_.find(name);
  if (it == num_.end()) throw Error(owner_ + ": internal: numeric parameter '" + name + "' not declared");
  return it->second;
}

const std::string& Params::text(const std::string& name) const {
  auto it = text_.find(name);
  if (it == text_.end()) throw Error(owner_ + ": internal: parameter '" + name + "' not declared");
  return it->second;
}

void Params::fail(const std::string& name, const std::string& why) const {
  throw Error(owner_ + ": parameter '" + name + "' = " + text(name) + ": " + why);
}

}  // namespace dfcont::elements
