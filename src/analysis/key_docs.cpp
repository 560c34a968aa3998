// Units and meanings of case keys, for `dfcont keys`. Units in braces are the case's own:
// {p} the continuation parameter's, {ref} the hunting reference DOF's, {out} the forced output
// DOF's, {in} the inputs'. Model parameters carry their own (specs, [parameters] comments).
#include <algorithm>
#include <map>
#include <optional>

#include "dfcont/analysis/case.hpp"
#include "dfcont/analysis/study.hpp"
#include "dfcont/elements/catalog.hpp"
#include "dfcont/geometry/track_case.hpp"
#include "dfcont/io/text.hpp"
#include "dfcont/models/expressions.hpp"

namespace dfcont::analysis {

namespace {

struct Doc {
  std::string unit, meaning;
};

// By "section.key"; "*.key" for a key every analysis section shares.
const std::map<std::string, Doc>& docs() {
  static const std::map<std::string, Doc> d = {
      {"run.force_large", {"-", "true: run sizes above the work and memory limits (what --force-large sets)"}},
      {"*.h0", {"-", "first continuation step (arclength in scaled unknowns)"}},
      {"*.hmin", {"-", "smallest step before the branch stops"}},
      {"*.hmax", {"-", "largest step"}},
      {"*.tol", {"-", "Newton residual tolerance every branch point meets"}},
      {"*.max_points", {"-", "point budget per branch"}},
      {"*.harmonics", {"-", "0: first-harmonic DF; H >= 1: harmonic balance with a bias and H harmonics"}},
      {"*.samples", {"-", "AFT samples per period for harmonic balance (0: automatic)"}},
      {"hunting.p_min", {"{p}", "lower end of the continuation range"}},
      {"hunting.p_max", {"{p}", "upper end of the continuation range"}},
      {"hunting.A_max", {"{ref}", "largest limit-cycle amplitude traced"}},
      {"hunting.A_min", {"{ref}", "smallest amplitude traced (0: until the branch ends)"}},
      {"hunting.A_start", {"{ref}", "start amplitudes, one branch each unless on one traced already (empty: just above the Hopf point)"}},
      {"hunting.p_start", {"{p}", "> 0: start at this parameter value instead (A_start[0] is the guess)"}},
      {"hunting.ref_dof", {"-", "DOF (name or index) whose amplitude parameterises the locus"}},
      {"hunting.xi", {"-", "relative amplitude perturbation of the Table 4-1 stability test"}},
      {"hunting.step_control", {"-", "turn: DF steps sized by the tangent's turn, Newton stops when it stalls; fixed: halve and grow 1.5x (earlier releases' points)"}},
      {"forced.sweep", {"-", "frequency | amplitude: what the branch sweeps"}},
      {"forced.w_min", {"rad/s", "lowest forcing frequency"}},
      {"forced.w_max", {"rad/s", "highest forcing frequency"}},
      {"forced.amplitude", {"{in}", "input amplitudes A_R, one frequency branch each"}},
      {"forced.frequency", {"rad/s", "fixed forcing frequency of an amplitude sweep"}},
      {"forced.AR_max", {"{in}", "largest input amplitude (amplitude sweep, fold curve)"}},
      {"forced.output_dof", {"-", "DOF (name or index) whose amplitude is reported and plotted"}},
      {"forced.shape", {"-", "weight of each input in the forcing (default all 1)"}},
      {"forced.speed_wavelength", {"length", "track wavelength (rail length): adds a speed column"}},
      {"forced.speed_factor", {"length/s per speed unit", "converts w L / 2 pi into the speed unit"}},
      {"forced.speed_unit", {"-", "name of the speed unit on the x axis (mph)"}},
      {"optimize.goal", {"-", "maximize | minimize the objective (dfcont optimize)"}},
      {"optimize.objective", {"-", "nonlinear_critical_speed: the lowest fold of the hunting locus"}},
      {"optimize.vary", {"-", "NAME=[LO,HI], comma separated: the model parameters Ipopt moves, with bounds"}},
      {"optimize.constraints", {"-", "EXPR <= V, EXPR >= V or LO <= EXPR <= HI, semicolon separated (muParser)"}},
      {"optimize.tol", {"-", "Ipopt's tolerance on the scaled KKT conditions"}},
      {"optimize.max_iter", {"-", "Ipopt's iteration budget"}},
      {"random.input", {"-", "white | track | erri_b176 | fra: the input spectrum"}},
      {"random.Q", {"{in}^2 s", "white-noise intensity (S = Q/pi)"}},
      {"random.class", {"-", "track class (4, 5, 6: seed section 7.3; fra: 1-6)"}},
      {"random.K", {"{in}^2 rad/length", "track roughness constant (instead of class)"}},
      {"random.w0", {"rad/s", "corner frequency of the track filter S = K V/(w0^2 + w^2)"}},
      {"random.shape", {"-", "weight of each input (default all 1)"}},
      {"random.hysteresis", {"-", "narrowband | auxiliary: how a spring-slider is linearized"}},
      {"random.solver", {"-", "newton | substitution (the seed's iteration)"}},
      {"random.psd_w_min", {"rad/s", "lowest frequency of the PSD table"}},
      {"random.psd_w_max", {"rad/s", "highest frequency of the PSD table"}},
      {"random.rms_band", {"rad/s", "lo, hi: also the rms over this band (band_rms_...)"}},
      {"random.psd_points", {"-", "points of the PSD table, in [2, 1000000]"}},
      {"random.rel_tol", {"-", "relative tolerance of the frequency-domain integrals"}},
      {"random.input_units", {"-", "unit of the input, for the outputs"}},
      {"random.length_unit_m", {"m", "metres per model length unit (spatial spectra are in SI)"}},
      {"random.level", {"-", "ERRI B176 level: high | low"}},
      {"random.direction", {"-", "lateral | vertical (ERRI), alignment | profile (FRA)"}},
      {"random.Omega_min", {"rad/m", "FRA spectrum cut below this wavenumber"}},
      {"random.mc_samples", {"-", "Monte Carlo paths (validate), in [2, 1000000]; paths x knots above 2e8 needs --force-large"}},
      {"random.mc_duration", {"s", "length of each Monte Carlo path; its noise knots above 400 MB need --force-large"}},
      {"random.mc_step", {"s", "spacing of the noise knots"}},
      {"random.mc_seed", {"-", "random seed of the Monte Carlo paths"}},
      {"simulate.rtol", {"-", "CVODE relative tolerance"}},
      {"simulate.atol", {"model units", "CVODE absolute tolerance"}},
      {"simulate.method", {"-", "bdf | adams"}},
      {"simulate.friction", {"-", "events (exact stick-slip switching) | regularised (tanh)"}},
      {"simulate.eps", {"velocity", "regularisation velocity of friction = regularised"}},
      {"simulate.max_periods", {"-", "periods simulated before a run counts as unsettled, in [5, 100000]"}},
      {"simulate.tol", {"-", "per-period relative amplitude change that counts as settled"}},
      {"simulate.floquet", {"-", "true | false: Floquet multipliers of settled orbits"}},
      {"simulate.ramp_rates", {"{p}/s", "ramp-down rates of validate, slowest last"}},
      {"simulate.ramp_stop", {"-", "hunting has stopped below this fraction of the start amplitude"}},
      {"simulate.sweep_points", {"-", "frequencies of validate's stepped sweeps, in [3, 10000]; 2 x sweep_points x max_periods above 2e6 needs --force-large"}},
      {"simulate.harmonics", {"-", "harmonic-balance orders validate compares with the exact folds"}},
      {"simulate.shoot_rtol", {"-", "CVODES relative tolerance of the exact periodic orbits (shoot, validate)"}},
      {"simulate.shoot_max_points", {"-", "exact periodic orbits per direction (shoot, validate)"}},
      {"simulate.shoot_method", {"-", "CVODES method of the exact periodic orbits: bdf (default) or adams (shoot, validate)"}},
      {"model.type", {"-", "wheelset_deadband | wheelset_geometry | rayleigh | matrix | vehicle"}},
      {"model.name", {"-", "model name in the outputs"}},
      {"model.units", {"-", "the unit system, as text for the outputs"}},
      {"model.parameter", {"-", "base parameter continued by hunting (vehicle models)"}},
      {"model.inputs", {"-", "track inputs (names)"}},
      {"model.input_units", {"-", "unit of the inputs (one for all or one each)"}},
      {"model.lag", {"s", "delay of each input (expressions, e.g. 2*L_T/V)"}},
      {"matrix.name", {"-", "model name in the outputs"}},
      {"matrix.parameter", {"-", "the continuation parameter's name"}},
      {"matrix.parameter_unit", {"-", "its unit"}},
      {"matrix.units", {"-", "the unit system, as text for the outputs"}},
      {"matrix.dofs", {"-", "degrees of freedom (names)"}},
      {"matrix.dof_units", {"-", "unit of each DOF (one for all or one each)"}},
      {"matrix.inputs", {"-", "inputs (names)"}},
      {"matrix.input_units", {"-", "unit of each input"}},
      {"matrix.M", {"mass", "mass matrix (rows by ';'; entries c0 + c1 p + c2/p)"}},
      {"matrix.C", {"force s/DOF", "damping matrix"}},
      {"matrix.K", {"force/DOF", "stiffness matrix"}},
      {"matrix.B", {"force/input", "input matrix of u"}},
      {"matrix.Bd", {"force s/input", "input matrix of u'"}},
      {"matrix.lag", {"s", "delay of each input"}},
      {"body.dofs", {"-", "the body's degrees of freedom"}},
      {"body.mass", {"mass, inertia", "one mass or inertia per DOF"}},
      {"body.units", {"-", "unit of each DOF (one for all or one each)"}},
      {"inertia.mass", {"mass", "mass or inertia moving with `motion`"}},
      {"inertia.motion", {"-", "linear combination of DOFs it moves with"}},
      {"connection.kind", {"-", "linear or an element kind (dfcont df --list)"}},
      {"connection.k", {"force/length", "stiffness of a linear connection"}},
      {"connection.c", {"force s/length", "damping of a linear connection"}},
      {"connection.z", {"-", "input: combination of DOFs and inputs"}},
      {"connection.zdot", {"-", "velocity part of the input"}},
      {"connection.on", {"-", "where the force acts (default: z's combination)"}},
      {"element.kind", {"-", "element kind (dfcont df --list)"}},
      {"element.c", {"-", "input z = c.q + d.q' (per DOF)"}},
      {"element.d", {"-", "velocity part of the input (per DOF)"}},
      {"element.b", {"-", "where the element's force enters (per DOF)"}},
      {"element.g", {"-", "input part of z: g.u (per input)"}},
      {"element.gd", {"-", "input-rate part of z: gd.u' (per input)"}},
      {"wheelset.lateral", {"-", "the wheelset's lateral displacement as a combination of DOFs"}},
      {"wheelset.yaw", {"-", "its yaw angle as a combination of DOFs"}},
      {"wheelset.rail", {"-", "the rail input it runs on"}},
      {"wheelset.speed", {"{p}", "forward speed (default V)"}},
      {"wheelset.flange_K", {"force/length", "flange stiffness"}},
      {"wheelset.flange_delta", {"length", "flange clearance"}},
      {"wheelset.roll_creepage", {"-", "true (default): the roll rate r0 phi' in the lateral creepage (Figure 2-21); false: eqs 2-15/2-16"}},
      {"wheelset.geometry", {"-", "wheel/rail geometry table (instead of lambda, a1, Delta1)"}},
      {"wheelset.interp", {"-", "interpolation of the geometry table"}},
      {"wheelset.geometry_unit", {"-", "length unit of the table when 'geometry' names a geometry case (.ini)"}},
      {"wheelset.geometry_set", {"-", "overrides of that geometry case, KEY=VALUE separated by ';'"}},
      // Geometry cases (dfcont geometry).
      {"wheel.profile", {"-", "s1002 (analytic sections) or a CSV point table (y, z)"}},
      {"wheel.profile_right", {"-", "the right wheel's profile when it differs"}},
      {"wheel.r0", {"mm", "tape-circle radius"}},
      {"wheel.r0_right", {"mm", "the right wheel's tape-circle radius"}},
      {"wheel.step", {"mm", "sampling of an analytic profile, in [0.01, 1]"}},
      {"wheel.z_down", {"-", "the table's z points down"}},
      {"wheel.mirror", {"-", "the table's y is positive towards the track centre"}},
      {"rail.profile", {"-", "uic60 (arcs, un-inclined) or a CSV point table (y, z)"}},
      {"rail.inclination", {"-", "slope the rail is turned towards the track centre (1:40 = 0.025)"}},
      {"rail.step", {"mm", "sampling of an analytic profile, in [0.01, 1]"}},
      {"rail.z_down", {"-", "the table's z points down"}},
      {"rail.mirror", {"-", "the table's y is positive towards the track centre"}},
      {"track.gauge", {"mm", "track gauge between the gauge points"}},
      {"track.gauge_height", {"mm", "gauge point below the rail top"}},
      {"track.flange_back", {"mm", "distance between the wheels' back faces"}},
      {"track.tape_offset", {"mm", "back face to tape circle"}},
      {"track.roll", {"-", "true: the wheelset rolls until both wheels touch; false: kept level"}},
      {"track.yaw", {"rad", "wheelset yaw angle (added to yaw_per_mm y)"}},
      {"track.yaw_per_mm", {"rad/mm", "yaw proportional to the lateral shift y"}},
      {"table.y_min", {"mm", "first lateral displacement"}},
      {"table.y_max", {"mm", "last lateral displacement"}},
      {"table.points", {"-", "lateral displacements tabulated"}},
      {"table.unit", {"-", "length unit of the written tables (mm, m, in, ft)"}},
      {"table.amplitudes", {"mm", "amplitudes of the equivalent conicity (default 1 to 7.5 mm)"}},
      {"table.two_point_tol", {"mm", "a second gap minimum this close is a second contact"}},
      // Study files (dfcont study).
      {"study.base", {"-", "the base case every point starts from"}},
      {"study.analysis", {"-", "hunting | forced | random | shoot"}},
      {"study.combine", {"-", "product (every combination) | zip (the lists side by side)"}},
      {"study.threads", {"-", "threads (0: every core)"}},
      {"study.lookup", {"-", "CSV of per-point values, rows keyed by the grid names it has"}},
      {"study.lookup_text", {"-", "text columns of the lookup besides the keys"}},
      {"plot.curves", {"-", "grid names drawn as families: one curve per value, one figure per other combination"}},
      {"grid.*", {"-", "a grid name and its values"}},
      {"derived.*", {"-", "a per-point value: expression of the numeric names before it (muParser)"}},
      {"set.*", {"-", "a base-case key each point sets: template with {name} for the point's values"}},
  };
  return d;
}

// The doc of a key of a named section ("connection.yaw.k" -> "connection.k"), of a shared
// analysis key, or of an element parameter (from the element kind's own help).
std::optional<Doc> find_doc(const std::string& key, const std::map<std::string, std::string>& kinds) {
  const auto& d = docs();
  if (auto it = d.find(key); it != d.end()) return it->second;
  const auto first = key.find('.'), last = key.rfind('.');
  const std::string section = key.substr(0, first), name = key.substr(last + 1);
  if (auto it = d.find(section + "." + name); it != d.end()) return it->second;
  if (section == "hunting" || section == "forced" || section == "random")
    if (auto it = d.find("*." + name); it != d.end()) return it->second;
  if (auto k = kinds.find(key.substr(0, last)); k != kinds.end())
    for (const auto& info : elements::element_catalog())
      if (info.kind == k->second)
        for (const auto& p : info.params)
          if (p.name == name) return Doc{"", p.help};
  return std::nullopt;
}

// A geometry case ([wheel], [rail], [track], [table]; no model) or a study file, read by its
// reader; the study's own names ([grid], [derived], [set]) by their section's doc.
std::vector<KeyInfo> other_key_docs(io::CaseConfig& cfg, bool study) {
  if (study) read_study(cfg);
  else geometry::read_track_case(cfg);
  cfg.finish();
  std::vector<KeyInfo> out;
  for (const auto& u : cfg.uses()) {
    KeyInfo k{u.key, u.value, "", "", u.is_default};
    auto d = find_doc(u.key, {});
    if (!d) d = find_doc(u.key.substr(0, u.key.find('.')) + ".*", {});
    if (d) k.unit = d->unit, k.meaning = d->meaning;
    out.push_back(k);
  }
  return out;
}

}  // namespace

std::vector<KeyInfo> case_key_docs(const std::string& path, const std::vector<std::string>& overrides) {
  io::CaseConfig cfg(path, overrides);
  auto has = [&](const std::string& name) {
    const auto v = cfg.sections(name);
    return std::find(v.begin(), v.end(), name) != v.end();
  };
  if (!has("model") && has("study")) return other_key_docs(cfg, true);
  if (!has("model") && has("wheel")) return other_key_docs(cfg, false);
  const Case c = read_case(cfg);
  const std::vector<io::CaseConfig::KeyUse> uses = cfg.uses();
  const model::Model& m = c.model;
  std::map<std::string, std::string> kinds;  // element sections and their kinds
  for (const auto& u : uses)
    if (u.key.size() > 5 && u.key.compare(u.key.size() - 5, 5, ".kind") == 0) kinds[u.key.substr(0, u.key.size() - 5)] = u.value;
  const std::map<std::string, std::string> units = {
      {"{p}", m.parameters().has(m.parameter()) ? m.parameters().at(m.parameter()).unit : ""},
      {"{ref}", c.hunting ? m.dof_unit(c.hunting->ref_dof) : ""},
      {"{out}", c.forced ? m.dof_unit(c.forced->output_dof) : ""},
      {"{in}", m.input_unit()}};
  const models::KeyLocator comments(path);
  std::vector<KeyInfo> out;
  for (const auto& u : uses) {
    KeyInfo k{u.key, u.value, "", "", u.is_default};
    const std::string name = u.key.substr(u.key.rfind('.') + 1);
    if (m.parameters().has(name) && (u.key.rfind("parameters.", 0) == 0 || u.key.rfind("wheelset.", 0) == 0 ||
                                     u.key.rfind("rayleigh.", 0) == 0 || u.key.rfind("model.", 0) == 0)) {
      k.unit = m.parameters().at(name).unit;
      k.meaning = m.parameters().at(name).description;
      if (!k.unit.empty() && k.meaning.rfind(k.unit + ",", 0) == 0)  // a [parameters] comment: "unit, meaning"
        k.meaning = io::trim(k.meaning.substr(k.unit.size() + 1));
    } else if (u.key.rfind("parameters.", 0) == 0) {
      // A derived parameter: its comment in the case file, "unit, meaning".
      const std::string text = comments.comment(u.key);
      const auto comma = text.find(',');
      k.unit = io::trim(text.substr(0, comma));
      k.meaning = comma == std::string::npos ? "derived parameter" : io::trim(text.substr(comma + 1));
    } else if (const auto d = find_doc(u.key, kinds)) {
      k.unit = d->unit;
      for (const auto& [ph, v] : units)
        for (std::size_t at = k.unit.find(ph); at != std::string::npos; at = k.unit.find(ph))
          k.unit.replace(at, ph.size(), v.empty() ? "units of the case" : v);
      k.meaning = d->meaning;
    }
    out.push_back(k);
  }
  return out;
}

}  // namespace dfcont::analysis
