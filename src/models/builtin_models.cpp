#include "dfcont/models/builtin_models.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dfcont/elements/catalog.hpp"
#include "dfcont/error.hpp"
#include "dfcont/models/matrix_model.hpp"
#include "dfcont/models/vehicle_model.hpp"

namespace dfcont::models {

using model::Affine;
using model::Builder;
using model::ElementTerm;
using model::Model;

namespace {

std::string num_text(double v) { return fmt(v); }

ElementTerm term(elements::ElementPtr e, model::AffineVector c, model::AffineVector d, model::AffineVector b) {
  return {std::move(e), std::move(c), std::move(d), std::move(b), {}, {}};
}

// A numeric parameter of a built-in model: its case key (in the model's section), unit, meaning
// and the sign it must have. The same rule is checked when the case is read and when the
// model is rebuilt at another value (fold curves in a second parameter).
enum class Sign { any, positive, nonneg };
struct Spec {
  const char* key;
  const char* unit;
  const char* what;
  Sign sign;
};

const char* violates(double v, Sign s) {
  if (s == Sign::positive && !(v > 0.0)) return "must be > 0";
  if (s == Sign::nonneg && !(v >= 0.0)) return "must be >= 0";
  return nullptr;
}

void read_specs(core::ParameterSet& ps, io::CaseConfig& cfg, const std::string& section, const std::vector<Spec>& specs) {
  for (const Spec& sp : specs) {
    const std::string key = section + "." + sp.key;
    const double v = cfg.num(key);
    if (const char* why = violates(v, sp.sign)) throw Error(cfg.where() + ": key '" + key + "' = " + fmt(v) + " " + why);
    ps.add({sp.key, v, sp.unit, sp.what});
  }
}

void check_specs(const core::ParameterSet& ps, const std::vector<Spec>& specs) {
  for (const Spec& sp : specs)
    if (const char* why = violates(ps.get(sp.key), sp.sign))
      throw Error("parameter '" + std::string(sp.key) + "' = " + fmt(ps.get(sp.key)) + " " + why);
}

// Wheelset suspension shared by both wheelset models (seed 2-15..2-18, Table 2-1).
const std::vector<Spec>& wheelset_specs() {
  static const std::vector<Spec> s = {
      {"M_w", "slug", "wheelset mass", Sign::positive},
      {"I_wz", "slug ft^2", "wheelset yaw inertia", Sign::positive},
      {"a", "ft", "half gauge", Sign::positive},
      {"r0", "ft", "centred rolling radius", Sign::positive},
      {"W", "lb", "axle load", Sign::nonneg},
      {"f11", "lb", "lateral creep coefficient", Sign::positive},
      {"f33", "lb", "longitudinal creep coefficient", Sign::positive},
      {"delta0", "rad", "centred contact angle", Sign::any},
      {"K_y", "lb/ft", "lateral suspension spring", Sign::nonneg},
      {"F0y", "lb", "lateral Coulomb friction force", Sign::nonneg},
      {"K_psi", "ft lb/rad", "yaw suspension spring", Sign::positive},
      {"psi0_deg", "deg", "yaw slider elastic range (breakout K_psi psi0)", Sign::positive},
  };
  return s;
}
const std::vector<Spec>& deadband_specs() {
  static const std::vector<Spec> s = {
      {"a1", "", "roll coefficient", Sign::any},
      {"Delta1", "", "contact-angle difference coefficient", Sign::any},
      {"lambda", "", "conicity", Sign::any},
      {"K_R", "lb/ft", "flange (rail) stiffness", Sign::nonneg},
      {"delta_R", "ft", "flange clearance", Sign::nonneg},
  };
  return s;
}
const std::vector<Spec>& rayleigh_specs() {
  static const std::vector<Spec> s = {{"alpha", "", "cubic damping coefficient", Sign::positive}};
  return s;
}

// Common part: masses, creep damping 2f11/V and 2f33 a^2/V, creep coupling -2 f11 psi,
// negative yaw stiffness -W delta0 a, lateral spring + Coulomb, yaw spring + slider.
Model wheelset_base(const std::string& name, const core::ParameterSet& p) {
  check_specs(p, wheelset_specs());
  const double f11 = p.get("f11"), f33 = p.get("f33"), a = p.get("a");
  Model m(name, {"y_w", "psi_w"}, "V", "ft, rad, s, lb, slug");
  m.set_inputs({"y_R"});  // lateral track alignment
  m.dof_units = {"ft", "rad"};
  m.input_units = {"ft"};
  m.M[0][0] = p.get("M_w");
  m.M[1][1] = p.get("I_wz");
  m.C[0][0] = Affine(0, 0, 2 * f11);
  m.C[1][1] = Affine(0, 0, 2 * f33 * a * a);
  m.K[0][1] = -2 * f11;
  m.K[1][1] = -p.get("W") * p.get("delta0") * a;
  m.elements.push_back(term(elements::make_element("spring_coulomb", "lateral",
                                                   {{"Ks", num_text(p.get("K_y"))}, {"F0", num_text(p.get("F0y"))}}),
                            {1, 0}, {0, 0}, {1, 0}));
  const double psi0 = p.get("psi0_deg") * std::numbers::pi / 180.0;
  m.elements.push_back(term(elements::make_element("jenkins", "yaw",
                                                   {{"K", num_text(p.get("K_psi"))}, {"psi0", num_text(psi0)}}),
                            {0, 1}, {0, 0}, {0, 1}));
  return m;
}

// Seed 2-15/2-16 and 3-50: linear creep and geometry, deadband flange spring.
Model wheelset_deadband(const core::ParameterSet& p) {
  check_specs(p, deadband_specs());
  Model m = wheelset_base("wheelset_deadband", p);
  const double W = p.get("W"), a = p.get("a");
  m.K[0][0] = W * (p.get("Delta1") + p.get("a1")) / a;
  m.K[1][0] = 2 * p.get("f33") * a * p.get("lambda") / p.get("r0");
  // Track alignment y_R: the geometry terms act on y_w - y_R (right-hand sides of 2-15, 2-16).
  m.Bu[0][0] = m.K[0][0];
  m.Bu[1][0] = m.K[1][0];
  ElementTerm flange =
      term(elements::make_element("deadband", "flange", {{"K", num_text(p.get("K_R"))}, {"delta", num_text(p.get("delta_R"))}}),
           {1, 0}, {0, 0}, {1, 0});
  flange.g = {-1.0};  // flange contact is relative to the rail
  m.elements.insert(m.elements.begin(), flange);
  return m;
}

// Seed 4-7/4-8: conicity lambda(A) and gravitational stiffness K_g(A) from a geometry table.
Model wheelset_geometry(const core::ParameterSet& p, const std::string& file, const std::string& interp,
                        const std::string& unit, const std::string& sets) {
  Model m = wheelset_base("wheelset_geometry", p);
  const std::map<std::string, std::string> common = {{"file", file},
                                                     {"unit", unit},
                                                     {"set", sets},
                                                     {"a", num_text(p.get("a"))},
                                                     {"W", num_text(p.get("W"))},
                                                     {"interp", interp},
                                                     {"extrapolation", "linear"}};
  auto with = [&](const char* q) { auto c = common; c["quantity"] = q; return c; };
  const double f33 = p.get("f33"), a = p.get("a"), r0 = p.get("r0");
  // Both geometry functions take y_w - y_R (seed section 2.7: the argument becomes y_W - y_R).
  std::vector<ElementTerm> geometry = {
      term(elements::make_element("wheelrail", "gravitational", with("gravitational")), {1, 0}, {0, 0}, {1, 0}),
      term(elements::make_element("wheelrail", "conicity", with("conicity")), {1, 0}, {0, 0}, {0, 2 * f33 * a / r0})};
  for (auto& g : geometry) g.g = {-1.0};
  m.elements.insert(m.elements.begin(), geometry.begin(), geometry.end());
  m.data_files.push_back(file);
  return m;
}

// Seed 3-45: y'' - 2 zeta (1 - alpha y'^2) y' + y = 0, continued in zeta.
Model rayleigh(const core::ParameterSet& p) {
  check_specs(p, rayleigh_specs());
  Model m("rayleigh", {"y"}, "zeta", "dimensionless");
  m.M[0][0] = 1.0;
  m.K[0][0] = 1.0;
  m.C[0][0] = Affine(0, -2, 0);  // -2 zeta y'
  // +2 zeta alpha y'^3: a cubic element on z = y', entering with weight 2 zeta.
  m.elements.push_back(term(elements::make_element("cubic", "cubic_damping", {{"beta", num_text(p.get("alpha"))}}), {0},
                            {1}, {Affine(0, 2, 0)}));
  return m;
}

// Reads a built-in model's parameters and returns its builder.
struct Source {
  core::ParameterSet params;
  Builder build;
  std::string parameter_unit;  // of the continuation parameter
};
Source builtin_source(io::CaseConfig& cfg, const std::string& type) {
  Source s;
  if (type == "wheelset_deadband" || type == "wheelset_geometry") {
    read_specs(s.params, cfg, "wheelset", wheelset_specs());
    s.parameter_unit = "ft/s";
    if (type == "wheelset_deadband") {
      read_specs(s.params, cfg, "wheelset", deadband_specs());
      s.build = wheelset_deadband;
    } else {
      const std::string file = elements::resolve_data_path(cfg.text("wheelset.geometry"), cfg.dir());
      const std::string interp = cfg.text("wheelset.interp", "linear");
      const std::string unit = cfg.text("wheelset.geometry_unit", "");  // of a geometry case's table
      const std::string sets = cfg.text("wheelset.geometry_set", "");   // and its overrides
      s.build = [file, interp, unit, sets](const core::ParameterSet& p) {
        return wheelset_geometry(p, file, interp, unit, sets);
      };
    }
  } else if (type == "rayleigh") {
    read_specs(s.params, cfg, "rayleigh", rayleigh_specs());
    s.build = rayleigh;
  }
  return s;
}

}  // namespace

const std::vector<ModelInfo>& model_catalog() {
  static const std::vector<ModelInfo> list = {
      {"wheelset_deadband", "single wheelset, deadband flange, lateral spring+Coulomb, yaw spring+slider",
       "2-15, 2-16, 3-50, Table 2-1"},
      {"wheelset_geometry", "single wheelset with tabulated conicity and gravitational stiffness", "4-7, 4-8"},
      {"rayleigh", "Rayleigh oscillator y'' - 2 zeta (1 - alpha y'^2) y' + y = 0", "3-45"},
      {"matrix", "any vehicle written in the case file: M, C, K entries affine in the parameter and 1/parameter, "
                 "element list with input vectors c, d and output vector b",
       "2-15..2-37 (general form)"},
      {"vehicle", "any vehicle as named parameters (expressions), bodies, masses, connections by lever arms and "
                  "wheelset contacts; assembled by virtual work",
       "2-15..2-37, Figure 2-21"},
  };
  return list;
}

model::Model build_model(io::CaseConfig& cfg) {
  const std::string type = cfg.text("model.type");
  const bool known = std::any_of(model_catalog().begin(), model_catalog().end(), [&](const ModelInfo& i) { return i.type == type; });
  if (!known) {
    std::string list;
    for (const auto& i : model_catalog()) list += (list.empty() ? "" : ", ") + i.type;
    throw Error(cfg.where() + ": key 'model.type' = '" + type + "' is not a model (known: " + list + ")");
  }
  if (type == "vehicle") return vehicle_model(cfg);
  Source src;
  Model m = [&] {
    if (type == "matrix") {
      src.parameter_unit = cfg.text("matrix.parameter_unit", "");
      return matrix_model(cfg);
    }
    src = builtin_source(cfg, type);
    return src.build(src.params);
  }();
  const double p0 = cfg.num("model." + m.parameter());
  if (!(p0 > 0.0)) throw Error(cfg.where() + ": key 'model." + m.parameter() + "' = " + fmt(p0) + " must be > 0");
  src.params.add({m.parameter(), p0, src.parameter_unit, "continuation parameter"});
  m.set_source(std::move(src.params), src.build ? std::make_shared<const Builder>(std::move(src.build)) : nullptr);
  m.validate();
  return m;
}

}  // namespace dfcont::models
