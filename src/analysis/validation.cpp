#include "dfcont/analysis/validation.hpp"
#include "dfcont/io/progress.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <optional>

#include "dfcont/error.hpp"

namespace dfcont::analysis {

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void aggregate(Validation& v) {
  std::vector<double> ea, ef;
  for (const auto& p : v.points) {
    if (std::isfinite(p.amplitude_error)) ea.push_back(std::fabs(p.amplitude_error));
    if (std::isfinite(p.frequency_error)) ef.push_back(std::fabs(p.frequency_error));
    v.agreements += p.verdict == "agrees";
    v.comparable += p.verdict != "not comparable";
  }
  auto stats = [](std::vector<double> e, double& mx, double& med) {
    if (e.empty()) {
      mx = med = kNaN;
      return;
    }
    std::sort(e.begin(), e.end());
    mx = e.back();
    med = e.size() % 2 ? e[e.size() / 2] : 0.5 * (e[e.size() / 2 - 1] + e[e.size() / 2]);
  };
  stats(ea, v.max_amplitude_error, v.median_amplitude_error);
  stats(ef, v.max_frequency_error, v.median_frequency_error);
}

}  // namespace


std::vector<std::size_t> pick_points(std::size_t count, const std::vector<std::size_t>& near_folds, int n) {
  std::vector<std::size_t> idx(near_folds.begin(), near_folds.end());
  const int spread = std::max(n - static_cast<int>(idx.size()), 0);
  for (int i = 0; i < spread && count > 0; ++i)
    idx.push_back(static_cast<std::size_t>(std::llround(static_cast<double>(count - 1) * (i + 0.5) / spread)));
  std::sort(idx.begin(), idx.end());
  idx.erase(std::unique(idx.begin(), idx.end()), idx.end());
  return idx;
}

SimRun simulate_from(const model::Model& m, double p, const model::VectorXcd& X, double w, bool forced,
                     const simulation::Input& input, const SimSettings& s, int ref) {
  simulation::HybridOde ode(m, s.ode);
  ode.set_parameter(p);
  ode.set_input(input);
  simulation::SteadyOptions so;
  so.period = 2.0 * M_PI / w;
  so.forced = forced;
  so.ref = ref;
  so.max_periods = s.max_periods;
  so.tol = s.tol;
  so.integrator = s.integrator;
  const Eigen::VectorXd q = X.real(), v = (model::cplx(0.0, w) * X).real();
  SimRun r;
  r.steady = simulation::run_to_steady(ode, 0.0, ode.initial_state(q, v), so);
  r.floquet_max = kNaN;
  if (s.floquet && r.steady.outcome == "periodic" && r.steady.frequency > 0.0) {
    const double T = forced ? so.period : 2.0 * M_PI / r.steady.frequency;
    const auto f = simulation::floquet(ode, r.steady.t_end, r.steady.y_end, T, !forced, s.integrator, ref);
    r.floquet_max = f.max_modulus;
    r.floquet_stable = f.stable;
  }
  return r;
}

namespace {

// A DF point as validation uses it, read from a branch record.
struct LocusPoint {
  double p = 0.0, A = 0.0, w = 0.0;
  model::VectorXcd X;
  bool stable = false;
};
// Speed ramp-down from a settled hunting state: the speed where the per-period amplitude has
// fallen below the fraction ramp_stop of its value at the start of the ramp.
RampResult ramp_down(const model::Model& m, const HuntingOptions& ho, const LocusPoint& start, double rate,
                     const SimSettings& s) {
  const auto t0 = std::chrono::steady_clock::now();
  RampResult rr{rate, kNaN, 0.0, {}};
  SimSettings no_floquet = s;
  no_floquet.floquet = false;
  const SimRun settle = simulate_from(m, start.p, start.X, start.w, false, {}, no_floquet, ho.ref_dof);
  simulation::HybridOde ode(m, s.ode);
  const double t = settle.steady.t_end;
  ode.set_parameter(start.p + rate * t, -rate);  // p(t_end) = start speed, falling
  simulation::Integrator in(ode, t, settle.steady.y_end, s.integrator);
  const double T = 2.0 * M_PI / start.w, A0 = settle.steady.amplitude[static_cast<std::size_t>(ho.ref_dof)];
  const int samples = 48;
  while (ode.parameter(in.t()) > ho.p_min) {
    double lo = 1e300, hi = -1e300;
    const double ts = in.t();
    for (int i = 1; i <= samples; ++i) {
      in.advance(ts + T * i / samples);
      const double y = in.y()[static_cast<std::size_t>(ho.ref_dof)];
      lo = std::min(lo, y), hi = std::max(hi, y);
    }
    rr.trace.emplace_back(ode.parameter(in.t()), 0.5 * (hi - lo));
    if (0.5 * (hi - lo) < s.ramp_stop * A0) {
      rr.stop = ode.parameter(in.t());
      break;
    }
  }
  rr.cpu_ms = ms_since(t0);
  return rr;
}

double extrapolate_stop(const std::vector<RampResult>& r) {
  if (r.size() < 3) return r.empty() ? kNaN : r.back().stop;
  const double v1 = r[r.size() - 3].stop, v2 = r[r.size() - 2].stop, v3 = r.back().stop;
  const bool halving = std::fabs(r[r.size() - 2].rate / r[r.size() - 3].rate - 0.5) < 1e-9 &&
                       std::fabs(r.back().rate / r[r.size() - 2].rate - 0.5) < 1e-9;
  const double q = (v3 - v2) / (v2 - v1);
  if (!halving || !std::isfinite(q) || !(q > 0.0 && q < 1.0)) return kNaN;
  return v3 + (v3 - v2) * q / (1.0 - q);
}

}  // namespace

namespace {

// A branch's rows in order from its small-amplitude (hunting) or low-frequency (forced) end,
// each with the number of folds passed before it: the part of the branch it lies on.
struct Placed {
  const core::Row* row;
  int part;
};
// A located fold of a branch (a jump of a forced response is one).
bool at_fold(const core::Row& row) { return row.label == "fold" || row.label == "jump_up" || row.label == "jump_down"; }

std::vector<Placed> place(const core::BranchRecord& r, int branch, const std::string& order_by) {
  std::vector<const core::Row*> rows;
  for (const auto& row : r.rows)
    if (row.branch == branch) rows.push_back(&row);
  const int k = r.column(order_by);
  if (rows.size() > 1 && rows.front()->values[static_cast<std::size_t>(k)] > rows.back()->values[static_cast<std::size_t>(k)])
    std::reverse(rows.begin(), rows.end());
  std::vector<Placed> out;
  int part = 0;
  for (const core::Row* row : rows) {
    if (at_fold(*row)) ++part;
    else out.push_back({row, part});
  }
  return out;
}

// The exact orbit at parameter p on part `part` of the exact branch: Newton at fixed p from the
// linear interpolation of the two exact points that bracket p there.
std::optional<core::VectorXd> exact_at(const Shooter& sh, const std::vector<Placed>& exact, int part, double p,
                                       std::string& why) {
  const int ip = sh.orbit->ip();
  double lo = 1e300, hi = -1e300;
  for (std::size_t i = 0; i + 1 < exact.size(); ++i) {
    if (exact[i].part != part) continue;
    const auto &a = exact[i].row->x, &b = exact[i + 1].row->x;
    lo = std::min(lo, a(ip)), hi = std::max(hi, a(ip));
    if (exact[i + 1].part != part || (a(ip) - p) * (b(ip) - p) > 0.0) continue;
    const double s = a(ip) == b(ip) ? 0.0 : (p - a(ip)) / (b(ip) - a(ip));
    core::VectorXd x = a + s * (b - a);
    x(ip) = p;
    if (auto c = sh.correct(x)) return c;
    why = "the exact orbit at this parameter did not converge";
    return std::nullopt;
  }
  why = lo > hi ? "the exact branch has no orbits on this part of the branch"
                : "outside the exact orbits on this part of the branch (" + fmt(lo) + " to " + fmt(hi) + ")";
  return std::nullopt;
}

// Compares a DF point with its exact orbit (amplitude: the first harmonic of DOF `dof`).
void compare(ValidationPoint& vp, const Shooter& sh, const std::optional<core::VectorXd>& x, int dof,
             bool frequency) {
  if (!x) {
    vp.verdict = "not comparable";
    vp.exact_amplitude = vp.exact_p2p = vp.exact_frequency = vp.amplitude_error = vp.frequency_error =
        vp.max_multiplier = kNaN;
    return;
  }
  std::vector<double> row;
  sh.orbit->record(*x, row);
  const std::size_t n = static_cast<std::size_t>(sh.orbit->setup().recorded);
  vp.exact_p2p = row[3 + static_cast<std::size_t>(dof)];
  vp.exact_amplitude = row[3 + n + static_cast<std::size_t>(dof)];
  vp.exact_frequency = 2.0 * M_PI / row[1];
  // An "orbit" at rounding-level amplitude is the equilibrium (a linear system's neutral family
  // collapses onto it): there is no exact limit cycle to compare with.
  if (!(vp.exact_amplitude > 1e-8 * vp.df_amplitude)) {
    vp.verdict = "not comparable";
    vp.reason = "the exact solver converged to the equilibrium (amplitude " + fmt(vp.exact_amplitude) +
                "), not to a limit cycle";
    vp.amplitude_error = vp.frequency_error = vp.max_multiplier = kNaN;
    return;
  }
  const core::Spectrum sp = (*sh.floquet)(*x);
  vp.exact_stable = sp.stable();
  vp.grazing = static_cast<int>(sh.orbit->grazing_last());
  vp.max_multiplier = sp.diagnostics.empty() ? kNaN : sp.diagnostics[0].second;
  vp.amplitude_error = vp.exact_amplitude / vp.df_amplitude - 1.0;
  vp.frequency_error = frequency ? vp.exact_frequency / vp.df_frequency - 1.0 : kNaN;
  std::vector<std::string> off;
  if (!vp.df_marginal && vp.df_stable != vp.exact_stable)
    off.push_back(std::string("stability: DF ") + (vp.df_stable ? "stable" : "unstable") + ", exact " +
                  (vp.exact_stable ? "stable" : "unstable"));
  auto pct = [](double e) {
    char b[32];
    std::snprintf(b, sizeof b, "%+.1f %%", 100.0 * e);
    return std::string(b);
  };
  if (std::fabs(vp.amplitude_error) > kAgree) off.push_back("amplitude " + pct(vp.amplitude_error));
  if (frequency && std::fabs(vp.frequency_error) > kAgree) off.push_back("frequency " + pct(vp.frequency_error));
  vp.verdict = off.empty() ? "agrees" : "disagrees";
  vp.reason.clear();
  for (const auto& o : off) vp.reason += (vp.reason.empty() ? "" : "; ") + o;
  if (vp.grazing > 0) vp.reason += (vp.reason.empty() ? "" : "; ") + std::string("grazing event: multipliers one-sided");
  if (vp.df_marginal) vp.reason += (vp.reason.empty() ? "" : "; ") + std::string("DF marginal (its critical eigenvalue crosses zero here): stability not compared");
}

// A located fold, jump or change of stability of the DF branch: where its critical eigenvalue
// crosses zero, so neither stable nor unstable.
bool marginal(const core::Row& row) { return at_fold(row) || row.label == "stability_change"; }

// DF points picked along a placed DF branch (n spread, plus those next to each fold).
std::vector<std::size_t> picks(const std::vector<Placed>& df, int n) {
  std::vector<std::size_t> near;
  for (std::size_t i = 1; i < df.size(); ++i)
    if (df[i].part != df[i - 1].part) near.push_back(i - 1), near.push_back(i);
  return pick_points(df.size(), near, n);
}

void progress(const SimSettings& s, const std::string& what) {
  if (!s.quiet) std::cerr << "validate: " << what << "\n";
}

// Traces the exact branch into v (timed) and returns the shooting options used, for corrections.
template <class Shoot>
ShootOptions exact_branch(Validation& v, const SimSettings& s, Shoot&& shoot) {
  ShootOptions so;
  so.quiet = s.quiet;
  so.rtol = s.shoot_rtol;
  so.steps.max_points = s.shoot_max_points;
  so.adams = s.shoot_adams;
  progress(s, "exact periodic orbits by shooting from the DF branch");
  const auto t0 = std::chrono::steady_clock::now();
  v.exact = shoot(so);
  v.exact_cpu_ms = ms_since(t0);
  return so;
}

}  // namespace

std::vector<RampResult> ramp_downs(const model::Model& m, const HuntingOptions& ho, const core::BranchRecord& rec,
                                   double aim, const SimSettings& s) {
  std::vector<RampResult> out;
  problems::LimitCycle lc(m, ho.ref_dof);
  const core::Row* start = nullptr;
  for (const core::Row* r : rec.points())
    if (r->spectrum.stable() && (!start || std::fabs(r->x(lc.ip()) - aim) < std::fabs(start->x(lc.ip()) - aim)))
      start = r;
  if (!start || !std::isfinite(aim)) return out;
  // The DF cycle at the aimed speed itself, so that the ramps do not depend on where the locus's
  // steps fell; the nearest stable point when Newton does not reach it from there.
  core::VectorXd x = start->x;
  x(lc.ip()) = aim;
  lc.set_reference(start->x);
  if (const core::Correction c = core::correct(lc, x, lc.ip(), ho.steps); c.ok && c.x(lc.iA()) > 0.0) x = c.x;
  else x = start->x;
  const LocusPoint lp{x(lc.ip()), x(lc.iA()), x(lc.iw()), lc.X(x), true};
  for (double rate : s.ramp_rates) {
    out.push_back(ramp_down(m, ho, lp, rate, s));
    progress(s, "ramp-down at " + fmt(rate) + " per s from " + fmt(lp.p) + ": hunting stopped at " + fmt(out.back().stop));
  }
  return out;
}

double ramp_limit(const std::vector<RampResult>& r) { return extrapolate_stop(r); }

Validation validate_hunting(const model::Model& m, const HuntingOptions& ho, const core::BranchRecord& rec,
                            const SimSettings& s, int n) {
  Validation v;
  const auto* crit = rec.result("nonlinear_critical_speed");
  v.df_critical = crit && crit->value ? *crit->value : kNaN;
  const auto* linear = rec.result("linear_critical_speed");
  const double lin = linear && linear->value ? *linear->value : kNaN;
  const ShootOptions so = exact_branch(v, s, [&](const ShootOptions& o) { return shoot_hunting(m, ho, rec, o); });
  const auto* ec = v.exact.result("exact_critical_speed");
  v.exact_critical = ec && ec->value ? *ec->value : kNaN;
  const int df_branch = static_cast<int>(v.exact.number("start_df_branch"));
  const std::string ref = m.dofs()[static_cast<std::size_t>(ho.ref_dof)];
  const auto df = place(rec, df_branch, "amplitude");
  const auto exact = v.exact.branches.empty() ? std::vector<Placed>{} : place(v.exact, 0, "amp_" + ref);
  const problems::LimitCycle lc(m, ho.ref_dof);
  Shooter sh(m, so, nullptr, simulation::HybridOde::Continued::parameter);
  const auto idx = picks(df, n);
  io::Progress bar("validate: point", static_cast<int>(idx.size()), s.quiet, 0.0);
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const Placed& d = df[idx[k]];
    const auto t0 = std::chrono::steady_clock::now();
    ValidationPoint vp;
    const core::VectorXd& x = d.row->x;
    vp.p = x(lc.ip());
    vp.df_amplitude = x(lc.iA());
    vp.df_frequency = x(lc.iw());
    vp.df_stable = d.row->spectrum.stable();
    vp.df_marginal = marginal(*d.row);
    sh.from_harmonic(lc.X(x), vp.df_frequency, vp.p);  // the state scales of this orbit
    std::optional<core::VectorXd> ex;
    // Below every kink the DF cycles form a neutral family at the linear critical speed: any
    // amplitude, so no isolated exact orbit to compare with (an exact one there is another cycle).
    if (std::isfinite(lin) && std::fabs(vp.p - lin) <= 1e-7 * std::fabs(lin))
      vp.reason = "on the linear part of the locus (a neutral family at the linear critical speed)";
    else
      ex = exact_at(sh, exact, d.part, vp.p, vp.reason);
    compare(vp, sh, ex, ho.ref_dof, true);
    vp.cpu_ms = ms_since(t0);
    bar.step(static_cast<int>(k + 1), m.parameter() + " = " + fmt(vp.p) + ": " + vp.verdict +
                                          (vp.reason.empty() ? "" : ", " + vp.reason));
    v.points.push_back(vp);
  }
  // The industry procedure: ramp-downs from a stable cycle above the lowest fold.
  // Ramps start above the exact fold, else the DF one, else the lowest DF cycle (a locus cut off
  // at a bound has no critical speed but still a speed where cycles are known).
  double aim = std::isfinite(v.exact_critical) ? v.exact_critical : v.df_critical;
  if (!std::isfinite(aim))
    for (double p : rec.values(m.parameter(), true)) aim = std::isfinite(aim) ? std::min(aim, p) : p;
  v.ramps = ramp_downs(m, ho, rec, 1.1 * aim, s);
  v.ramp_critical = ramp_limit(v.ramps);
  v.ramp_bias = v.ramp_critical / v.exact_critical - 1.0;
  aggregate(v);
  return v;
}

namespace {

std::vector<std::pair<double, double>> stepped_sweep(const model::Model& m, const ForcedOptions& fo,
                                                     const SimSettings& s, bool up) {
  std::vector<std::pair<double, double>> out;
  const int N = s.sweep_points;
  const double AR = fo.amplitudes.front();
  problems::ForcedResponse fr(m, model::VectorXcd::Ones(m.ni()), fo.sweep, AR);
  std::vector<double> state;
  double t = 0.0, prev_w = 0.0;
  io::Progress bar(std::string("validate: stepped sweep ") + (up ? "up" : "down"), N, s.quiet);
  for (int i = 0; i < N; ++i) {
    const double w = up ? fo.w_min + (fo.w_max - fo.w_min) * i / (N - 1) : fo.w_max - (fo.w_max - fo.w_min) * i / (N - 1);
    simulation::HybridOde ode(m, s.ode);
    ode.set_input({w, AR, fo.shape, nullptr});
    if (state.empty()) {
      const model::VectorXcd X = fr.linear_response(w, AR);
      state = ode.initial_state(X.real(), (model::cplx(0.0, w) * X).real());
    }
    simulation::SteadyOptions so;
    so.period = 2.0 * M_PI / w;
    so.forced = true;
    so.ref = fo.output_dof;
    so.max_periods = s.max_periods;
    so.tol = s.tol;
    so.integrator = s.integrator;
    // Continue in time with the forcing phase continuous: u = cos(w t) at the new frequency
    // starts where the old one left off (a phase jump would kick the state across basins).
    t = prev_w > 0.0 ? t * prev_w / w : t;
    const auto st = simulation::run_to_steady(ode, t, state, so);
    state = st.y_end;
    t = st.t_end;
    prev_w = w;
    out.emplace_back(w, st.amplitude[static_cast<std::size_t>(fo.output_dof)]);
    char wt[32];
    std::snprintf(wt, sizeof wt, "w = %.4g rad/s", w);
    bar.step(i + 1, wt);
  }
  return out;
}

// Frequencies (midpoints) where successive steps of a sweep change the amplitude by a jump: by
// more than 1.5x and by more than a fifth of the sweep's largest amplitude (small responses far
// from resonance change fast in ratio without jumping).
std::vector<double> jumps(const std::vector<std::pair<double, double>>& sw) {
  double top = 0.0;
  for (const auto& p : sw) top = std::max(top, p.second);
  std::vector<double> j;
  for (std::size_t i = 1; i < sw.size(); ++i) {
    const double a = sw[i - 1].second, b = sw[i].second, r = b / std::max(a, 1e-300);
    if ((r > 1.5 || r < 1.0 / 1.5) && std::fabs(b - a) > 0.2 * top) j.push_back(0.5 * (sw[i].first + sw[i - 1].first));
  }
  return j;
}

}  // namespace

Validation validate_forced(const model::Model& m, const ForcedOptions& fo, const core::BranchRecord& rec,
                           const SimSettings& s, int n) {
  Validation v;
  for (const auto& sp : rec.specials)
    if ((sp.kind == core::SpecialKind::jump_up || sp.kind == core::SpecialKind::jump_down) &&
        rec.value(sp.row, "input_amplitude") == fo.amplitudes.front())
      v.df_jumps.push_back(rec.value(sp.row, "omega"));
  const ShootOptions so = exact_branch(v, s, [&](const ShootOptions& o) { return shoot_forced(m, fo, rec, o); });
  const bool freq = fo.sweep == problems::Sweep::frequency;
  const std::string x_col = freq ? "omega" : "input_amplitude";
  for (const core::Row* f : v.exact.rows_of(core::SpecialKind::fold))
    if (f->branch == 0) v.exact_folds.push_back(f->values[0]);
  model::VectorXcd shape(m.ni());
  for (int k = 0; k < m.ni(); ++k) shape(k) = fo.shape[static_cast<std::size_t>(k)];
  for (std::size_t b = 0; b < rec.branches.size() && b < v.exact.branches.size(); ++b) {
    const auto df = place(rec, rec.branches[b].id, x_col);
    const auto exact = place(v.exact, v.exact.branches[b].id, x_col);
    if (df.empty()) continue;
    const double w0 = df.front().row->values[static_cast<std::size_t>(rec.column("omega"))];
    const double AR = df.front().row->values[static_cast<std::size_t>(rec.column("input_amplitude"))];
    const simulation::Input in{w0, AR, fo.shape, nullptr};
    Shooter sh(m, so, &in, freq ? simulation::HybridOde::Continued::frequency : simulation::HybridOde::Continued::amplitude);
    const problems::ForcedResponse fr(m, shape, fo.sweep, freq ? AR : w0);
    const auto idx = picks(df, n);
    io::Progress bar("validate: point", static_cast<int>(idx.size()), s.quiet, 0.0);
    for (std::size_t k = 0; k < idx.size(); ++k) {
      const core::Row& row = *df[idx[k]].row;
      const auto t0 = std::chrono::steady_clock::now();
      ValidationPoint vp;
      const double w = rec.value(static_cast<std::size_t>(&row - rec.rows.data()), "omega");
      const double ar = rec.value(static_cast<std::size_t>(&row - rec.rows.data()), "input_amplitude");
      vp.p = freq ? w : ar;
      vp.df_amplitude = std::abs(fr.X(row.x)(fo.output_dof));
      vp.df_frequency = w;
      vp.df_stable = row.spectrum.stable();
      vp.df_marginal = marginal(row);
      sh.from_harmonic(fr.X(row.x), w, vp.p);
      std::optional<core::VectorXd> ex = exact_at(sh, exact, df[idx[k]].part, vp.p, vp.reason);
      compare(vp, sh, ex, fo.output_dof, false);
      vp.cpu_ms = ms_since(t0);
      bar.step(static_cast<int>(k + 1), x_col + " = " + fmt(vp.p) + ": " + vp.verdict + (vp.reason.empty() ? "" : ", " + vp.reason));
      v.points.push_back(vp);
    }
  }
  progress(s, "stepped sweeps up and down (" + std::to_string(s.sweep_points) + " frequencies each)");
  v.sweep_up = stepped_sweep(m, fo, s, true);
  v.sweep_down = stepped_sweep(m, fo, s, false);
  v.jumps_up = jumps(v.sweep_up);
  v.jumps_down = jumps(v.sweep_down);
  aggregate(v);
  return v;
}

MonteCarlo monte_carlo(const model::Model& m, const RandomOptions& o, const RandomResult& sl, const SimSettings& s,
                       int samples, double duration, double step, std::uint64_t seed) {
  const auto t0 = std::chrono::steady_clock::now();
  if (samples < 2) throw Error("Monte Carlo: needs at least 2 sample paths (for a confidence interval)");
  MonteCarlo mc;
  mc.samples = samples, mc.duration = duration, mc.step = step, mc.seed = seed;
  const int n = m.n(), ne = static_cast<int>(m.elements.size()), nq = n + ne;
  const bool track = o.input.kind == problems::RandomInput::Kind::track;
  if (o.input.kind == problems::RandomInput::Kind::spatial)
    throw Error("Monte Carlo: sample paths are generated for white noise and the first-order track filter only");
  const double Q = track ? M_PI * o.input.K * m.parameter_value() : o.input.Q;
  const double transient = 0.1 * duration, dt_out = 5.0 * step;
  double lag = 0.0;
  const model::Matrices mats = m.at(m.parameter_value());
  if (mats.lag.size()) lag = mats.lag.maxCoeff();
  // A delayed input's knots fall between the path's own: their offsets within a step, where the
  // integration stops too (a rate input, Bd u', jumps there).
  std::vector<double> offsets;
  for (Eigen::Index k = 0; k < mats.lag.size(); ++k)
    if (const double off = std::fmod(mats.lag(k), step); off > 1e-9 * step && off < step * (1.0 - 1e-9)) offsets.push_back(off);
  // The path's rate enters the vector field itself (Bd u', or an element's gd.u'): it jumps at
  // every knot, and the integration restarts there.
  bool rate_input = mats.Bd.size() > 0 && !mats.Bd.isZero(0.0);
  for (const auto& gd : mats.gd) rate_input = rate_input || (gd.size() > 0 && !gd.isZero(0.0));
  std::sort(offsets.begin(), offsets.end());
  offsets.erase(std::unique(offsets.begin(), offsets.end()), offsets.end());
  Eigen::MatrixXd ms(samples, nq);  // mean square of each quantity on each path
  io::Progress mc_bar("monte carlo: path", samples, s.quiet, 0.0);
  for (int k = 0; k < samples; ++k) {
    const std::uint64_t sd = seed + static_cast<std::uint64_t>(k);
    const double len = duration + transient + lag + 1.0;
    auto sig = std::make_shared<const simulation::SampledSignal>(
        track ? simulation::ou_process(Q, o.input.w0, step, len, sd) : simulation::white_noise(Q, step, len, sd));
    simulation::HybridOde ode(m, s.ode);
    ode.set_input({0.0, 0.0, o.input.shape, sig});
    // The path's slope jumps at every knot: integrate knot to knot (no error-control fight with
    // the kinks); tolerances no tighter than the noise model deserves.
    simulation::IntegratorOptions io = s.integrator;
    io.rtol = std::max(io.rtol, 1e-7);
    io.atol = std::max(io.atol, 1e-10);
    simulation::Integrator in(ode, 0.0, ode.initial_state(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)), io);
    const long knots_transient = std::lround((lag + transient) / step), every = std::lround(dt_out / step);
    const long knots = knots_transient + std::lround(duration / step);
    auto stop = [&](double t) {
      in.advance(t, true);
      if (rate_input) in.restart();
    };
    auto to_knot = [&](long i) {  // from knot i - 1 to knot i, through the delayed inputs' knots
      for (double off : offsets) stop(static_cast<double>(i - 1) * step + off);
      stop(static_cast<double>(i) * step);
    };
    for (long i = 1; i <= knots_transient; ++i) to_knot(i);
    Eigen::VectorXd acc = Eigen::VectorXd::Zero(nq);
    long count = 0;
    for (long i = knots_transient + 1; i <= knots; ++i) {
      to_knot(i);
      if ((i - knots_transient) % every != 0) continue;
      ++count;
      for (int j = 0; j < n; ++j) acc(j) += in.y()[static_cast<std::size_t>(j)] * in.y()[static_cast<std::size_t>(j)];
      for (int e = 0; e < ne; ++e) {
        const double z = ode.element_input(e, in.t(), in.y().data());
        acc(n + e) += z * z;
      }
    }
    ms.row(k) = acc.transpose() / static_cast<double>(count);
    if (std::getenv("DFCONT_MC_TRACE")) std::cerr << "path " << k << " mean squares " << ms.row(k) << "\n";
    mc_bar.step(k + 1, "seed " + std::to_string(sd));
  }
  for (int i = 0; i < nq; ++i) {
    const double mean = ms.col(i).mean();
    const double var = (ms.col(i).array() - mean).square().sum() / (samples - 1);
    const double rms = std::sqrt(mean), se = std::sqrt(var / samples);
    MonteCarloRow row;
    row.label = i < n ? m.dofs()[static_cast<std::size_t>(i)] : "input of " + m.elements[static_cast<std::size_t>(i - n)].element->name();
    row.linearized = i < n ? sl.stats.rms_q(i) : sl.stats.rms_input(i - n);
    row.simulated = rms;
    row.ci95 = 1.96 * se / (2.0 * std::max(rms, 1e-300));  // on the rms: d rms = d(ms) / (2 rms)
    mc.rows.push_back(row);
  }
  mc.cpu_ms = ms_since(t0);
  return mc;
}

namespace {

// What pairs a branch of one record with a branch of another: its value `fixed` (a forced sweep's
// input amplitude: harmonic balance may trace one amplitude in several pieces; the DF branch
// exact hunting orbits started from), from the branch's values or its first row, or its id when
// `fixed` is empty or neither has it (DF and harmonic-balance loci: one branch per DF branch).
double branch_key(const core::BranchRecord& r, int id, const std::string& fixed) {
  if (fixed.empty()) return id;
  for (const auto& [name, value] : r.branches[static_cast<std::size_t>(id)].values)
    if (name == fixed) return value;
  for (std::size_t k = 0; k < r.columns.size(); ++k)
    if (r.columns[k].name == fixed)
      for (const auto& row : r.rows)
        if (row.branch == id) return row.values[k];
  return id;
}

template <class Trace>
std::vector<HarmonicRow> harmonic_rows(const model::Model& m, const std::vector<int>& orders, const Validation& v,
                                       const std::string& x, const std::string& out, const std::string& fixed,
                                       Trace&& trace) {
  std::vector<HarmonicRow> rows;
  if (orders.empty()) return rows;
  std::vector<int> all{0};  // the DF first
  all.insert(all.end(), orders.begin(), orders.end());
  auto same = [](double a, double b) { return std::fabs(a - b) <= 1e-12 * std::max(std::fabs(a), 1.0); };
  for (int H : all) {
    std::optional<problems::HarmonicSetup> hs;
    if (H > 0) hs = problems::HarmonicSetup{H, 0, false};
    const std::clock_t t0 = std::clock();
    const core::BranchRecord r = trace(hs);
    const double ms = 1e3 * double(std::clock() - t0) / CLOCKS_PER_SEC;
    std::vector<double> key(r.branches.size()), exact_key(v.exact.branches.size()), keys;
    for (const auto& b : r.branches) key[static_cast<std::size_t>(b.id)] = branch_key(r, b.id, fixed);
    for (const auto& b : v.exact.branches) exact_key[static_cast<std::size_t>(b.id)] = branch_key(v.exact, b.id, fixed);
    for (const auto& b : r.branches) {
      const double k = key[static_cast<std::size_t>(b.id)];
      if (std::any_of(keys.begin(), keys.end(), [&](double seen) { return same(seen, k); })) continue;
      keys.push_back(k);
      HarmonicRow row;
      row.H = H, row.N = hs ? problems::HarmonicSetup::default_samples(m, H) : 0, row.cpu_ms = ms;
      row.branch = static_cast<int>(keys.size()) - 1;  // the id when keyed by id
      auto mine = [&](int id) { return same(key[static_cast<std::size_t>(id)], k); };
      for (const auto& sp : r.specials)
        if (mine(sp.branch) && (sp.kind == core::SpecialKind::fold || sp.kind == core::SpecialKind::jump_up ||
                                sp.kind == core::SpecialKind::jump_down))
          row.folds.push_back(r.value(sp.row, x));
      for (const core::Row* f : v.exact.rows_of(core::SpecialKind::fold))
        if (same(exact_key[static_cast<std::size_t>(f->branch)], k))
          row.exact.push_back(f->values[static_cast<std::size_t>(v.exact.column(x))]);
      std::sort(row.folds.begin(), row.folds.end());
      std::sort(row.exact.begin(), row.exact.end());
      const int ka = r.column(out);
      for (const core::Row* p : r.points()) {
        if (!mine(p->branch)) continue;
        row.peak = std::max(row.peak, p->values[static_cast<std::size_t>(ka)]);
        for (std::size_t c = 0; c < r.columns.size(); ++c)
          if (r.columns[c].name.rfind("lift_", 0) == 0) row.lift = std::max(row.lift, p->values[c]);
      }
      if (row.folds.empty())
        for (const auto& c : r.branches)
          if (mine(c.id) && row.note.find(c.stop_reason) == std::string::npos)
            row.note += (row.note.empty() ? "" : "; ") + c.stop_reason;
      rows.push_back(row);
    }
  }
  return rows;
}

}  // namespace

std::vector<HarmonicRow> harmonic_hunting(const model::Model& m, const HuntingOptions& ho, const Validation& v,
                                          const std::vector<int>& orders) {
  return harmonic_rows(m, orders, v, m.parameter(), "amplitude", "df_branch", [&](const std::optional<problems::HarmonicSetup>& h) {
    HuntingOptions o = ho;
    o.quiet = true;
    o.harmonics = h;
    return trace_hunting(m, o);
  });
}

std::vector<HarmonicRow> harmonic_forced(const model::Model& m, const ForcedOptions& fo, const Validation& v,
                                         const std::vector<int>& orders) {
  const std::string fixed = fo.sweep == problems::Sweep::frequency ? "input_amplitude" : "";
  return harmonic_rows(m, orders, v, "omega", "amplitude", fixed, [&](const std::optional<problems::HarmonicSetup>& h) {
    ForcedOptions o = fo;
    o.quiet = true;
    o.harmonics = h;
    return trace_forced(m, o);
  });
}

}  // namespace dfcont::analysis
