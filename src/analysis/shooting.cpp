#include "dfcont/analysis/shooting.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>

#include "dfcont/error.hpp"
#include "dfcont/analysis/steps.hpp"
#include "dfcont/io/progress.hpp"

namespace dfcont::analysis {

namespace {
constexpr double kPi = std::numbers::pi;
// The amplitudes that end an exact branch are located to this fraction: finer buys nothing at
// an end, and costs a dozen orbits more.
constexpr double kEndEvent = 1e-5;
// DF points tried as the exact branch's start before falling back to the first.
constexpr std::size_t kStartTries = 4;

std::vector<std::string> state_names(const model::Model& m, const simulation::HybridOde& ode) {
  std::vector<std::string> s = m.dofs();
  for (const auto& d : m.dofs()) s.push_back(d + "_rate");
  for (int k = 2 * m.n(); k < ode.size(); ++k) s.push_back("slider" + std::to_string(k - 2 * m.n()));
  return s;
}

std::string unit_of(const model::Model& m, const std::string& name) {
  return m.parameters().has(name) ? m.parameters().at(name).unit : "";
}
}  // namespace

Shooter::Shooter(const model::Model& m, const ShootOptions& o, const simulation::Input* forcing,
                 simulation::HybridOde::Continued continued)
    : ode(m), options(o.steps) {
  options.reuse_jacobian = true;  // a Jacobian is a monodromy: an integration with N + 1 sensitivities
  // Four aids for hunting branches (the fourth, samples read from the sensitivity runs, is set
  // below). Forced ones go without: with them the exact report lost folds that it finds
  // without (the hardening Duffing oscillator's upper fold; the rock-and-roll cars' first folds,
  // which the samples' output stops alone lose: they move the located contact events by round-off).
  if (forcing == nullptr) {
    // Each corrector iterate is an integration: a predictor bent by the branch's curvature
    // saves one or two a step.
    options.curved_predictor = true;
    // A Newton step beyond the unknowns' typical sizes has left the orbit the guess stood for,
    // and the period map there (a speed of the wrong sign) can cost CVODES its step budget.
    options.max_correction = 1.0;
    // The residual tolerance (1e-8) leaves a converged orbit's parameter uncertain at about
    // 1e-9: a fold where the orbit grazes a contact is located to that, not bisected further.
    options.turning_tol = 1e-9;
    // Options::corner_steps stays off: taken across corners, the exact branches of the
    // tabulated-geometry wheelsets run on past folds that validate's part matching (folds counted
    // from the small-amplitude end) cannot place, and it then pairs DF points with other arms.
  }
  if (forcing) ode.set_input(*forcing);
  ode.continue_in(continued);
  problems::ShootingSetup s;
  s.autonomous = forcing == nullptr;
  s.segments = o.segments;
  s.flow.derivatives = o.derivatives;
  s.flow.integrator.rtol = o.rtol;
  s.flow.integrator.atol = o.atol;
  s.flow.integrator.adams = o.adams;
  s.flow.integrator.stability_limit_detection = true;
  s.states = state_names(m, ode);
  s.recorded = m.n();
  s.sample_sensitivity_runs = forcing == nullptr;
  s.state_units = m.dof_units;
  for (const auto& u : m.dof_units) s.state_units.push_back(u.empty() ? "1/s" : u + "/s");
  if (s.autonomous) {
    s.parameter = m.parameter(), s.parameter_unit = unit_of(m, m.parameter());
  } else if (continued == simulation::HybridOde::Continued::frequency) {
    s.parameter = "omega", s.parameter_unit = "rad/s", s.period_from_parameter = true;
  } else {
    s.parameter = "input_amplitude", s.period = 2.0 * kPi / forcing->w;
  }
  orbit = std::make_unique<problems::PeriodicOrbit>(ode, s);
  floquet = std::make_unique<problems::Floquet>(*orbit);
  options.stability = floquet.get();
}

core::VectorXd Shooter::from_harmonic(const model::VectorXcd& X, double w, double p) {
  const auto& s = orbit->setup();
  ode.set_continued(p);
  const double T = 2.0 * kPi / w;
  const double t0 = s.autonomous ? -0.5 * kPi / w : 0.0;  // X_ref real: q_ref = 0 rising at w t = -pi/2
  std::vector<std::vector<double>> starts;
  for (int m = 0; m < s.segments; ++m) starts.push_back(ode.harmonic_state(X, w, t0 + m * T / s.segments));
  // State scales: the largest value over the guessed cycle, floored per kind (DOFs, rates, sliders).
  std::vector<double> sc(static_cast<std::size_t>(ode.size()), 0.0);
  for (int k = 0; k < 64; ++k) {
    const auto y = ode.harmonic_state(X, w, t0 + k * T / 64);
    for (std::size_t i = 0; i < y.size(); ++i) sc[i] = std::max(sc[i], std::fabs(y[i]));
  }
  const int n = ode.n();
  auto floor_group = [&](int a, int b) {
    double mx = 0.0;
    for (int i = a; i < b; ++i) mx = std::max(mx, sc[static_cast<std::size_t>(i)]);
    for (int i = a; i < b; ++i) sc[static_cast<std::size_t>(i)] = std::max(sc[static_cast<std::size_t>(i)], 1e-3 * mx + 1e-300);
  };
  floor_group(0, n), floor_group(n, 2 * n), floor_group(2 * n, ode.size());
  // A DOF at rest by symmetry (bounce under pure roll input) is measured against the element
  // inputs it shares with the moving DOFs, so that its scaled state stays of order one when it
  // starts to move (wheel lift).
  const model::Matrices mt = ode.model().at(s.autonomous ? p : ode.model().parameter_value());
  const std::vector<double> moving = sc;
  for (std::size_t e = 0; e < mt.c.size(); ++e)
    for (int j = 0; j < n; ++j) {
      if (mt.c[e](j) == 0.0) continue;
      for (int part : {0, n}) {  // positions, then rates
        double z = 0.0;
        for (int k = 0; k < n; ++k)
          if (k != j) z += std::fabs(mt.c[e](k)) * moving[static_cast<std::size_t>(part + k)];
        auto& v = sc[static_cast<std::size_t>(part + j)];
        v = std::max(v, 0.1 * z / std::fabs(mt.c[e](j)));
      }
    }
  for (int i = 2 * n; i < ode.size(); ++i)  // a slider that never moves: its range sets its size
    if (sc[static_cast<std::size_t>(i)] < 1e-200) sc[static_cast<std::size_t>(i)] = sc[0];
  orbit->set_state_scale(sc);
  orbit->set_pins(starts[0]);
  orbit->set_scales(T, std::max(std::fabs(p), 1e-12));
  if (s.autonomous) starts[0][static_cast<std::size_t>(s.section)] = s.section_value;
  return orbit->pack(starts, T, p);
}

std::optional<core::VectorXd> Shooter::from_simulation(const std::vector<double>& y0, double T, double p,
                                                      int periods) {
  const auto& s = orbit->setup();
  ode.set_continued(p);
  const std::size_t k = static_cast<std::size_t>(s.section);
  simulation::IntegratorOptions io = s.flow.integrator;
  io.modes_from_state = true;
  simulation::Integrator in(ode, 0.0, y0, io);
  in.advance(periods * T);
  // Rising crossings of the section, located between samples by linear interpolation and then
  // reached by integrating to that time (the state there lies within the sampling error of it).
  const int per = 400;
  std::vector<double> times;
  double t_prev = in.t(), v_prev = in.y()[k] - s.section_value;
  for (int i = 1; i <= 3 * per && times.size() < 2; ++i) {
    in.advance(periods * T + T * i / per);
    const double v = in.y()[k] - s.section_value;
    if (v_prev < 0.0 && v >= 0.0) times.push_back(t_prev + (in.t() - t_prev) * v_prev / (v_prev - v));
    t_prev = in.t(), v_prev = v;
  }
  if (times.size() < 2) return std::nullopt;
  simulation::Integrator again(ode, 0.0, y0, io);
  again.advance(times[0], true);
  std::vector<std::vector<double>> starts{again.y()};
  const double Tn = times[1] - times[0];
  for (int m = 1; m < s.segments; ++m) {
    again.advance(times[0] + m * Tn / s.segments, true);
    starts.push_back(again.y());
  }
  starts[0][k] = s.section_value;
  orbit->set_pins(starts[0]);
  return orbit->pack(starts, Tn, p);
}

std::optional<core::VectorXd> Shooter::correct(const core::VectorXd& x0, std::string* why) const {
  const core::Correction c = core::correct(*orbit, x0, orbit->ip(), options);
  if (!c.ok) {
    if (why) *why = c.why.empty() ? "residual above " + fmt(options.tol) + " after " + std::to_string(c.iterations) + " iterates" : c.why;
    return std::nullopt;
  }
  return c.x;
}

namespace {

// Candidate starts: the DF-stable points at least 2 % above the lowest DF fold (Newton at a
// fold is singular), lowest first; then the stable points nearer the fold, farthest from it
// first (a short stable arm, as on the tabulated-geometry wheelsets); else the first branch's start.
std::vector<const core::Row*> hunting_starts(const core::BranchRecord& df, const model::Model& m) {
  const core::Row* fold = lowest_fold(df, m);
  const int kp = df.column(m.parameter());
  auto par = [kp](const core::Row* r) { return r->values[static_cast<std::size_t>(kp)]; };
  std::vector<const core::Row*> clear, near;
  for (const core::Row* r : df.points())
    if (r->spectrum.stable()) (fold && par(r) < 1.02 * par(fold) ? near : clear).push_back(r);
  std::sort(clear.begin(), clear.end(), [&](const core::Row* a, const core::Row* b) { return par(a) < par(b); });
  std::sort(near.begin(), near.end(), [&](const core::Row* a, const core::Row* b) { return par(a) > par(b); });
  clear.insert(clear.end(), near.begin(), near.end());
  if (!clear.empty()) return clear;
  if (df.branches.empty() || df.rows.empty()) throw NothingFound("shoot: the DF branch has no points to start from");
  return {&df.rows[df.branches.front().start_row]};
}

// At a fold the monodromy has a Jordan block at 1 (the trivial multiplier and the one crossing):
// round-off splits it into a pair 1 +- sqrt(eps) that may come out complex, so a stability change
// where a fold lies (same parameter to 1e-7) is the fold's, whatever the pair looks like.
void classify(core::BranchRecord& r) {
  const auto folds = r.rows_of(core::SpecialKind::fold);
  for (auto& s : r.specials) {
    if (s.kind != core::SpecialKind::stability_change) continue;
    const double p = r.rows[s.row].values[0];
    const bool at_fold = std::any_of(folds.begin(), folds.end(), [&](const core::Row* f) {
      return f->branch == s.branch && std::fabs(f->values[0] - p) <= 1e-7 * std::max(std::fabs(p), 1e-300);
    });
    s.detail = at_fold ? "fold" : problems::classify_multiplier_crossing(r.rows[s.row].spectrum);
    double mu = 0.0, best = 1e300;
    for (const auto& v : r.rows[s.row].spectrum.values)
      if (std::fabs(std::abs(v) - 1.0) < best) best = std::fabs(std::abs(v) - 1.0), mu = std::arg(v);
    s.values.push_back({"multiplier_angle_deg", mu * 180.0 / kPi});
  }
}

void progress(bool quiet, const std::string& what) {
  if (!quiet) std::cerr << "shoot: " << what << "\n";
}

// Progress along a branch of exact orbits (each a shooting solve), with the parameter reached.
void report_points(core::Options& opt, bool quiet, const problems::PeriodicOrbit& po) {
  analysis::report_points(opt, quiet, "shoot: orbits",
                          [&po](const core::VectorXd& x) { return po.setup().parameter + " = " + fmt(x(po.ip())); });
}

}  // namespace

core::BranchRecord shoot_hunting(const model::Model& m, const HuntingOptions& ho, const core::BranchRecord& df,
                                 const ShootOptions& o) {
  Shooter sh(m, o, nullptr, simulation::HybridOde::Continued::parameter);
  const problems::LimitCycle lc(m, ho.ref_dof);
  const auto& po = *sh.orbit;
  const std::string ref = m.dofs()[static_cast<std::size_t>(ho.ref_dof)];
  const double A_lo = ho.A_min > 0.0 ? ho.A_min : 1e-3 * ho.A_max;
  auto amplitude = [&po, &ho](const core::VectorXd& x) {
    std::vector<double> row;
    po.record(x, row);
    return row[3 + static_cast<std::size_t>(ho.ref_dof)];
  };
  // The first candidate whose exact orbit Newton finds as a limit cycle: a DF cycle near a fold
  // can lead Newton to the equilibrium instead (then the branch would be the trivial one).
  // Steps in the parameter sized by its range when the start sits near zero.
  auto set_scales = [&](const core::Row& r) {
    const double p = r.x(lc.ip()), w = r.x(lc.iw());
    sh.orbit->set_scales(2.0 * kPi / w, std::max(std::fabs(p), 0.05 * (ho.p_max - ho.p_min)));
  };
  // The orbit's scales and state scales from DF row r, and its guess.
  auto prepare = [&](const core::Row& r) {
    set_scales(r);
    return sh.from_harmonic(lc.X(r.x), r.x(lc.iw()), r.x(lc.ip()));
  };
  const auto starts = hunting_starts(df, m);
  const core::Row* chosen = nullptr;
  core::VectorXd guess;
  for (std::size_t k = 0; starts.size() > 1 && k < starts.size() && k < kStartTries && !chosen; ++k) {
    guess = prepare(*starts[k]);
    std::string why;
    const auto x = sh.correct(guess, &why);
    if (x && amplitude(*x) > A_lo) chosen = starts[k], guess = *x;  // the branch starts from the orbit found
    else progress(o.quiet, "the DF orbit at " + m.parameter() + " = " + fmt(starts[k]->x(lc.ip())) +
                               (x ? " leads Newton to the equilibrium" : " does not converge (" + why + ")") +
                               "; trying the next");
  }
  if (!chosen) guess = prepare(*(chosen = starts.front()));  // its own scales, not the last tried
  const core::Row& start = *chosen;
  const double p0 = start.x(lc.ip()), w0 = start.x(lc.iw());
  set_scales(start);  // a correction may have moved them
  progress(o.quiet, "start from the DF orbit at " + m.parameter() + " = " + fmt(p0) + ", frequency " +
                        fmt(w0 / (2 * kPi)) + " Hz");
  core::Options opt = sh.options;
  opt.monitors = {core::fold_monitor(po.ip(), m.parameter()),
                  core::bound_monitor(po.ip(), ho.p_min, ho.p_max, m.parameter()),
                  core::event_monitor("amplitude A_max", [&](const core::VectorXd& x) { return amplitude(x) - ho.A_max; }, true, kEndEvent),
                  core::event_monitor("amplitude A_min", [&](const core::VectorXd& x) { return amplitude(x) - A_lo; }, true, kEndEvent),
                  core::stability_monitor()};
  report_points(opt, o.quiet, po);
  core::VectorXd dir = core::VectorXd::Zero(po.dim());
  dir(po.ip()) = 1.0;
  core::Branch b = core::trace_both_ways(po, guess, dir, opt, po.ip());
  std::string started = "the DF orbit";
  if (b.points.empty() && start.spectrum.stable()) {
    // A DF cycle too far from the exact one for Newton: let a forward run settle from it.
    progress(o.quiet, "the DF orbit did not converge (" + b.stop_reason + "); starting from a forward run of 60 periods");
    const auto sim = sh.from_simulation(sh.orbit->segment_start(guess, 0), 2.0 * kPi / w0, p0, 60);
    if (sim) {
      b = core::trace_both_ways(po, *sim, dir, opt, po.ip());
      started = "a forward run from the DF orbit";
    }
  }
  core::BranchRecord r = core::make_record(po, "shoot_hunting", m.name(), m.units(), "branch", "branch", opt.tol);
  r.stability = sh.floquet->name();
  core::append_branch(r, po, b, "exact orbits from " + started + " at " + m.parameter() + " = " + fmt(p0, unit_of(m, m.parameter())));
  r.branches.back().values = {{"df_branch", start.branch}};  // pairs it with the DF (and HB) branch it started from
  classify(r);
  progress(o.quiet, std::to_string(b.points.size()) + " orbits; ends: " + b.start_stop_reason + " | " + b.stop_reason);
  // The lowest parameter of any exact orbit found: the exact nonlinear critical speed when a
  // fold is there (a stability change located beside it may lie a location tolerance lower).
  const int kp = r.column(m.parameter());
  auto par = [kp](const core::Row* row) { return row->values[static_cast<std::size_t>(kp)]; };
  const core::Row *low = nullptr, *fold = nullptr;
  for (const auto& row : r.rows)
    if (!low || par(&row) < par(low)) low = &row;
  for (const core::Row* f : r.rows_of(core::SpecialKind::fold))
    if (!fold || par(f) < par(fold)) fold = f;
  const std::string unit = unit_of(m, m.parameter());
  if (fold && par(fold) <= par(low) + 1e-6 * std::fabs(par(low)))
    r.set("exact_critical_speed", par(fold), unit,
          "lowest fold of the exact periodic-orbit branch: below it no limit cycle of this branch exists");
  else
    r.set("exact_critical_speed", std::nullopt, unit,
          low ? "the branch has no fold at its lowest parameter (" + (low->label.empty() ? std::string("point") : low->label) +
                    " at " + fmt(par(low)) + ")"
              : "no exact orbit converged");
  if (const core::Row* f = lowest_fold(df, m))
    r.set("df_critical_speed", f->values[static_cast<std::size_t>(df.column(m.parameter()))], unit, "lowest DF fold");
  r.set("start_parameter", p0, unit, "DF point the exact branch started from");
  r.set("start_df_branch", start.branch, "", "the DF branch of that point");
  r.set("segments", o.segments, "", std::string("monodromy: ") + simulation::derivatives_name(o.derivatives));
  r.plot = {"Exact periodic orbits (shooting) and the DF hunting locus", m.parameter(), "h1_" + ref, {}, false, false,
            "", "first-harmonic amplitude of " + ref, {"exact_critical_speed"}};
  core::add_overlay(r, df, m.parameter(), "amp_" + ref, "DF");
  r.series_label = "exact";
  return r;
}

core::BranchRecord shoot_forced(const model::Model& m, const ForcedOptions& fo, const core::BranchRecord& df,
                                const ShootOptions& o) {
  const bool freq = fo.sweep == problems::Sweep::frequency;
  core::BranchRecord r;
  bool first = true;
  for (const auto& bi : df.branches) {
    if (bi.rows == 0) continue;
    const core::Row& start = df.rows[bi.start_row];
    const double w = df.value(bi.start_row, "omega"), AR = df.value(bi.start_row, "input_amplitude");
    const simulation::Input in{w, AR, fo.shape, nullptr};
    Shooter sh(m, o, &in, freq ? simulation::HybridOde::Continued::frequency : simulation::HybridOde::Continued::amplitude);
    model::VectorXcd shape(m.ni());
    for (int k = 0; k < m.ni(); ++k) shape(k) = fo.shape[static_cast<std::size_t>(k)];
    const problems::ForcedResponse fr(m, shape, fo.sweep, freq ? AR : w);
    const core::VectorXd guess = sh.from_harmonic(fr.X(start.x), w, freq ? w : AR);
    sh.orbit->set_scales(2.0 * kPi / w, std::max(std::fabs(freq ? w : AR), 0.05 * (freq ? fo.w_max - fo.w_min : fo.AR_max)));
    const auto& po = *sh.orbit;
    core::Options opt = sh.options;
    const double lo = freq ? fo.w_min : 0.0, hi = freq ? fo.w_max : fo.AR_max;
    opt.monitors = {core::fold_monitor(po.ip(), po.setup().parameter), core::bound_monitor(po.ip(), lo, hi, po.setup().parameter),
                    core::stability_monitor()};
    report_points(opt, o.quiet, po);
    core::VectorXd dir = core::VectorXd::Zero(po.dim());
    dir(po.ip()) = 1.0;
    progress(o.quiet, "branch " + bi.description + ": start at " + po.setup().parameter + " = " + fmt(freq ? w : AR));
    core::Branch b = core::trace_both_ways(po, guess, dir, opt, po.ip());
    if (b.points.empty() && start.spectrum.stable()) {
      // The forcing fixes the phase: the state a forward run reaches after whole periods is a guess.
      progress(o.quiet, "the DF orbit did not converge (" + b.stop_reason + "); starting from a forward run of 100 periods");
      simulation::IntegratorOptions io = po.setup().flow.integrator;
      io.modes_from_state = true;
      std::vector<std::vector<double>> starts;
      try {
        simulation::Integrator run(sh.ode, 0.0, po.segment_start(guess, 0), io);
        const double T = 2.0 * kPi / w;
        run.advance(100 * T, true);
        for (int k = 0; k < o.segments; ++k) {
          starts.push_back(run.y());
          run.advance(100 * T + (k + 1) * T / o.segments, true);
        }
        b = core::trace_both_ways(po, po.pack(starts, T, freq ? w : AR), dir, opt, po.ip());
      } catch (const Error& e) {
        b.stop_reason += "; the forward run failed too: " + std::string(e.what());
      }
    }
    if (first) {
      r = core::make_record(po, "shoot_forced", m.name(), m.units(), "branch", "branch", opt.tol);
      r.stability = sh.floquet->name();
      first = false;
    }
    core::append_branch(r, po, b, "exact orbits, " + bi.description);
    r.branches.back().values = {{freq ? "input_amplitude" : "omega", freq ? AR : w}};  // pairs it with other methods' branches
    progress(o.quiet, std::to_string(b.points.size()) + " orbits; ends: " + b.start_stop_reason + " | " + b.stop_reason);
  }
  if (first) throw Error("shoot: the DF forced record has no branch to start from");
  classify(r);
  const std::string out = "h1_" + m.dofs()[static_cast<std::size_t>(fo.output_dof)];
  const std::string x = freq ? "omega" : "input_amplitude";
  r.set("segments", o.segments, "", std::string("monodromy: ") + simulation::derivatives_name(o.derivatives));
  r.plot = {"Exact periodic orbits (shooting) and the DF forced response", x, out, {}, false, false, "",
            "first-harmonic amplitude of " + m.dofs()[static_cast<std::size_t>(fo.output_dof)], {}};
  // DF "amplitude" is the first-harmonic amplitude of the output DOF.
  core::add_overlay(r, df, x, "amplitude", "DF");
  r.series_label = "exact";
  return r;
}

}  // namespace dfcont::analysis
