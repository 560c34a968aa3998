#include "dfcont/models/matrix_model.hpp"

#include <algorithm>
#include <set>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "dfcont/elements/catalog.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/text.hpp"

namespace dfcont::models {

using model::Affine;

namespace {

using io::trim;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(trim(item));
  if (!s.empty() && s.back() == sep) out.push_back("");
  return out;
}

// Recursive-descent reader of  term (('+'|'-') term)*,  term = factor (('*'|'/') factor)*,
// factor = number | parameter. Each term's net power of the parameter must be -1, 0 or 1.
class AffineReader {
 public:
  AffineReader(const std::string& t, const std::string& p, const std::string& where)
      : s_(t), p_(p), where_(where) {}

  Affine read() {
    Affine a(0.0, 0.0, 0.0);
    skip();
    if (i_ == s_.size()) fail("is empty");
    bool first = true;
    while (i_ < s_.size()) {
      double sign = 1.0;
      if (s_[i_] == '+' || s_[i_] == '-') {
        sign = s_[i_] == '-' ? -1.0 : 1.0;
        ++i_;
      } else if (!first) {
        fail("expects '+' or '-' at position " + std::to_string(i_ + 1));
      }
      first = false;
      add_term(a, sign);
      skip();
    }
    return a;
  }

 private:
  void add_term(Affine& a, double sign) {
    double coef = sign;
    int power = 0;
    char op = '*';
    for (;;) {
      skip();
      const auto [v, pw] = factor();
      coef = op == '*' ? coef * v : coef / v;
      power += op == '*' ? pw : -pw;
      skip();
      if (i_ < s_.size() && (s_[i_] == '*' || s_[i_] == '/')) op = s_[i_++];
      else break;
    }
    if (!std::isfinite(coef)) fail("has a term that is not finite");
    if (power == 0) a.c0 += coef;
    else if (power == 1) a.cp += coef;
    else if (power == -1) a.cinv += coef;
    else fail("has a term in " + p_ + "^" + std::to_string(power) + " (only " + p_ + " and 1/" + p_ + " are allowed)");
  }

  std::pair<double, int> factor() {
    if (i_ < s_.size() && (std::isdigit(static_cast<unsigned char>(s_[i_])) || s_[i_] == '.')) {
      const char* begin = s_.c_str() + i_;
      char* end = nullptr;
      const double v = std::strtod(begin, &end);
      if (end == begin) fail("has a malformed number at position " + std::to_string(i_ + 1));
      i_ += static_cast<std::size_t>(end - begin);
      return {v, 0};
    }
    std::size_t j = i_;
    while (j < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[j])) || s_[j] == '_')) ++j;
    const std::string name = s_.substr(i_, j - i_);
    if (name.empty()) fail("expects a number or '" + p_ + "' at position " + std::to_string(i_ + 1));
    if (name != p_) fail("uses '" + name + "', but the only symbol allowed is the parameter '" + p_ + "'");
    i_ = j;
    return {1.0, 1};
  }

  void skip() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t')) ++i_;
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw Error(where_ + " = '" + io::shown(s_) + "' " + why);
  }

  const std::string& s_;
  const std::string& p_;
  const std::string& where_;
  std::size_t i_ = 0;
};

model::AffineVector read_vector(const std::string& text, std::size_t n, const std::string& p,
                                const std::string& where) {
  const auto items = split(text, ',');
  if (items.size() != n)
    throw Error(where + " = '" + io::shown(text) + "' has " + std::to_string(items.size()) + " entries, " +
                std::to_string(n) + " expected");
  model::AffineVector v;
  for (std::size_t j = 0; j < n; ++j)
    v.push_back(parse_affine(items[j], p, where + " entry " + std::to_string(j + 1)));
  return v;
}

// n rows of `cols` entries (square matrices: cols = n).
model::AffineMatrix read_matrix(io::CaseConfig& cfg, const std::string& key, std::size_t n, const std::string& p,
                                bool required, std::size_t cols) {
  const std::string where = cfg.where() + ": key '" + key + "'";
  const std::string text = required ? cfg.text(key) : cfg.text(key, "");
  if (text.empty()) return model::AffineMatrix(n, model::AffineVector(cols));
  const auto rows = split(text, ';');
  if (rows.size() != n)
    throw Error(where + " has " + std::to_string(rows.size()) + " rows (separated by ';'), the model has " +
                std::to_string(n) + " degrees of freedom");
  model::AffineMatrix m;
  for (std::size_t i = 0; i < n; ++i)
    m.push_back(read_vector(rows[i], cols, p, where + " row " + std::to_string(i + 1)));
  return m;
}

// `files` collects the resolved data files the element reads.
model::ElementTerm read_element(io::CaseConfig& cfg, const std::string& section, std::size_t n, std::size_t ni,
                                const std::string& p, std::vector<std::string>& files) {
  auto keys = cfg.take_section(section);
  const std::string name = section.substr(std::string("element.").size());
  const std::string where = cfg.where() + ": [" + section + "]";
  auto pop = [&](const std::string& k, const std::string& def) -> std::string {
    auto it = keys.find(k);
    if (it == keys.end()) {
      if (def.empty()) throw Error(where + ": missing key '" + k + "'");
      return def;
    }
    std::string v = it->second;
    keys.erase(it);
    return v;
  };
  std::string zeros;
  for (std::size_t j = 0; j < n; ++j) zeros += j ? ", 0" : "0";
  const std::string kind = pop("kind", "");
  model::ElementTerm t;
  t.c = read_vector(pop("c", zeros), n, p, where + " key 'c'");
  t.d = read_vector(pop("d", zeros), n, p, where + " key 'd'");
  t.b = read_vector(pop("b", ""), n, p, where + " key 'b'");
  if (ni > 0) {
    std::string none;
    for (std::size_t j = 0; j < ni; ++j) none += j ? ", 0" : "0";
    t.g = read_vector(pop("g", none), ni, p, where + " key 'g'");
    t.gd = read_vector(pop("gd", none), ni, p, where + " key 'gd'");
  }
  if (keys.count("file")) {
    keys["file"] = elements::resolve_data_path(keys["file"], cfg.dir());
    files.push_back(keys["file"]);
  }
  std::set<std::string> given;
  for (const auto& [k, v] : keys) given.insert(k);
  require_element_keys(kind, given, where);
  try {
    t.element = elements::make_element(kind, name, keys);
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  return t;
}

}  // namespace

// A physical number of an element is never taken from the catalog's default value in a case
// file (K = 1, delta = 1 for a deadband would be a silent wrong model). Numbers whose default is
// the neutral value (a scale of 1, no clearance or preload) and the seed's optional auxiliary
// slope may be left out.
void require_element_keys(const std::string& kind, const std::set<std::string>& given, const std::string& where) {
  static const std::set<std::string> neutral = {"scale", "clearance", "preload", "Kbar"};
  try {
    for (const auto& spec : elements::element_info(kind).params)
      if (spec.domain != elements::Domain::text && !neutral.count(spec.name) && !given.count(spec.name))
        throw Error("missing key '" + spec.name + "' (" + spec.help + "); element parameters are not defaulted in a case file");
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
}

Affine parse_affine(const std::string& text, const std::string& parameter, const std::string& where) {
  return AffineReader(text, parameter, where).read();
}

namespace {
// A list of names (DOFs, inputs): each a word (letters, digits, '_', starting with a letter) that
// can head a CSV column and a JSON key, none twice.
std::vector<std::string> names(const io::CaseConfig& cfg, const std::string& key, const std::string& text) {
  std::vector<std::string> out;
  for (const auto& d : split(text, ',')) {
    if (!io::is_name(d))
      throw Error(cfg.where() + ": key '" + key + "' has the name '" + io::shown(d) +
                  "' (names are letters, digits and '_', starting with a letter)");
    if (std::find(out.begin(), out.end(), d) != out.end())
      throw Error(cfg.where() + ": key '" + key + "' names '" + d + "' twice");
    out.push_back(d);
  }
  return out;
}
}  // namespace

model::Model matrix_model(io::CaseConfig& cfg) {
  const std::string p = cfg.text("matrix.parameter", "V");
  if (p.empty() || !std::isalpha(static_cast<unsigned char>(p[0])))
    throw Error(cfg.where() + ": key 'matrix.parameter' = '" + p + "' must be a name (letters first)");
  const std::vector<std::string> dofs = names(cfg, "matrix.dofs", cfg.text("matrix.dofs"));
  const std::size_t n = dofs.size();
  model::Model m(cfg.text("matrix.name", "matrix"), dofs, p, cfg.text("matrix.units", "as given in the case file"));
  m.M = read_matrix(cfg, "matrix.M", n, p, true, n);
  m.C = read_matrix(cfg, "matrix.C", n, p, false, n);
  m.K = read_matrix(cfg, "matrix.K", n, p, false, n);
  // Inputs (track alignment, forces): Bu u + Bd u' on the right-hand side, lag per input.
  const std::string in_text = cfg.text("matrix.inputs", "");
  const std::vector<std::string> inputs = in_text.empty() ? std::vector<std::string>{} : names(cfg, "matrix.inputs", in_text);
  m.set_inputs(inputs);
  const std::size_t ni = inputs.size();
  m.dof_units = io::unit_list(cfg.text("matrix.dof_units", ""), n, cfg.where() + ": key 'matrix.dof_units'");
  m.input_units = io::unit_list(cfg.text("matrix.input_units", ""), ni, cfg.where() + ": key 'matrix.input_units'");
  if (ni > 0) {
    m.Bu = read_matrix(cfg, "matrix.B", n, p, true, ni);
    m.Bd = read_matrix(cfg, "matrix.Bd", n, p, false, ni);
    std::string zeros;
    for (std::size_t j = 0; j < ni; ++j) zeros += j ? ", 0" : "0";
    m.lag = read_vector(cfg.text("matrix.lag", zeros), ni, p, cfg.where() + ": key 'matrix.lag'");
  }
  for (const auto& s : cfg.sections("element.")) m.elements.push_back(read_element(cfg, s, n, ni, p, m.data_files));
  return m;
}

}  // namespace dfcont::models
