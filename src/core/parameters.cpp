#include "dfcont/core/parameters.hpp"

#include "dfcont/error.hpp"

namespace dfcont::core {

const Parameter* ParameterSet::find(const std::string& name) const {
  for (const auto& p : list_)
    if (p.name == name) return &p;
  return nullptr;
}

void ParameterSet::add(Parameter p) {
  if (find(p.name)) throw Error("parameter '" + p.name + "' is defined twice");
  list_.push_back(std::move(p));
}

bool ParameterSet::has(const std::string& name) const { return find(name) != nullptr; }

const Parameter& ParameterSet::at(const std::string& name) const {
  if (const Parameter* p = find(name)) return *p;
  throw Error("unknown parameter '" + name + "' (known: " + names() + ")");
}

double ParameterSet::get(const std::string& name) const { return at(name).value; }

void ParameterSet::set(const std::string& name, double value) { const_cast<Parameter&>(at(name)).value = value; }

std::string ParameterSet::names() const {
  std::string s;
  for (const auto& p : list_) s += (s.empty() ? "" : ", ") + p.name;
  return s.empty() ? "none" : s;
}

int Layout::find(const std::string& name) const {
  for (std::size_t i = 0; i < list_.size(); ++i)
    if (list_[i].name == name) return static_cast<int>(i);
  return -1;
}

int Layout::index(const std::string& name) const {
  const int i = find(name);
  if (i >= 0) return i;
  std::string known;
  for (const auto& u : list_) known += (known.empty() ? "" : ", ") + u.name;
  throw Error("the problem has no unknown '" + name + "' (unknowns: " + known + ")");
}

}  // namespace dfcont::core
