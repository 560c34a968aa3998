#include "dfcont/models/vehicle_model.hpp"

#include <array>
#include <cmath>
#include <iostream>
#include <mutex>

#include "dfcont/elements/catalog.hpp"
#include "dfcont/error.hpp"
#include "dfcont/io/text.hpp"
#include "dfcont/models/expressions.hpp"
#include "dfcont/models/matrix_model.hpp"

namespace dfcont::models {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using ExprPtr = std::unique_ptr<Expression>;

// The model evaluated at one set of parameter values: plain numbers.
struct ElementSnap {
  std::string kind, name;
  std::map<std::string, std::string> params;
  VectorXd c, d, b, g, gd;
};
struct Snapshot {
  MatrixXd M, C, K, Bu, Bd;
  VectorXd lag;
  std::vector<ElementSnap> elements;
};

struct BodyMass {
  int dof;
  ExprPtr mass;
};
struct Mass {
  ExprPtr mass, motion;
};
struct Connection {
  std::string name, kind;
  ExprPtr z, zdot, on, k, c;
  std::vector<std::pair<std::string, ExprPtr>> numbers;  // an element's numeric parameters
  std::map<std::string, std::string> texts;             // and its text parameters (file, interp)
};
struct Wheelset {
  std::string name, geometry, interp, geometry_unit;
  bool roll_creepage = true;  // the roll rate in the lateral creepage (Figure 2-21)
  ExprPtr lateral, yaw, rail, speed, f11, f12, f22, f33, a, r0, W, delta0, lambda, a1, Delta1, flange_K, flange_delta;
};

std::vector<std::string> split_top(const std::string& s) {
  std::vector<std::string> out(1);
  int depth = 0;
  for (char ch : s) {
    depth += ch == '(' ? 1 : ch == ')' ? -1 : 0;
    if (ch == ',' && depth == 0) out.emplace_back();
    else out.back() += ch;
  }
  for (auto& t : out) t = io::trim(t);
  return out;
}

// Keys of one section, taken one by one; what is left is reported or passed on.
class Section {
 public:
  Section(io::CaseConfig& cfg, const KeyLocator& keys, std::string name)
      : keys_(keys), name_(std::move(name)), left_(cfg.take_section(name_)) {}
  std::optional<std::string> take(const std::string& key) {
    auto it = left_.find(key);
    if (it == left_.end()) return std::nullopt;
    std::string v = std::move(it->second);
    left_.erase(it);
    return v;
  }
  std::string require(const std::string& key, const std::string& what) {
    auto v = take(key);
    if (!v) throw Error(keys_.where(name_) + "]: missing key '" + key + "' (" + what + ")");
    return *v;
  }
  std::string where(const std::string& key) const { return keys_.where(name_ + "." + key); }
  const std::map<std::string, std::string>& left() const { return left_; }
  void finish() const {
    if (!left_.empty()) throw Error(where(left_.begin()->first) + ": unknown key in [" + name_ + "]");
  }
  const std::string& name() const { return name_; }

 private:
  const KeyLocator& keys_;
  std::string name_;
  std::map<std::string, std::string> left_;
};

class Definition {
 public:
  explicit Definition(io::CaseConfig& cfg);
  Snapshot assemble(const core::ParameterSet& values);
  model::Model build(const core::ParameterSet& values);

  std::string name, parameter, units;
  std::vector<std::string> files;
  core::ParameterSet base() const { return params_->base(); }

 private:
  ExprPtr expr(Section& s, const std::string& key, const std::string& what);
  ExprPtr optional_expr(Section& s, const std::string& key);
  std::optional<std::string> text_or_parameter(Section& s, const std::string& key);
  void read_bodies(io::CaseConfig& cfg);
  void read_connection(io::CaseConfig& cfg, const std::string& section);
  void read_wheelset(io::CaseConfig& cfg, const std::string& section);
  void add_connection(Snapshot& S, const Connection& c);
  void add_wheelset(Snapshot& S, const Wheelset& w);
  double roll_slope(const std::string& wheelset, const std::map<std::string, std::string>& params);

  KeyLocator keys_;
  SymbolTable table_;
  std::unique_ptr<ParameterTable> params_;
  std::vector<std::string> dofs_, inputs_, dof_units_, input_units_;
  std::vector<BodyMass> body_masses_;
  std::vector<Mass> masses_;
  std::vector<Connection> connections_;
  std::vector<Wheelset> wheelsets_;
  std::vector<ExprPtr> lags_;
  std::map<std::map<std::string, std::string>, double> roll_slopes_;  // phi'(0) per table set-up
  std::mutex mutex_;  // the compiled expressions share one symbol table
};

// A wheelset key left out takes the parameter of the same name, if there is one (so the four
// wheelsets of a car need not repeat f11 = f11, and --set f11=... stays unambiguous).
std::optional<std::string> Definition::text_or_parameter(Section& s, const std::string& key) {
  auto v = s.take(key);
  if (!v && s.name().rfind("wheelset.", 0) == 0 && table_.has(key) && table_.kind(key) == "parameter") v = key;
  return v;
}
ExprPtr Definition::expr(Section& s, const std::string& key, const std::string& what) {
  auto v = text_or_parameter(s, key);
  if (!v) v = s.require(key, what);
  return std::make_unique<Expression>(table_, *v, s.where(key));
}
ExprPtr Definition::optional_expr(Section& s, const std::string& key) {
  auto v = text_or_parameter(s, key);
  return v ? std::make_unique<Expression>(table_, *v, s.where(key)) : nullptr;
}

Definition::Definition(io::CaseConfig& cfg) : keys_(cfg.path()) {
  name = cfg.text("model.name", "vehicle");
  units = cfg.text("model.units", "as the case file states");
  parameter = cfg.text("model.parameter", "V");
  params_ = std::make_unique<ParameterTable>(cfg, keys_, table_);
  if (!params_->base().has(parameter)) {
    const std::string near = table_.closest(parameter);
    throw Error(keys_.where("model.parameter") + " = '" + io::shown(parameter) +
                "' is not a base parameter of [parameters] (a number, not an expression)" +
                (near.empty() ? "" : "; did you mean '" + near + "'?"));
  }
  read_bodies(cfg);
  const std::string in_text = cfg.text("model.inputs", "");
  if (!in_text.empty())
    for (const auto& in : split_top(in_text)) {
      table_.declare(in, "input", keys_.where("model.inputs"));
      inputs_.push_back(in);
    }
  input_units_ = io::unit_list(cfg.text("model.input_units", ""), inputs_.size(), keys_.where("model.input_units"));
  const std::string lag_text = cfg.text("model.lag", "");
  const auto lag_items = lag_text.empty() ? std::vector<std::string>(inputs_.size(), "0") : split_top(lag_text);
  if (lag_items.size() != inputs_.size())
    throw Error(keys_.where("model.lag") + " has " + std::to_string(lag_items.size()) + " entries for " +
                std::to_string(inputs_.size()) + " inputs");
  for (const auto& l : lag_items) lags_.push_back(std::make_unique<Expression>(table_, l, keys_.where("model.lag")));
  for (const auto& s : cfg.sections("inertia.")) {
    Section sec(cfg, keys_, s);
    Mass m{expr(sec, "mass", "the mass or inertia"), expr(sec, "motion", "the combination of DOFs it moves with")};
    sec.finish();
    masses_.push_back(std::move(m));
  }
  for (const auto& s : cfg.sections("wheelset.")) read_wheelset(cfg, s);
  for (const auto& s : cfg.sections("connection.")) read_connection(cfg, s);
  if (connections_.empty() && wheelsets_.empty() && masses_.empty() && body_masses_.empty())
    throw Error(cfg.where() + ": a vehicle model needs [body.NAME] sections and connections");
}

void Definition::read_bodies(io::CaseConfig& cfg) {
  for (const auto& s : cfg.sections("body.")) {
    Section sec(cfg, keys_, s);
    const auto names = split_top(sec.require("dofs", "the body's degrees of freedom"));
    const auto masses = split_top(sec.require("mass", "one mass or inertia per DOF"));
    if (masses.size() != names.size())
      throw Error(sec.where("mass") + " has " + std::to_string(masses.size()) + " entries for " +
                  std::to_string(names.size()) + " DOFs");
    const auto body_units = io::unit_list(sec.take("units").value_or(""), names.size(), sec.where("units"));
    dof_units_.insert(dof_units_.end(), body_units.begin(), body_units.end());
    for (std::size_t j = 0; j < names.size(); ++j) {
      table_.declare(names[j], "dof", sec.where("dofs"));
      dofs_.push_back(names[j]);
      body_masses_.push_back({static_cast<int>(dofs_.size()) - 1, std::make_unique<Expression>(table_, masses[j], sec.where("mass"))});
    }
    sec.finish();
  }
  if (dofs_.empty()) throw Error(cfg.where() + ": a vehicle model needs at least one [body.NAME] with dofs");
}

void Definition::read_connection(io::CaseConfig& cfg, const std::string& section) {
  Section sec(cfg, keys_, section);
  Connection c;
  c.name = section.substr(std::string("connection.").size());
  c.kind = sec.require("kind", "linear or an element kind");
  c.z = optional_expr(sec, "z");
  c.zdot = optional_expr(sec, "zdot");
  c.on = optional_expr(sec, "on");
  if (!c.z && !c.zdot) throw Error(keys_.where(section) + "]: a connection needs 'z' (displacement) or 'zdot' (velocity)");
  if (c.kind == "linear") {
    c.k = optional_expr(sec, "k");
    c.c = optional_expr(sec, "c");
    if (!c.k && !c.c) throw Error(keys_.where(section) + "]: a linear connection needs 'k' or 'c'");
    if (c.c && !c.z) throw Error(sec.where("c") + ": damping 'c' acts on the rate of 'z'; give 'z'");
    sec.finish();
  } else {
    const auto& info = [&]() -> const elements::ElementInfo& {
      try {
        return elements::element_info(c.kind);
      } catch (const Error& e) {
        throw Error(sec.where("kind") + ": " + e.what());
      }
    }();
    std::set<std::string> given;
    for (const auto& [k, v] : sec.left()) given.insert(k);
    require_element_keys(c.kind, given, keys_.where_section(section));
    for (const auto& kv : sec.left()) {
      const std::string& k = kv.first;
      const std::string& v = kv.second;
      const auto spec = std::find_if(info.params.begin(), info.params.end(), [&](const auto& p) { return p.name == k; });
      if (spec == info.params.end()) throw Error(sec.where(k) + ": not a parameter of element kind '" + c.kind + "'");
      if (spec->domain == elements::Domain::text) {
        c.texts[k] = k == "file" ? elements::resolve_data_path(v, cfg.dir()) : v;
        if (k == "file") files.push_back(c.texts[k]);
      } else {
        c.numbers.emplace_back(k, std::make_unique<Expression>(table_, v, sec.where(k)));
      }
    }
  }
  connections_.push_back(std::move(c));
}

void Definition::read_wheelset(io::CaseConfig& cfg, const std::string& section) {
  Section sec(cfg, keys_, section);
  Wheelset w;
  w.name = section.substr(std::string("wheelset.").size());
  w.lateral = expr(sec, "lateral", "the wheelset's lateral displacement as a combination of DOFs");
  w.yaw = expr(sec, "yaw", "the wheelset's yaw angle as a combination of DOFs");
  w.rail = optional_expr(sec, "rail");
  auto speed = sec.take("speed");
  w.speed = std::make_unique<Expression>(table_, speed ? *speed : "V", sec.where("speed"));  // creep divides by speed
  w.f11 = expr(sec, "f11", "lateral creep coefficient");
  w.f33 = expr(sec, "f33", "longitudinal creep coefficient");
  w.f12 = optional_expr(sec, "f12");
  w.f22 = optional_expr(sec, "f22");
  w.a = expr(sec, "a", "half gauge");
  w.r0 = expr(sec, "r0", "centred rolling radius");
  w.W = optional_expr(sec, "W");
  w.delta0 = optional_expr(sec, "delta0");
  if (auto g = sec.take("geometry")) {
    w.geometry = elements::resolve_data_path(*g, cfg.dir());
    w.interp = sec.take("interp").value_or("linear");
    w.geometry_unit = sec.take("geometry_unit").value_or("");  // of a geometry case's table
    if (!w.W) throw Error(keys_.where(section) + "]: a geometry table needs the axle load 'W'");
    files.push_back(w.geometry);
  } else {
    w.lambda = expr(sec, "lambda", "conicity (or give a 'geometry' table)");
    w.a1 = optional_expr(sec, "a1");
    w.Delta1 = optional_expr(sec, "Delta1");
  }
  if (auto r = sec.take("roll_creepage")) {
    const auto b = io::parse_flag(*r);
    if (!b) throw Error(sec.where("roll_creepage") + " = '" + io::shown(*r) + "' must be true or false");
    w.roll_creepage = *b;
  }
  w.flange_K = optional_expr(sec, "flange_K");
  w.flange_delta = optional_expr(sec, "flange_delta");
  if (!w.flange_K != !w.flange_delta)
    throw Error(keys_.where(section) + "]: a flange needs both 'flange_K' and 'flange_delta'");
  sec.finish();
  wheelsets_.push_back(std::move(w));
}

double value_or(const ExprPtr& e, double def) { return e ? e->value() : def; }

// f = k (c.q + d.q' + g.u + gd.u') + cd (c.q' + g.u'), entering the equations through b.
void add_linear(Snapshot& S, const VectorXd& b, double k, double cd, const VectorXd& c, const VectorXd& d,
                const VectorXd& g, const VectorXd& gd) {
  S.K += k * b * c.transpose();
  S.C += k * b * d.transpose() + cd * b * c.transpose();
  if (g.size() == 0) return;
  S.Bu -= k * b * g.transpose();
  S.Bd -= k * b * gd.transpose() + cd * b * g.transpose();
}

VectorXd to_vector(const std::vector<double>& v) { return Eigen::Map<const VectorXd>(v.data(), static_cast<long>(v.size())); }

void Definition::add_connection(Snapshot& S, const Connection& con) {
  const int n = static_cast<int>(dofs_.size()), ni = static_cast<int>(inputs_.size());
  std::vector<double> g(ni, 0.0), gd(ni, 0.0);
  VectorXd c = VectorXd::Zero(n), d = VectorXd::Zero(n);
  if (con.z) c = to_vector(combination(*con.z, table_, dofs_, inputs_, &g));
  if (con.zdot) d = to_vector(combination(*con.zdot, table_, dofs_, inputs_, &gd));
  VectorXd b = con.on ? to_vector(combination(*con.on, table_, dofs_, inputs_, nullptr)) : con.z ? c : d;
  if (b.isZero(0.0))
    throw Error((con.z ? con.z : con.zdot)->where() + ": the force of connection '" + con.name +
                "' acts on no DOF (the combination moves only track inputs); give 'on'");
  if (con.kind == "linear") {
    add_linear(S, b, value_or(con.k, 0.0), value_or(con.c, 0.0), c, d, to_vector(g), to_vector(gd));
    return;
  }
  ElementSnap e{con.kind, con.name, con.texts, c, d, b, to_vector(g), to_vector(gd)};
  for (const auto& [k, ex] : con.numbers) e.params[k] = fmt(ex->value());
  S.elements.push_back(std::move(e));
}

// Seed 2-15/2-16 and 2-25..2-27 for one wheelset with linear creep (Kalker: lateral f11,
// lateral/spin f12, spin f22, longitudinal f33; two wheels), with its lateral and yaw motion
// given by combinations of DOFs (a wheelset body, or one tied to a truck frame). Geometry and
// flange act on the motion relative to the rail.
void Definition::add_wheelset(Snapshot& S, const Wheelset& w) {
  const int ni = static_cast<int>(inputs_.size());
  const VectorXd cy = to_vector(combination(*w.lateral, table_, dofs_, inputs_, nullptr));
  const VectorXd cp = to_vector(combination(*w.yaw, table_, dofs_, inputs_, nullptr));
  std::vector<double> rail_g(ni, 0.0);
  if (w.rail) {
    const auto none = combination(*w.rail, table_, {}, inputs_, &rail_g);
    (void)none;
  }
  const VectorXd gr = to_vector(rail_g);
  const double V = w.speed->value();
  if (!(V > 0.0)) throw Error(w.speed->where() + " = " + fmt(V) + ": the speed must be > 0");
  const double f11 = w.f11->value(), f33 = w.f33->value(), f12 = value_or(w.f12, 0.0), f22 = value_or(w.f22, 0.0);
  const double a = w.a->value(), r0 = w.r0->value(), W = value_or(w.W, 0.0), delta0 = value_or(w.delta0, 0.0);
  // Creep forces: lateral 2 f11 (y'/V - psi) + 2 f12 psi'/V; yaw -2 f12 (y'/V - psi) + 2 f22 psi'/V
  // + 2 f33 a (a psi'/V + lambda y / r0) (spin from the contact angle difference left out).
  S.C += (2 * f11 / V) * cy * cy.transpose() + (2 * f33 * a * a / V + 2 * f22 / V) * cp * cp.transpose() +
         (2 * f12 / V) * (cy * cp.transpose() - cp * cy.transpose());
  S.K += (-2 * f11) * cy * cp.transpose() + (2 * f12) * cp * cp.transpose() + (-W * delta0 * a) * cp * cp.transpose();
  const VectorXd zero_d = VectorXd::Zero(cy.size());
  const VectorXd minus_gr = -gr, zero_g = VectorXd::Zero(ni);
  // The wheelset's roll phi(y - y_R) moves the contact: lateral creepage (y' + r0 phi')/V - psi
  // (Figure 2-21; eqs 2-15/2-16 and 2-34 leave r0 phi' out). Its forces: lateral 2 f11 r0 phi'/V,
  // yaw -2 f12 r0 phi'/V.
  const VectorXd roll_b = (2 * r0 / V) * (f11 * cy - f12 * cp);
  if (w.geometry.empty()) {
    const double kg = W * (value_or(w.Delta1, 0.0) + value_or(w.a1, 0.0)) / a;  // gravitational stiffness
    const double kc = 2 * f33 * a * w.lambda->value() / r0;                   // conicity through f33
    add_linear(S, cy, kg, 0.0, cy, zero_d, minus_gr, zero_g);
    add_linear(S, cp, kc, 0.0, cy, zero_d, minus_gr, zero_g);
    if (w.roll_creepage) add_linear(S, roll_b, 0.0, value_or(w.a1, 0.0) / a, cy, zero_d, minus_gr, zero_g);  // phi = a1 y/a
  } else {
    const std::map<std::string, std::string> common = {{"file", w.geometry}, {"a", fmt(a)}, {"W", fmt(W)},
                                                       {"interp", w.interp}, {"extrapolation", "linear"},
                                                       {"unit", w.geometry_unit}};
    auto with = [&](const char* q) { auto c = common; c["quantity"] = q; return c; };
    S.elements.push_back({"wheelrail", w.name + "_gravitational", with("gravitational"), cy, zero_d, cy, minus_gr, zero_g});
    S.elements.push_back({"wheelrail", w.name + "_conicity", with("conicity"), cy, zero_d, (2 * f33 * a / r0) * cp, minus_gr, zero_g});
    if (w.roll_creepage) {
      // The table's roll: its linear part phi'(0) in the matrices, the rest an element.
      const auto params = with("roll_rate");
      add_linear(S, roll_b, 0.0, roll_slope(w.name, common), cy, zero_d, minus_gr, zero_g);
      S.elements.push_back({"wheelrail", w.name + "_roll_rate", params, cy, zero_d, roll_b, minus_gr, zero_g});
    }
  }
  if (w.flange_K)
    S.elements.push_back({"deadband", w.name + "_flange",
                          {{"K", fmt(w.flange_K->value())}, {"delta", fmt(w.flange_delta->value())}},
                          cy, zero_d, cy, minus_gr, zero_g});
}

// phi'(0) of a wheelset's roll table (read once per table set-up: assembly runs five times a build).
double Definition::roll_slope(const std::string& wheelset, const std::map<std::string, std::string>& params) {
  auto it = roll_slopes_.find(params);
  if (it != roll_slopes_.end()) return it->second;
  elements::ElementPtr e;
  try {
    auto roll = params;
    roll["quantity"] = "roll";  // a phi
    e = elements::make_element("wheelrail", wheelset + "_roll", roll);
  } catch (const Error& err) {
    throw Error(keys_.where_section("wheelset." + wheelset) + ": " + err.what());
  }
  return roll_slopes_.emplace(params, e->linear_gain() / std::stod(params.at("a"))).first->second;  // a phi'(0) / a
}

Snapshot Definition::assemble(const core::ParameterSet& values) {
  const int n = static_cast<int>(dofs_.size()), ni = static_cast<int>(inputs_.size());
  Snapshot S;
  S.M = S.C = S.K = MatrixXd::Zero(n, n);
  S.Bu = S.Bd = MatrixXd::Zero(n, ni);
  S.lag = VectorXd::Zero(ni);
  params_->evaluate(values, table_);
  for (const auto& bm : body_masses_) S.M(bm.dof, bm.dof) += bm.mass->value();
  for (const auto& m : masses_) {
    const VectorXd c = to_vector(combination(*m.motion, table_, dofs_, inputs_, nullptr));
    S.M += m.mass->value() * c * c.transpose();
  }
  for (const auto& w : wheelsets_) add_wheelset(S, w);
  for (const auto& c : connections_) add_connection(S, c);
  for (int k = 0; k < ni; ++k) S.lag(k) = lags_[static_cast<std::size_t>(k)]->value();
  return S;
}

// c0 + cp p + ci/p through three samples, checked at two more. `what()` names the entry in the
// error: built only then (a car has a thousand entries, and their names cost more than the fit).
struct Fit {
  std::array<double, 5> p;
  std::string parameter;
  template <class Name>
  model::Affine operator()(const std::array<double, 5>& v, const Name& what) const {
    double s = 0.0;
    for (double x : v) s = std::max(s, std::abs(x));
    model::Affine a;
    if (v[0] == v[1] && v[1] == v[2]) a = model::Affine(v[0]);
    else if (v[0] * p[0] == v[1] * p[1] && v[0] * p[0] == v[2] * p[2]) a = model::Affine(0, 0, v[0] * p[0]);
    else if (v[0] / p[0] == v[1] / p[1] && v[0] / p[0] == v[2] / p[2]) a = model::Affine(0, v[0] / p[0], 0);
    else {
      Eigen::Matrix3d A;
      Eigen::Vector3d r;
      for (int i = 0; i < 3; ++i) {
        A.row(i) << 1.0, p[i], 1.0 / p[i];
        r(i) = v[i];
      }
      const Eigen::Vector3d x = A.fullPivLu().solve(r);
      a = model::Affine(std::abs(x(0)) < 1e-14 * s ? 0.0 : x(0), std::abs(x(1) * p[0]) < 1e-14 * s ? 0.0 : x(1),
                        std::abs(x(2) / p[0]) < 1e-14 * s ? 0.0 : x(2));
    }
    for (int i = 3; i < 5; ++i)
      if (std::abs(a.at(p[i]) - v[i]) > 1e-9 * s)
        throw Error(what() + " is not of the form c0 + c1 " + parameter + " + c2/" + parameter + " (" + fmt(v[0]) + " at " +
                    parameter + " = " + fmt(p[0]) + ", " + fmt(v[i]) + " at " + fmt(p[i]) +
                    "): only such entries can follow the continuation in " + parameter + "; continue another parameter");
    return a;
  }
};

model::Model Definition::build(const core::ParameterSet& values) {
  std::lock_guard<std::mutex> lock(mutex_);
  const double p0 = values.get(parameter);
  if (!(p0 > 0.0)) throw Error("vehicle '" + name + "': parameter '" + parameter + "' = " + fmt(p0) + " must be > 0");
  Fit fit{{p0, 2 * p0, 0.5 * p0, 3 * p0, p0 / 3}, parameter};
  std::array<Snapshot, 5> S;
  for (int i = 0; i < 5; ++i) {
    core::ParameterSet at = values;
    at.set(parameter, fit.p[static_cast<std::size_t>(i)]);
    S[static_cast<std::size_t>(i)] = assemble(at);
  }
  const int n = static_cast<int>(dofs_.size()), ni = static_cast<int>(inputs_.size());
  auto entry = [&](auto get, const auto& what) {
    std::array<double, 5> v;
    for (std::size_t i = 0; i < 5; ++i) v[i] = get(S[i]);
    return fit(v, what);
  };
  auto matrix = [&](MatrixXd Snapshot::*mat, const char* label, int cols, const std::vector<std::string>& colnames) {
    model::AffineMatrix out(static_cast<std::size_t>(n), model::AffineVector(static_cast<std::size_t>(cols)));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < cols; ++j)
        out[i][j] = entry([&](const Snapshot& s) { return (s.*mat)(i, j); },
                          [&] { return std::string(label) + "(" + dofs_[i] + ", " + colnames[j] + ")"; });
    return out;
  };
  auto vec = [&](VectorXd ElementSnap::*v, std::size_t e, const char* label, const std::vector<std::string>& names) {
    model::AffineVector out(names.size());
    for (std::size_t j = 0; j < names.size(); ++j)
      out[j] = entry([&](const Snapshot& s) { return (s.elements[e].*v)(static_cast<long>(j)); },
                     [&] { return "element '" + S[0].elements[e].name + "' " + label + "(" + names[j] + ")"; });
    return out;
  };
  model::Model m(name, dofs_, parameter, units);
  m.set_inputs(inputs_);
  m.dof_units = dof_units_;
  m.input_units = input_units_;
  m.M = matrix(&Snapshot::M, "M", n, dofs_);
  m.C = matrix(&Snapshot::C, "C", n, dofs_);
  m.K = matrix(&Snapshot::K, "K", n, dofs_);
  m.Bu = matrix(&Snapshot::Bu, "B", ni, inputs_);
  m.Bd = matrix(&Snapshot::Bd, "Bd", ni, inputs_);
  for (int k = 0; k < ni; ++k)
    m.lag[k] = entry([&](const Snapshot& s) { return s.lag(k); }, [&] { return "lag of input '" + inputs_[k] + "'"; });
  for (std::size_t e = 0; e < S[0].elements.size(); ++e) {
    const ElementSnap& es = S[0].elements[e];
    for (std::size_t i = 1; i < 5; ++i)
      if (S[i].elements[e].params != es.params)
        throw Error("vehicle '" + name + "': element '" + es.name + "' has parameters that change with " + parameter +
                    " (element laws stay fixed along a branch; continue another parameter)");
    model::ElementTerm t;
    try {
      t.element = elements::make_element(es.kind, es.name, es.params);
    } catch (const Error& err) {
      throw Error(keys_.where_section("connection." + es.name) + ": " + err.what());
    }
    t.c = vec(&ElementSnap::c, e, "input c", dofs_);
    t.d = vec(&ElementSnap::d, e, "input d", dofs_);
    t.b = vec(&ElementSnap::b, e, "output b", dofs_);
    if (ni > 0) {
      t.g = vec(&ElementSnap::g, e, "input g", inputs_);
      t.gd = vec(&ElementSnap::gd, e, "input gd", inputs_);
    }
    m.elements.push_back(std::move(t));
  }
  m.data_files = files;
  return m;
}

}  // namespace

model::Model vehicle_model(io::CaseConfig& cfg) {
  auto def = std::make_shared<Definition>(cfg);
  core::ParameterSet base = def->base();
  for (const auto& p : base.all())
    if (p.unit == "ft" && std::abs(p.value) > 1000.0)
      std::cerr << "dfcont: warning: " << cfg.where() << ": parameter '" << p.name << "' = " << fmt(p.value)
                << " ft is longer than 1000 ft (is it in inches?)\n";
  model::Model m = def->build(base);
  auto builder = std::make_shared<const model::Builder>([def](const core::ParameterSet& ps) { return def->build(ps); });
  m.set_source(std::move(base), std::move(builder));
  try {
    m.validate();
  } catch (const Error& e) {
    throw Error(cfg.where() + ": " + e.what());
  }
  return m;
}

}  // namespace dfcont::models
