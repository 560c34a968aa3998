#include "dfcont/models/expressions.hpp"

#include <muParser.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string_view>

#include "dfcont/error.hpp"
#include "dfcont/io/text.hpp"

namespace dfcont::models {

namespace {
using io::trim;

}  // namespace

KeyLocator::KeyLocator(const std::string& path) : path_(path) {
  // One read and views into it: a vehicle case has hundreds of lines, and copies of each line
  // and its parts were a twentieth of the whole load.
  const std::string text = io::read_file(path, io::kMaxCaseBytes, "case file " + path).value_or("");
  std::string section;
  std::size_t at = 0;
  for (int no = 1; at < text.size(); ++no) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string_view t = io::trim_view(std::string_view(text).substr(at, end - at));
    at = end + 1;
    if (t.empty() || t[0] == '#' || t[0] == ';') continue;
    if (t[0] == '[') {
      const auto close = t.find(']');
      section = std::string(io::trim_view(t.substr(1, close == std::string_view::npos ? std::string_view::npos : close - 1)));
      sections_.emplace(section, no);
      continue;
    }
    const auto eq = t.find('=');
    if (eq == std::string_view::npos) continue;
    const auto hash = t.find('#', eq);
    const std::string_view comment = hash == std::string_view::npos ? std::string_view() : io::trim_view(t.substr(hash + 1));
    std::string key = section.empty() ? std::string() : section + ".";
    key += io::trim_view(t.substr(0, eq));
    lines_[std::move(key)] = {no, std::string(comment)};
  }
}

std::string KeyLocator::where_section(const std::string& section) const {
  const auto it = sections_.find(section);
  if (it == sections_.end()) return "command line: [" + section + "]";
  return "case file " + path_ + " line " + std::to_string(it->second) + ": [" + section + "]";
}

std::string KeyLocator::where(const std::string& key) const {
  const auto it = lines_.find(key);
  if (it == lines_.end()) return "command line: key '" + key + "'";
  // Built in one buffer: every compiled expression keeps its own.
  const std::string line = std::to_string(it->second.first);
  std::string w;
  w.reserve(path_.size() + line.size() + key.size() + 24);
  w.append("case file ").append(path_).append(" line ").append(line).append(": key '").append(key).append("'");
  return w;
}

std::string KeyLocator::comment(const std::string& key) const {
  const auto it = lines_.find(key);
  return it == lines_.end() ? "" : it->second.second;
}

void SymbolTable::declare(const std::string& name, const std::string& kind, const std::string& where) {
  if (!io::is_name(name)) throw Error(where + ": the name '" + io::shown(name) + "' is not a name (letters, digits and '_', starting with a letter)");
  if (slots_.count(name))
    throw Error(where + ": the name '" + name + "' is already a " + kinds_.at(name) + " of this model");
  slots_[name] = 0.0;
  kinds_[name] = kind;
}

double& SymbolTable::slot(const std::string& name) { return slots_.at(name); }
const std::string& SymbolTable::kind(const std::string& name) const { return kinds_.at(name); }

std::string SymbolTable::names(const std::string& kind) const {
  std::string out;
  for (const auto& [n, k] : kinds_)
    if (k == kind) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string SymbolTable::closest(const std::string& name) const {
  std::vector<std::string> all;
  for (const auto& [n, k] : kinds_) all.push_back(n);
  return io::closest(name, all);
}

// A compiled text, shared by every expression with the same text (the four wheelsets of a car
// repeat theirs). Numbers and bare names are read directly: muParser's parse costs tens of
// microseconds per expression, its evaluation tens of nanoseconds.
struct CompiledExpression {
  double constant = 0.0;
  const double* symbol = nullptr;
  std::unique_ptr<mu::Parser> parser;
  std::vector<std::string> uses;
  std::vector<double*> slots;  // of `uses`, in the same order
  double eval() const { return parser ? parser->Eval() : symbol ? *symbol : constant; }
};

namespace {

std::shared_ptr<CompiledExpression> compile(SymbolTable& table, const std::string& text,
                                            const std::function<void(const std::string&)>& fail) {
  auto c = std::make_shared<CompiledExpression>();
  const std::string t = trim(text);
  double v = 0.0;
  if (io::parse_double(t, v) && std::isfinite(v)) {
    c->constant = v;
    return c;
  }
  auto declared = [&](const std::string& name) {
    if (!table.has(name)) {
      const std::string near = table.closest(name);
      fail("uses '" + name + "', which is not defined" + (near.empty() ? "" : " (did you mean '" + near + "'?)"));
    }
  };
  if (io::is_name(t)) {
    declared(t);
    c->symbol = &table.slot(t);
    c->uses = {t};
    c->slots = {&table.slot(t)};
    return c;
  }
  // Copied from one parser built once: muParser's constructor registers its functions and
  // operators one by one, which costs as much as parsing the expression (20 vs 9 us measured).
  static const mu::Parser prototype;
  c->parser = std::make_unique<mu::Parser>(prototype);
  // Names are bound as the parser meets them (one parse); an unknown one stops it.
  struct Binding {
    SymbolTable* table;
    std::string unknown;
  } bind{&table, ""};
  c->parser->SetVarFactory(
      [](const char* name, void* data) -> double* {
        auto* b = static_cast<Binding*>(data);
        if (!b->table->has(name)) {
          b->unknown = name;
          throw mu::Parser::exception_type("unknown name");
        }
        return &b->table->slot(name);
      },
      &bind);
  try {
    c->parser->SetExpr(text);
    c->parser->Eval();  // full syntax check now, not at first use
  } catch (const mu::Parser::exception_type& e) {
    if (!bind.unknown.empty()) declared(bind.unknown);
    fail("is not an expression: " + e.GetMsg());
  }
  for (const auto& kv : c->parser->GetVar()) c->uses.push_back(kv.first), c->slots.push_back(kv.second);
  return c;
}
}  // namespace

Expression::Expression(SymbolTable& table, const std::string& text, const std::string& where) : text_(text), where_(where) {
  auto fail = [&](const std::string& why) { throw Error(where + " = '" + io::shown(text) + "' " + why); };
  if (trim(text).empty()) fail("is empty");
  auto& cached = table.cache_[trim(text)];
  if (!cached) cached = compile(table, text, fail);
  impl_ = cached;
  uses_ = impl_->uses;
}

Expression::~Expression() = default;

const std::vector<double*>& Expression::slots() const { return impl_->slots; }

double Expression::value() const {
  double v = 0.0;
  try {
    v = impl_->eval();
  } catch (const mu::Parser::exception_type& e) {
    throw Error(where_ + " = '" + io::shown(text_) + "': " + e.GetMsg());
  }
  if (!std::isfinite(v))
    throw Error(where_ + " = '" + io::shown(text_) + "' is not finite (" + fmt(v) + ": a division by zero or a domain error)");
  return v;
}

ParameterTable::ParameterTable(io::CaseConfig& cfg, const KeyLocator& keys, SymbolTable& table) {
  const auto given = cfg.take_section("parameters");
  std::map<std::string, std::string> texts;
  for (const auto& [name, text] : given) {
    const std::string where = keys.where("parameters." + name);
    table.declare(name, "parameter", where);
    const std::string t = trim(text);
    double v = 0.0;
    if (io::parse_double(t, v)) {
      if (!std::isfinite(v)) throw Error(where + " = '" + io::shown(t) + "' is not finite");
      const std::string comment = keys.comment("parameters." + name);
      const std::string unit = comment.substr(0, comment.find_first_of(",;"));
      base_.add({name, v, trim(unit), comment});
      table.slot(name) = v;
    } else {
      texts[name] = t;
    }
  }
  // Compile every derived parameter, then order them so each follows what it reads.
  std::map<std::string, std::unique_ptr<Expression>> compiled;
  for (const auto& [name, t] : texts)
    compiled[name] = std::make_unique<Expression>(table, t, keys.where("parameters." + name));
  std::set<std::string> done, active;
  std::function<void(const std::string&)> visit = [&](const std::string& name) {
    if (done.count(name) || !compiled.count(name)) return;
    if (active.count(name)) {
      const Expression& e = *compiled.at(name);
      throw Error(e.where() + " = '" + io::shown(e.text()) + "' depends on itself (a cycle through '" + name + "')");
    }
    active.insert(name);
    for (const auto& u : compiled.at(name)->uses()) {
      if (table.kind(u) != "parameter")
        throw Error(compiled.at(name)->where() + " = '" + io::shown(compiled.at(name)->text()) + "' uses the " +
                    table.kind(u) + " '" + u + "' (a parameter is made of parameters only)");
      visit(u);
    }
    active.erase(name);
    done.insert(name);
    derived_.emplace_back(name, std::move(compiled.at(name)));
  };
  for (const auto& [name, t] : texts) visit(name);
}

void ParameterTable::evaluate(const core::ParameterSet& values, SymbolTable& table) const {
  for (const auto& p : base_.all()) table.slot(p.name) = values.get(p.name);
  for (const auto& [name, e] : derived_) table.slot(name) = e->value();
}

std::vector<double> combination(const Expression& e, SymbolTable& table, const std::vector<std::string>& dofs,
                                const std::vector<std::string>& inputs, std::vector<double>* input_part) {
  auto fail = [&](const std::string& why) { throw Error(e.where() + " = '" + io::shown(e.text()) + "' " + why); };
  // Symbols that may enter: the DOFs, then (when asked for) the inputs; j indexes both in turn.
  const std::size_t nd = dofs.size(), total = nd + (input_part ? inputs.size() : 0);
  auto name = [&](std::size_t j) -> const std::string& { return j < nd ? dofs[j] : inputs[j - nd]; };
  auto index = [&](const std::string& u) {
    for (std::size_t j = 0; j < total; ++j)
      if (name(j) == u) return j;
    return total;
  };
  // Only the DOFs and inputs the text reads can have a nonzero coefficient: evaluate those alone,
  // through the slots the compiled text holds (assembly runs this for every connection, five
  // times). Scratch kept per thread: a few hundred calls per model.
  thread_local std::vector<std::size_t> used;
  thread_local std::vector<double*> slot;
  used.clear(), slot.clear();
  for (std::size_t i = 0; i < e.uses().size(); ++i) {
    const std::string& u = e.uses()[i];
    const std::size_t j = index(u);
    if (j == total) {
      if (table.kind(u) != "parameter") fail("uses the " + table.kind(u) + " '" + u + "', which cannot enter here");
      continue;
    }
    used.push_back(j), slot.push_back(e.slots()[i]);  // uses() names each symbol once
  }
  for (double* v : slot) *v = 0.0;
  if (std::abs(e.value()) > 0.0) fail("has a constant term (" + fmt(e.value()) + "): it must be a linear combination of DOFs");
  std::vector<double> coef(total, 0.0);
  double scale = 0.0;
  for (std::size_t i = 0; i < used.size(); ++i) {
    *slot[i] = 1.0;
    coef[used[i]] = e.value();
    *slot[i] = 0.0;
    scale = std::max(scale, std::abs(coef[used[i]]));
  }
  // Linear: the value at a generic point equals the combination of the coefficients.
  double expect = 0.0;
  for (std::size_t i = 0; i < used.size(); ++i) {
    const double r = 0.5 + 0.37 * static_cast<double>(used[i] + 1);
    *slot[i] = r;
    expect += coef[used[i]] * r;
  }
  const double got = e.value();
  for (double* v : slot) *v = 0.0;
  if (std::abs(got - expect) > 1e-9 * (scale * static_cast<double>(used.size()) + 1e-300))
    fail("is not linear in the DOFs and inputs (a product, power or function of them)");
  if (scale == 0.0) fail("is zero for every DOF: the combination names no DOF or input with a nonzero coefficient");
  if (input_part) input_part->assign(coef.begin() + static_cast<long>(dofs.size()), coef.end());
  coef.resize(dofs.size());
  return coef;
}

}  // namespace dfcont::models
