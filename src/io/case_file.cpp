#include "dfcont/io/case_file.hpp"
#include "dfcont/io/text.hpp"

#include <algorithm>
#include <boost/program_options.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

#include "dfcont/error.hpp"

namespace dfcont::io {

namespace po = boost::program_options;

namespace {
// Control bytes (a NUL would silently cut a number) are refused wherever a value comes from.
void reject_control(const std::string& where, const std::string& key, const std::string& value) {
  const std::size_t in_key = control_byte(key), in_value = in_key ? 0 : control_byte(value);
  if (in_key || in_value)
    throw Error(where + ": key '" + shown(key) + "' = '" + shown(value) + "' has a control byte (at character " +
                std::to_string(in_key ? in_key : in_value) + ")");
}
std::string key_name(const std::string& full) {
  const auto dot = full.rfind('.');
  return dot == std::string::npos ? full : full.substr(dot + 1);
}

}  // namespace

CaseConfig::CaseConfig(const std::string& path, const std::vector<std::string>& overrides) : path_(path) {
  if (!path.empty()) {
    if (path.find('\0') != std::string::npos) throw Error("case file " + shown(path) + ": the path has a NUL byte");
    if (std::filesystem::is_directory(path)) throw Error("case file " + path + ": is a directory, not a case file");
    const auto text = read_file(path, kMaxCaseBytes, "case file " + path);
    if (!text) throw Error("case file " + path + ": cannot open");
    std::istringstream in(*text);
    parse(in);
  }
  apply_overrides(overrides);
}

CaseConfig CaseConfig::from_text(const std::string& text, const std::string& name, const std::string& dir,
                                 const std::vector<std::string>& overrides) {
  CaseConfig c;
  c.path_ = name.empty() ? "<text>" : name;
  c.dir_ = dir.empty() ? "." : dir;
  std::istringstream in(text);
  c.parse(in);
  c.apply_overrides(overrides);
  return c;
}

void CaseConfig::parse(std::istream& in) {
  po::parsed_options parsed(nullptr);
  try {
    parsed = po::parse_config_file(in, po::options_description(), true);
  } catch (const po::error& e) {
    throw Error(where() + ": " + shown(e.what(), 240));
  }
  const std::string at = where();
  for (auto& o : parsed.options) {
    std::string value = o.value.empty() ? "" : std::move(o.value.front());
    reject_control(at, o.string_key, value);
    if (o.string_key.find('.') == std::string::npos)
      throw Error(at + ": key '" + shown(o.string_key) + "' is outside any [section]");
    if (!values_.emplace(o.string_key, std::move(value)).second)
      throw Error(at + ": key '" + shown(o.string_key) + "' is given twice");
    order_.push_back(o.string_key);
  }
}

void CaseConfig::apply_overrides(const std::vector<std::string>& overrides) {
  for (const auto& ov : overrides) {
    const auto eq = ov.find('=');
    if (eq == std::string::npos || eq == 0) throw Error("--set '" + shown(ov) + "': expected key=value");
    const std::string key = ov.substr(0, eq), value = ov.substr(eq + 1);
    reject_control("--set", key, value);
    if (key.find('.') != std::string::npos) {
      values_[key] = value;  // a full key not in the file is checked by finish()
      if (std::find(order_.begin(), order_.end(), key) == order_.end()) order_.push_back(key);
      overridden_.insert(key);
      continue;
    }
    std::vector<std::string> matches;
    for (const auto& k : order_)
      if (key_name(k) == key) matches.push_back(k);
    if (matches.size() > 1) {
      std::string list;
      for (const auto& m : matches) list += (list.empty() ? "" : ", ") + m;
      throw Error("--set " + key + ": ambiguous, matches " + list + " (use section.key)");
    }
    if (matches.size() == 1) {
      values_[matches[0]] = value;
      overridden_.insert(matches[0]);
    } else {
      bare_[key] = value;
    }
  }
}

std::string CaseConfig::where() const { return path_.empty() ? "command line" : "case file " + path_; }

std::string CaseConfig::dir() const {
  if (dir_) return *dir_;
  if (path_.empty()) return "";
  const std::string d = std::filesystem::path(path_).parent_path().string();
  return d.empty() ? "." : d;
}

std::optional<std::string> CaseConfig::lookup(const std::string& key) {
  taken_.insert(key);
  auto it = values_.find(key);
  if (it != values_.end()) return it->second;
  const std::string bare = key_name(key);
  auto b = bare_.find(bare);
  if (b == bare_.end()) return std::nullopt;
  auto prev = bare_taken_.find(bare);
  if (prev != bare_taken_.end() && prev->second != key)
    throw Error("--set " + bare + ": ambiguous, matches " + prev->second + " and " + key + " (use section.key)");
  bare_taken_[bare] = key;
  return b->second;
}

double CaseConfig::num(const std::string& key, std::optional<double> def) {
  const auto v = lookup(key);
  if (!v) {
    if (def) return defaulted(key, fmt(*def)), *def;
    throw Error(where() + ": missing key '" + key + "'");
  }
  double d = 0.0;
  if (!parse_double(*v, d)) throw Error(where() + ": key '" + key + "' = '" + shown(*v) + "' is not a number");
  if (!std::isfinite(d)) throw Error(where() + ": key '" + key + "' = '" + shown(*v) + "' is not a finite number");
  return d;
}

int CaseConfig::integer(const std::string& key, std::optional<int> def) {
  const double d = num(key, def ? std::optional<double>(*def) : std::nullopt);
  if (d != std::floor(d) || std::fabs(d) > 1e9)
    throw Error(where() + ": key '" + key + "' = " + fmt(d) + " must be a whole number");
  return static_cast<int>(d);
}

std::string CaseConfig::text(const std::string& key, std::optional<std::string> def) {
  const auto v = lookup(key);
  if (v) return *v;
  if (def) return defaulted(key, *def), *def;
  throw Error(where() + ": missing key '" + key + "'");
}

bool CaseConfig::flag(const std::string& key, std::optional<bool> def) {
  const auto v = lookup(key);
  if (!v) {
    if (def) return defaulted(key, *def ? "true" : "false"), *def;
    throw Error(where() + ": missing key '" + key + "'");
  }
  if (const auto b = parse_flag(*v)) return *b;
  throw Error(where() + ": key '" + key + "' = '" + shown(*v) + "' must be true or false");
}

std::vector<double> parse_number_list(const std::string& text, const std::string& what) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    double d = 0.0;
    if (!parse_double(item, d) || !std::isfinite(d))
      throw Error(what + " = '" + shown(text) + "': item '" + shown(item) + "' is not a finite number");
    out.push_back(d);
  }
  if (out.empty() || (!text.empty() && text.back() == ','))
    throw Error(what + " = '" + shown(text) + "': an empty item is not a number");
  return out;
}

std::vector<double> CaseConfig::list(const std::string& key, std::optional<std::vector<double>> def) {
  const auto v = lookup(key);
  if (!v) {
    if (def) {
      std::string t;
      for (double x : *def) t += (t.empty() ? "" : ", ") + fmt(x);
      return defaulted(key, t.empty() ? "(none)" : t), *def;
    }
    throw Error(where() + ": missing key '" + key + "'");
  }
  return parse_number_list(*v, where() + ": key '" + key + "'");
}

std::string CaseConfig::choice(const std::string& key, const std::vector<std::string>& allowed,
                               std::optional<std::string> def) {
  const std::string v = text(key, def);
  if (std::find(allowed.begin(), allowed.end(), v) != allowed.end()) return v;
  std::string set;
  for (std::size_t i = 0; i < allowed.size(); ++i)
    set += (i == 0 ? "" : i + 1 == allowed.size() ? " or " : ", ") + allowed[i];
  throw Error(where() + ": key '" + key + "' = '" + shown(v) + "' must be " + set);
}

std::vector<std::string> CaseConfig::sections(const std::string& prefix) const {
  std::vector<std::string> out;
  for (const auto& k : order_) {
    const auto dot = k.rfind('.');
    const std::string_view s = dot == std::string::npos ? std::string_view() : std::string_view(k).substr(0, dot);
    if (s.starts_with(prefix) && std::find(out.begin(), out.end(), s) == out.end()) out.emplace_back(s);
  }
  return out;
}

const std::vector<std::size_t>& CaseConfig::keys_of(const std::string& section) const {
  for (; order_indexed_ < order_.size(); ++order_indexed_) {
    const std::string& k = order_[order_indexed_];
    const auto dot = k.rfind('.');
    by_section_[dot == std::string::npos ? std::string() : k.substr(0, dot)].push_back(order_indexed_);
  }
  static const std::vector<std::size_t> none;
  const auto it = by_section_.find(section);
  return it == by_section_.end() ? none : it->second;
}

std::map<std::string, std::string> CaseConfig::take_section(const std::string& section) {
  std::map<std::string, std::string> out;
  for (std::size_t i : keys_of(section)) {
    const std::string& k = order_[i];
    taken_.insert(k);
    out[key_name(k)] = values_.at(k);
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> CaseConfig::take_section_in_order(const std::string& section) {
  std::vector<std::pair<std::string, std::string>> out;
  const std::string prefix = section + ".";
  for (const auto& k : order_)
    if (k.rfind(prefix, 0) == 0) {
      taken_.insert(k);
      out.emplace_back(k.substr(prefix.size()), values_.at(k));
    }
  return out;
}

void CaseConfig::require(bool ok, const std::string& key, double value, const std::string& what) const {
  if (!ok) throw Error(where() + ": key '" + key + "' = " + fmt(value) + " " + what);
}

void CaseConfig::require_affordable(const std::string& key, double value, double estimate, double limit,
                                    const std::string& units) {
  if (estimate <= limit) return;
  if (flag(kForceLarge, false)) return;
  char about[32];
  std::snprintf(about, sizeof about, "%.3g", estimate);
  throw Error(where() + ": key '" + key + "' = " + fmt(value) + " asks for about " + about + " " + units +
              ", above the limit of " + fmt(limit) + "; give --force-large (or " + kForceLarge +
              " = true) to run it anyway");
}

void CaseConfig::defaulted(const std::string& key, const std::string& value) { defaults_.emplace(key, value); }

std::vector<CaseConfig::KeyUse> CaseConfig::uses() const {
  std::vector<KeyUse> out;
  for (const auto& k : taken_) {
    const auto v = values_.find(k);
    const auto d = defaults_.find(k);
    if (v != values_.end()) out.push_back({k, v->second, false});
    else if (d != defaults_.end()) out.push_back({k, d->second, true});
  }
  return out;
}

void CaseConfig::finish() const {
  // Suggestions come from the keys the readers asked for (given or not): exactly the keys
  // accepted. Listed only for the message: a case with no unknown key never builds them.
  auto asked = [&] { return std::vector<std::string>(taken_.begin(), taken_.end()); };
  auto bare_asked = [&] {
    std::vector<std::string> b;
    for (const auto& k : taken_) b.push_back(key_name(k));
    return b;
  };
  // run.force_large is asked for only when a size is above its limit; checked here otherwise.
  if (const auto f = values_.find(kForceLarge); f != values_.end() && !parse_flag(f->second))
    throw Error(where() + ": key '" + kForceLarge + "' = '" + shown(f->second) + "' must be true or false");
  for (const auto& k : order_)
    if (!taken_.count(k) && k != kForceLarge)
      throw Error(where() + ": unknown key '" + shown(k) + "'" + (overridden_.count(k) ? " (from --set)" : "") +
                  did_you_mean(k, asked()));
  for (const auto& [k, v] : bare_)
    if (!bare_taken_.count(k))
      throw Error("--set " + shown(k) + "=" + shown(v) + ": unknown key" + did_you_mean(k, bare_asked()));
}

}  // namespace dfcont::io
