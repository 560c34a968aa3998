#include "dfcont/analysis/case.hpp"

#include <cmath>
#include <iostream>
#include <map>

#include "dfcont/error.hpp"
#include "dfcont/models/builtin_models.hpp"

namespace dfcont::analysis {

SimSettings SimSettings::read(io::CaseConfig& cfg) {
  SimSettings s;
  const std::string k = "simulate.";
  s.integrator.rtol = cfg.num(k + "rtol", s.integrator.rtol);
  s.integrator.atol = cfg.num(k + "atol", s.integrator.atol);
  s.integrator.adams = cfg.choice(k + "method", {"bdf", "adams"}, "bdf") == "adams";
  s.ode.regularised = cfg.choice(k + "friction", {"events", "regularised"}, "events") == "regularised";
  s.ode.eps = cfg.num(k + "eps", s.ode.eps);
  s.max_periods = cfg.integer(k + "max_periods", s.max_periods);
  s.tol = cfg.num(k + "tol", s.tol);
  s.floquet = cfg.flag(k + "floquet", s.floquet);
  s.ramp_rates = cfg.list(k + "ramp_rates", std::vector<double>{});
  s.sweep_points = cfg.integer(k + "sweep_points", s.sweep_points);
  s.ramp_stop = cfg.num(k + "ramp_stop", s.ramp_stop);
  s.shoot_rtol = cfg.num(k + "shoot_rtol", s.shoot_rtol);
  s.shoot_max_points = cfg.integer(k + "shoot_max_points", s.shoot_max_points);
  s.shoot_adams = cfg.choice(k + "shoot_method", {"bdf", "adams"}, "bdf") == "adams";
  for (double h : cfg.list(k + "harmonics", std::vector<double>{})) {
    cfg.require(h >= 1 && h <= 200 && h == std::floor(h), k + "harmonics", h, "must be whole numbers in [1, 200]");
    s.harmonics.push_back(static_cast<int>(h));
  }
  auto need = [&](bool ok, const std::string& key, double v, const char* what) { cfg.require(ok, "simulate." + key, v, what); };
  need(s.integrator.rtol > 0 && s.integrator.rtol < 1e-2, "rtol", s.integrator.rtol, "must be in (0, 1e-2)");
  need(s.integrator.atol > 0, "atol", s.integrator.atol, "must be > 0");
  need(s.ode.eps > 0, "eps", s.ode.eps, "must be > 0");
  need(s.max_periods >= 5 && s.max_periods <= 100000, "max_periods", s.max_periods, "must be in [5, 100000]");
  need(s.tol > 0 && s.tol < 0.1, "tol", s.tol, "must be in (0, 0.1)");
  for (double r : s.ramp_rates) need(r > 0, "ramp_rates", r, "must be > 0");
  need(s.ramp_stop > 0 && s.ramp_stop < 1, "ramp_stop", s.ramp_stop, "must be in (0, 1)");
  need(s.sweep_points >= 3 && s.sweep_points <= 10000, "sweep_points", s.sweep_points, "must be in [3, 10000]");
  // validate's two stepped sweeps integrate up to max_periods forcing periods per frequency.
  cfg.require_affordable(k + "sweep_points", s.sweep_points, 2.0 * s.sweep_points * s.max_periods, 2e6,
                         "forcing periods in validate's stepped sweeps (2 x sweep_points x max_periods; default 24000)");
  need(s.shoot_rtol >= 1e-14 && s.shoot_rtol <= 1e-4, "shoot_rtol", s.shoot_rtol, "must be in [1e-14, 1e-4]");
  need(s.shoot_max_points >= 2 && s.shoot_max_points <= 100000, "shoot_max_points", s.shoot_max_points, "must be in [2, 100000]");
  return s;
}

namespace {
bool has_section(const io::CaseConfig& cfg, const std::string& name) {
  for (const auto& s : cfg.sections(name))
    if (s == name) return true;
  return false;
}
}  // namespace

void require_section(const Case& c, const std::string& path, const std::string& section) {
  const bool has = section == "hunting" ? c.hunting.has_value()
                   : section == "forced" ? c.forced.has_value()
                                         : section == "random" && c.random.has_value();
  if (!has) throw Error("case file " + path + ": no [" + section + "] section (needed by a " + section + " analysis)");
}

namespace {
// A clearance or breakpoint far larger than any on a rail vehicle in its input's unit (9 typed
// in a case in ft, meaning 9 mm): a note on stderr, since the value may be meant.
void note_implausible_lengths(const model::Model& m, const std::string& where) {
  static const std::map<std::string, double> largest = {{"ft", 1.0}, {"in", 12.0}, {"m", 0.3}, {"mm", 300.0}, {"rad", 0.5}};
  const model::Matrices mats = m.at(m.parameter_value());
  for (std::size_t e = 0; e < m.elements.size(); ++e) {
    const Eigen::VectorXd& c = mats.c[e];
    Eigen::Index j = 0;
    if ((c.array() != 0.0).count() != 1 || !mats.d[e].isZero(0.0) || std::fabs(c.maxCoeff(&j)) != 1.0) continue;
    const auto unit = largest.find(m.dof_unit(static_cast<int>(j)));
    if (unit == largest.end()) continue;
    for (double k : m.elements[e].element->amplitude_kinks())
      if (std::fabs(k) > unit->second) {
        std::cerr << "dfcont: note: " << where << ": element '" << m.elements[e].element->name() << "' has a breakpoint at "
                  << fmt(k, unit->first) << ", more than any rail-vehicle clearance (" << fmt(unit->second, unit->first)
                  << "); is the value in the case's units?\n";
        break;
      }
  }
}
}  // namespace

Case read_case(io::CaseConfig& cfg) {
  Case c{models::build_model(cfg), std::nullopt, std::nullopt, std::nullopt, std::nullopt, {}};
  if (has_section(cfg, "hunting")) c.hunting = HuntingOptions::read(cfg, "hunting", c.model);
  if (has_section(cfg, "forced")) c.forced = ForcedOptions::read(cfg, c.model);
  if (has_section(cfg, "random")) c.random = RandomOptions::read(cfg, c.model);
  if (has_section(cfg, "optimize")) c.design = DesignOptions::read(cfg);
  c.sim = SimSettings::read(cfg);
  cfg.finish();
  note_implausible_lengths(c.model, cfg.where());
  return c;
}

Case load_case(const std::string& path, const std::vector<std::string>& overrides) {
  io::CaseConfig cfg(path, overrides);
  return read_case(cfg);
}

}  // namespace dfcont::analysis
