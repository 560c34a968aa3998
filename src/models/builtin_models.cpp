#include "dfcont/models/builtin_models.hpp"

#include <cmath>
#include <numbers>

#include "dfcont/elements/catalog.hpp"
#include "dfcont/error.hpp"
#include "dfcont/models/matrix_model.hpp"

namespace dfcont::models {

using model::Affine;
using model::ElementTerm;
using model::Model;

namespace {

std::string num_text(double v) { return fmt(v); }

ElementTerm term(elements::ElementPtr e, model::AffineVector c, model::AffineVector d, model::AffineVector b) {
  return {std::move(e), std::move(c), std::move(d), std::move(b), {}, {}};
}

double positive(io::CaseConfig& cfg, const std::string& key, std::optional<double> def = std::nullopt) {
  const double v = cfg.num(key, def);
  if (!(v > 0.0)) throw Error(cfg.where() + ": key '" + key + "' = " + fmt(v) + " must be > 0");
  return v;
}
double nonneg(io::CaseConfig& cfg, const std::string& key, std::optional<double> def = std::nullopt) {
  const double v = cfg.num(key, def);
  if (!(v >= 0.0)) throw Error(cfg.where() + ": key '" + key + "' = " + fmt(v) + " must be >= 0");
  return v;
}

// Wheelset suspension shared by both wheelset models (seed 2-15..2-18, Table 2-1).
struct Wheelset {
  double mw, Iwz, a, r0, W, f11, f33, delta0, Ky, F0y, Kpsi, psi0;
};
Wheelset read_wheelset(io::CaseConfig& cfg) {
  const std::string s = "wheelset.";
  Wheelset w{};
  w.mw = positive(cfg, s + "M_w");
  w.Iwz = positive(cfg, s + "I_wz");
  w.a = positive(cfg, s + "a");
  w.r0 = positive(cfg, s + "r0");
  w.W = nonneg(cfg, s + "W");
  w.f11 = positive(cfg, s + "f11");
  w.f33 = positive(cfg, s + "f33");
  w.delta0 = cfg.num(s + "delta0");
  w.Ky = nonneg(cfg, s + "K_y");
  w.F0y = nonneg(cfg, s + "F0y");
  w.Kpsi = positive(cfg, s + "K_psi");
  w.psi0 = positive(cfg, s + "psi0_deg") * std::numbers::pi / 180.0;
  return w;
}

// Common part: masses, creep damping 2f11/V and 2f33 a^2/V, creep coupling -2 f11 psi,
// negative yaw stiffness -W delta0 a, lateral spring + Coulomb, yaw spring + slider.
Model wheelset_base(const std::string& name, const Wheelset& w) {
  Model m(name, {"y_w", "psi_w"}, "V", "ft, rad, s, lb, slug");
  m.set_inputs({"y_R"});  // lateral track alignment
  m.M[0][0] = w.mw;
  m.M[1][1] = w.Iwz;
  m.C[0][0] = Affine(0, 0, 2 * w.f11);
  m.C[1][1] = Affine(0, 0, 2 * w.f33 * w.a * w.a);
  m.K[0][1] = -2 * w.f11;
  m.K[1][1] = -w.W * w.delta0 * w.a;
  m.elements.push_back(term(elements::make_element("spring_coulomb", "lateral",
                                                   {{"Ks", num_text(w.Ky)}, {"F0", num_text(w.F0y)}}),
                            {1, 0}, {0, 0}, {1, 0}));
  m.elements.push_back(term(elements::make_element("jenkins", "yaw",
                                                   {{"K", num_text(w.Kpsi)}, {"psi0", num_text(w.psi0)}}),
                            {0, 1}, {0, 0}, {0, 1}));
  return m;
}

// Seed 2-15/2-16 and 3-50: linear creep and geometry, deadband flange spring.
Model wheelset_deadband(io::CaseConfig& cfg) {
  const Wheelset w = read_wheelset(cfg);
  const double a1 = cfg.num("wheelset.a1"), D1 = cfg.num("wheelset.Delta1"), lam = cfg.num("wheelset.lambda");
  const double KR = nonneg(cfg, "wheelset.K_R"), dR = nonneg(cfg, "wheelset.delta_R");
  Model m = wheelset_base("wheelset_deadband", w);
  m.K[0][0] = w.W * (D1 + a1) / w.a;
  m.K[1][0] = 2 * w.f33 * w.a * lam / w.r0;
  // Track alignment y_R: the geometry terms act on y_w - y_R (right-hand sides of 2-15, 2-16).
  m.Bu[0][0] = m.K[0][0];
  m.Bu[1][0] = m.K[1][0];
  ElementTerm flange = term(elements::make_element("deadband", "flange", {{"K", num_text(KR)}, {"delta", num_text(dR)}}),
                            {1, 0}, {0, 0}, {1, 0});
  flange.g = {-1.0};  // flange contact is relative to the rail
  m.elements.insert(m.elements.begin(), flange);
  return m;
}

// Seed 4-7/4-8: conicity lambda(A) and gravitational stiffness K_g(A) from a geometry table.
Model wheelset_geometry(io::CaseConfig& cfg) {
  const Wheelset w = read_wheelset(cfg);
  const std::string file = elements::resolve_data_path(cfg.text("wheelset.geometry"), cfg.dir());
  const std::string interp = cfg.text("wheelset.interp", "linear");
  Model m = wheelset_base("wheelset_geometry", w);
  const std::map<std::string, std::string> common = {
      {"file", file}, {"a", num_text(w.a)}, {"W", num_text(w.W)}, {"interp", interp}, {"extrapolation", "linear"}};
  auto with = [&](const char* q) { auto p = common; p["quantity"] = q; return p; };
  // Both geometry functions take y_w - y_R (seed section 2.7: the argument becomes y_W - y_R).
  std::vector<ElementTerm> geometry = {
      term(elements::make_element("wheelrail", "gravitational", with("gravitational")), {1, 0}, {0, 0}, {1, 0}),
      term(elements::make_element("wheelrail", "conicity", with("conicity")), {1, 0}, {0, 0},
           {0, 2 * w.f33 * w.a / w.r0})};
  for (auto& g : geometry) g.g = {-1.0};
  m.elements.insert(m.elements.begin(), geometry.begin(), geometry.end());
  return m;
}

// Seed 3-45: y'' - 2 zeta (1 - alpha y'^2) y' + y = 0, continued in zeta.
Model rayleigh(io::CaseConfig& cfg) {
  const double alpha = positive(cfg, "rayleigh.alpha");
  Model m("rayleigh", {"y"}, "zeta", "dimensionless");
  m.M[0][0] = 1.0;
  m.K[0][0] = 1.0;
  m.C[0][0] = Affine(0, -2, 0);  // -2 zeta y'
  // +2 zeta alpha y'^3: a cubic element on z = y', entering with weight 2 zeta.
  m.elements.push_back(term(elements::make_element("cubic", "cubic_damping", {{"beta", num_text(alpha)}}), {0},
                            {1}, {Affine(0, 2, 0)}));
  return m;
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
  };
  return list;
}

model::Model build_model(io::CaseConfig& cfg) {
  const std::string type = cfg.text("model.type");
  Model m = [&] {
    if (type == "wheelset_deadband") return wheelset_deadband(cfg);
    if (type == "wheelset_geometry") return wheelset_geometry(cfg);
    if (type == "rayleigh") return rayleigh(cfg);
    if (type == "matrix") return matrix_model(cfg);
    std::string known;
    for (const auto& i : model_catalog()) known += (known.empty() ? "" : ", ") + i.type;
    throw Error(cfg.where() + ": key 'model.type' = '" + type + "' is not a model (known: " + known + ")");
  }();
  m.set_parameter_value(positive(cfg, "model." + m.parameter()));
  m.validate();
  return m;
}

}  // namespace dfcont::models
