#include "dfcont/analysis/validation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>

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
    v.agreements += p.agree;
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

// The simulated verdict: started on the DF cycle, the motion settled on a periodic orbit near it
// (hunting: amplitude within 50 %, the DF's own error can be tens of percent; forced: the first
// harmonic within 25 % of the DF response, phase included, which tells the middle branch of an
// S-curve from the upper one), and Floquet agrees. `miss` is that distance.
void judge(ValidationPoint& vp, const SimRun& run, bool compare_frequency, double miss) {
  const auto& st = run.steady;
  vp.outcome = st.outcome;
  vp.events = st.events;
  vp.floquet_max = run.floquet_max;
  const bool landed = st.outcome == "periodic" && miss < (compare_frequency ? 0.5 : 0.25);
  vp.sim_verdict = landed && (std::isnan(run.floquet_max) || run.floquet_stable) ? "stable" : "unstable";
  if (landed) {
    vp.amplitude_error = vp.sim_amplitude / vp.df_amplitude - 1.0;
    vp.frequency_error = compare_frequency ? vp.sim_frequency / vp.df_frequency - 1.0 : kNaN;
  } else {
    vp.amplitude_error = vp.frequency_error = kNaN;
  }
  vp.agree = vp.sim_verdict == vp.df_verdict;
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
std::vector<LocusPoint> locus_points(const core::BranchRecord& r, const model::Model& m, int ref) {
  const problems::LimitCycle lc(m, ref);
  std::vector<LocusPoint> out;
  auto add = [&](const core::Row& row) {
    if (!row.label.empty() && row.label != "bound") return;
    const auto& x = row.x;
    out.push_back({x(lc.ip()), x(lc.iA()), x(lc.iw()), lc.X(x), row.spectrum.stable()});
  };
  // Each branch from its start outwards, then the other half from the start: the order in
  // which points are picked for simulation (as validation/REPORT.md was made).
  for (const auto& b : r.branches) {
    if (b.rows == 0) continue;
    std::size_t first = b.start_row, last = b.start_row;
    while (first > 0 && r.rows[first - 1].branch == b.id) --first;
    while (last + 1 < r.rows.size() && r.rows[last + 1].branch == b.id) ++last;
    for (std::size_t i = b.start_row; i <= last; ++i) add(r.rows[i]);
    for (std::size_t i = b.start_row; i-- > first;) add(r.rows[i]);
  }
  return out;
}
struct ForcedPoint {
  double w = 0.0, AR = 0.0, amplitude = 0.0;
  model::VectorXcd X;
  bool stable = false;
};
std::vector<ForcedPoint> forced_points(const core::BranchRecord& r, const model::Model& m) {
  std::vector<ForcedPoint> out;
  const int kw = r.column("omega"), ka = r.column("input_amplitude"), kamp = r.column("amplitude");
  for (const core::Row* row : r.points()) {
    model::VectorXcd X(m.n());
    for (int j = 0; j < m.n(); ++j) X(j) = model::cplx(row->x(2 * j), row->x(2 * j + 1));
    auto v = [&](int k) { return row->values[static_cast<std::size_t>(k)]; };
    out.push_back({v(kw), v(ka), v(kamp), X, row->spectrum.stable()});
  }
  return out;
}

std::size_t nearest(const std::vector<LocusPoint>& pts, double p, double A) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < pts.size(); ++i)
    if (std::hypot((pts[i].p - p) / p, (pts[i].A - A) / A) < std::hypot((pts[best].p - p) / p, (pts[best].A - A) / A))
      best = i;
  return best;
}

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

Validation validate_hunting(const model::Model& m, const HuntingOptions& ho, const core::BranchRecord& rec,
                            const SimSettings& s, int n) {
  Validation v;
  const std::vector<LocusPoint> pts = locus_points(rec, m, ho.ref_dof);
  const auto* crit = rec.result("nonlinear_critical_speed");
  v.df_critical = crit && crit->value ? *crit->value : 0.0;
  std::vector<std::size_t> near;
  const auto folds = rec.rows_of(core::SpecialKind::fold);
  const int kp = rec.column(m.parameter()), ka = rec.column("amplitude");
  for (const core::Row* f : folds)
    near.push_back(nearest(pts, f->values[static_cast<std::size_t>(kp)], f->values[static_cast<std::size_t>(ka)]));
  const auto idx = pick_points(pts.size(), near, n);
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const LocusPoint& pt = pts[idx[k]];
    const auto t0 = std::chrono::steady_clock::now();
    const SimRun run = simulate_from(m, pt.p, pt.X, pt.w, false, {}, s, ho.ref_dof);
    ValidationPoint vp;
    vp.p = pt.p;
    vp.df_amplitude = pt.A;
    vp.df_frequency = pt.w;
    vp.sim_amplitude = run.steady.amplitude[static_cast<std::size_t>(ho.ref_dof)];
    vp.sim_frequency = run.steady.frequency;
    vp.df_verdict = pt.stable ? "stable" : "unstable";
    judge(vp, run, true, std::fabs(vp.sim_amplitude / vp.df_amplitude - 1.0));
    vp.cpu_ms = ms_since(t0);
    if (!s.quiet)
      std::cerr << "validate: point " << k + 1 << "/" << idx.size() << " at " << m.parameter() << " = " << pt.p
                << ": DF " << vp.df_verdict << ", simulation " << vp.outcome << " (" << vp.sim_verdict << ")\n";
    v.points.push_back(vp);
  }
  // Ramp-down from a stable cycle above the lowest fold.
  const LocusPoint* start = nullptr;
  if (!folds.empty())
    for (const auto& pt : pts)
      if (pt.stable && (!start || std::fabs(pt.p - 1.1 * v.df_critical) < std::fabs(start->p - 1.1 * v.df_critical)))
        start = &pt;
  if (start)
    for (double rate : s.ramp_rates) {
      v.ramps.push_back(ramp_down(m, ho, *start, rate, s));
      if (!s.quiet)
        std::cerr << "validate: ramp-down at " << rate << " per s from " << start->p << ": hunting stopped at "
                  << v.ramps.back().stop << "\n";
    }
  v.sim_critical = extrapolate_stop(v.ramps);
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
  const std::vector<ForcedPoint> pts = forced_points(rec, m);
  std::vector<std::size_t> near;
  for (const auto& sp : rec.specials) {
    if (sp.kind != core::SpecialKind::fold && sp.kind != core::SpecialKind::jump_up && sp.kind != core::SpecialKind::jump_down)
      continue;
    const double fw = rec.value(sp.row, "omega"), fa = rec.value(sp.row, "amplitude");
    std::size_t best = 0;
    for (std::size_t i = 1; i < pts.size(); ++i)
      if (std::hypot(pts[i].w - fw, pts[i].amplitude - fa) < std::hypot(pts[best].w - fw, pts[best].amplitude - fa))
        best = i;
    near.push_back(best);
    if (sp.kind != core::SpecialKind::fold && rec.value(sp.row, "input_amplitude") == fo.amplitudes.front())
      v.df_jumps.push_back(fw);
  }
  const auto idx = pick_points(pts.size(), near, n);
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const ForcedPoint& pt = pts[idx[k]];
    const auto t0 = std::chrono::steady_clock::now();
    const SimRun run = simulate_from(m, m.parameter_value(), pt.X, pt.w, true, {pt.w, pt.AR, fo.shape, nullptr}, s,
                                     fo.output_dof);
    ValidationPoint vp;
    vp.p = pt.w;
    vp.df_amplitude = pt.amplitude;
    vp.df_frequency = vp.sim_frequency = pt.w;
    vp.sim_amplitude = run.steady.amplitude[static_cast<std::size_t>(fo.output_dof)];
    vp.df_verdict = pt.stable ? "stable" : "unstable";
    const auto& h = run.steady.first_harmonic;
    const double miss = h.empty() ? 1.0 : std::abs(h[static_cast<std::size_t>(fo.output_dof)] - pt.X(fo.output_dof)) /
                                              std::abs(pt.X(fo.output_dof));
    judge(vp, run, false, miss);
    vp.cpu_ms = ms_since(t0);
    if (!s.quiet)
      std::cerr << "validate: point " << k + 1 << "/" << idx.size() << " at w = " << pt.w << ": DF " << vp.df_verdict
                << ", simulation " << vp.outcome << " (" << vp.sim_verdict << ")\n";
    v.points.push_back(vp);
  }
  if (!s.quiet) std::cerr << "validate: stepped sweeps up and down (" << s.sweep_points << " frequencies each)\n";
  v.sweep_up = stepped_sweep(m, fo, s, true);
  v.sweep_down = stepped_sweep(m, fo, s, false);
  for (const auto& sw : {v.sweep_up, v.sweep_down})
    for (double j : jumps(sw)) v.sim_jumps.push_back(j);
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
  Eigen::MatrixXd ms(samples, nq);  // mean square of each quantity on each path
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
    for (long i = 1; i <= knots_transient; ++i) in.advance(static_cast<double>(i) * step, true);
    Eigen::VectorXd acc = Eigen::VectorXd::Zero(nq);
    long count = 0;
    for (long i = knots_transient + 1; i <= knots; ++i) {
      in.advance(static_cast<double>(i) * step, true);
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
    if (!s.quiet) std::cerr << "monte carlo: path " << k + 1 << "/" << samples << " (seed " << sd << ")\n";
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

}  // namespace dfcont::analysis
