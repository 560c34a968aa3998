#pragma once
// Named parameters: the values a model is evaluated at, and the names problems give their
// unknowns. The continuation parameter is a name, never an index into the unknown vector.
#include <string>
#include <vector>

namespace dfcont::core {

struct Parameter {
  std::string name;
  double value = 0.0;
  std::string unit;         // "ft/s", "lb", "" for dimensionless
  std::string description;  // one line
};

// An ordered set of named parameters; names are unique.
class ParameterSet {
 public:
  void add(Parameter p);  // error on a duplicate name
  bool has(const std::string& name) const;
  double get(const std::string& name) const;  // error naming the known parameters
  void set(const std::string& name, double value);
  const Parameter& at(const std::string& name) const;
  const std::vector<Parameter>& all() const { return list_; }
  std::string names() const;  // "a, b, c", for messages

 private:
  const Parameter* find(const std::string& name) const;
  std::vector<Parameter> list_;
};

// A path through parameter space in time: name(t) = start + rate t (a speed ramp).
struct ParameterPath {
  std::string name;
  double start = 0.0, rate = 0.0;
  double at(double t) const { return start + rate * t; }
};

// What each unknown of a problem is: its name and unit, looked up by name.
struct Unknown {
  std::string name, unit;
};
class Layout {
 public:
  Layout() = default;
  explicit Layout(std::vector<Unknown> u) : list_(std::move(u)) {}
  void add(std::string name, std::string unit) { list_.push_back({std::move(name), std::move(unit)}); }
  int size() const { return static_cast<int>(list_.size()); }
  const Unknown& operator[](int i) const { return list_[static_cast<std::size_t>(i)]; }
  int find(const std::string& name) const;   // -1 when absent
  int index(const std::string& name) const;  // error naming the layout when absent

 private:
  std::vector<Unknown> list_;
};

}  // namespace dfcont::core
