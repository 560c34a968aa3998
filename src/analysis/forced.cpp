#include "dfcont/analysis/forced.hpp"

#include "dfcont/analysis/case.hpp"
#include "dfcont/analysis/steps.hpp"
#include "dfcont/core/fold_problem.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>

#include "dfcont/error.hpp"
#include "dfcont/models/builtin_models.hpp"

namespace dfcont::analysis {

using core::VectorXd;
using problems::ForcedResponse;
using problems::Sweep;

ForcedOptions ForcedOptions::read(io::CaseConfig& cfg, const model::Model& m) {
  ForcedOptions o;
  const std::string s = "forced.";
  o.sweep = cfg.choice(s + "sweep", {"frequency", "amplitude"}, "frequency") == "frequency" ? Sweep::frequency
                                                                                            : Sweep::amplitude;
  o.w_min = cfg.num(s + "w_min");
  o.w_max = cfg.num(s + "w_max");
  o.amplitudes = cfg.list(s + "amplitude");
  o.frequency = cfg.num(s + "frequency", 0.0);
  o.AR_max = cfg.num(s + "AR_max", 0.0);
  o.output_dof = read_dof(cfg, s + "output_dof", m.dofs(), 0);
  o.shape = cfg.list(s + "shape", std::vector<double>(static_cast<std::size_t>(m.ni()), 1.0));
  o.steps = read_steps(cfg, "forced", o.steps);
  o.harmonics = read_harmonics(cfg, "forced");
  o.speed_wavelength = cfg.num(s + "speed_wavelength", 0.0);
  o.speed_factor = cfg.num(s + "speed_factor", 1.0);
  o.speed_unit = cfg.text(s + "speed_unit", "");
  auto need = [&](bool ok, const std::string& key, double v, const char* what) { cfg.require(ok, "forced." + key, v, what); };
  need(o.w_min > 0, "w_min", o.w_min, "must be > 0");
  need(o.w_max > o.w_min, "w_max", o.w_max, "must exceed w_min");
  for (double a : o.amplitudes) need(a > 0, "amplitude", a, "must be > 0");
  need(o.output_dof >= 0 && o.output_dof < m.n(), "output_dof", o.output_dof, "is not a DOF of the model");
  need(static_cast<int>(o.shape.size()) == m.ni(), "shape", double(o.shape.size()), "entries: one per model input");
  need(o.sweep == Sweep::frequency || (o.frequency > 0 && o.AR_max > 0), "frequency", o.frequency,
       "and AR_max must be > 0 for an amplitude sweep");
  need(o.AR_max >= 0, "AR_max", o.AR_max, "must be >= 0");
  need(o.speed_wavelength >= 0, "speed_wavelength", o.speed_wavelength, "must be >= 0 (0: no speed column)");
  need(o.speed_factor > 0, "speed_factor", o.speed_factor, "must be > 0");
  return o;
}

namespace {

model::VectorXcd shape_of(const ForcedOptions& o) {
  model::VectorXcd s(static_cast<int>(o.shape.size()));
  for (std::size_t k = 0; k < o.shape.size(); ++k) s(static_cast<int>(k)) = o.shape[k];
  return s;
}

core::BranchRecord forced_record(const model::Model& m, const core::Problem& p, const ForcedOptions& o) {
  const bool freq = o.sweep == Sweep::frequency;
  core::BranchRecord r = core::make_record(p, "forced", m.name(), m.units(), "branch", "response", o.steps.tol);
  const std::string method = o.harmonics ? " (harmonic balance, H = " + std::to_string(o.harmonics->harmonics) + ")" : "";
  r.stability = o.harmonics ? "hill" : "slow flow";
  r.plot = {"Forced response: " + m.name() + method, freq ? "omega" : "input_amplitude", "amplitude", {}, false, false,
            freq ? "forcing frequency" : "input amplitude",
            (o.harmonics ? "first-harmonic amplitude of " : "response amplitude of ") +
                m.dofs()[static_cast<std::size_t>(o.output_dof)],
            {}};
  return r;
}

// One branch's problem (the DF quasi-linear one or harmonic balance), its stability and start.
struct ForcedSetup {
  std::unique_ptr<ForcedResponse> df;  // also gives the linear start for harmonic balance
  std::unique_ptr<problems::HarmonicBalance> hb;
  std::unique_ptr<core::Stability> stability;
  VectorXd x0;
  int ifree = 0;
  core::Problem& problem() const { return hb ? static_cast<core::Problem&>(*hb) : *df; }
};

ForcedSetup forced_setup(const model::Model& m, const ForcedOptions& o, double f) {
  const bool freq = o.sweep == Sweep::frequency;
  ForcedSetup s;
  s.df = std::make_unique<ForcedResponse>(m, shape_of(o), o.sweep, f);
  s.df->set_output(o.output_dof);
  const double start = freq ? o.w_min : 1e-3 * o.AR_max;
  const double w0 = freq ? start : f, AR0 = freq ? f : start;
  const model::VectorXcd X0 = s.df->linear_response(w0, AR0);
  // Scales from the far end of an amplitude sweep: the response grows with A_R by orders of
  // magnitude, and steps are measured in these scaled unknowns.
  const model::VectorXcd Xref = freq ? X0 : s.df->linear_response(f, o.AR_max);
  const double ref = freq ? start : o.AR_max;
  if (o.harmonics) {
    s.hb = std::make_unique<problems::HarmonicBalance>(m, shape_of(o), o.sweep, f, *o.harmonics);
    s.hb->set_output(o.output_dof);
    s.x0 = s.hb->lift(X0, w0, start);
    s.hb->set_reference(s.hb->lift(Xref, freq ? w0 : f, ref));
    s.stability = std::make_unique<problems::HillStability>(*s.hb);
    s.ifree = s.hb->ifree();
  } else {
    s.x0 = s.df->pack(X0, start);
    s.df->set_reference(s.df->pack(Xref, ref));
    s.stability = std::make_unique<problems::SlowFlow>(*s.df);
    s.ifree = s.df->ifree();
  }
  return s;
}

// Where the response goes at a fold of a frequency sweep: the stable solution at the same
// frequency elsewhere on the branch, above (jump up) or below (jump down) the fold.
void classify_jump(core::BranchRecord& r, core::SpecialRecord& s) {
  const int kw = r.column("omega"), ka = r.column("amplitude");
  auto val = [&](std::size_t i, int k) { return r.rows[i].values[static_cast<std::size_t>(k)]; };
  const double wf = val(s.row, kw), af = val(s.row, ka);
  std::vector<std::size_t> pts;
  for (std::size_t i = 0; i < r.rows.size(); ++i)
    if (r.rows[i].branch == s.branch && r.rows[i].label.empty()) pts.push_back(i);
  double best = -1.0, target = 0.0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const std::size_t a = pts[i], b = pts[i + 1];
    const double wa = val(a, kw), wb = val(b, kw);
    if ((wa - wf) * (wb - wf) > 0.0 || wa == wb) continue;
    if (!r.rows[a].spectrum.stable() || !r.rows[b].spectrum.stable()) continue;
    const double t = (wf - wa) / (wb - wa), amp = val(a, ka) + t * (val(b, ka) - val(a, ka));
    const double gap = std::fabs(amp - af);
    if (gap > 1e-6 * af && (best < 0 || gap < best)) best = gap, target = amp;
  }
  if (best < 0) return;  // no stable solution to land on within the traced range: a plain fold
  s.kind = target > af ? core::SpecialKind::jump_up : core::SpecialKind::jump_down;
  s.values = {{"jumps_to_amplitude", target}};
  r.rows[s.row].label = core::kind_name(s.kind);
}

// Hysteresis interval of each branch: between its jump-up and jump-down frequencies.
void set_hysteresis(core::BranchRecord& r) {
  for (auto& b : r.branches) {
    double up = 0.0, down = 0.0;
    for (const auto& s : r.specials) {
      if (s.branch != b.id) continue;
      const double w = r.value(s.row, "omega");
      if (s.kind == core::SpecialKind::jump_up) up = w;
      if (s.kind == core::SpecialKind::jump_down) down = w;
    }
    if (up > 0.0 && down > 0.0) {
      b.values.emplace_back("hysteresis_from", std::min(up, down));
      b.values.emplace_back("hysteresis_to", std::max(up, down));
    }
  }
}

void set_peak(core::BranchRecord& r) {
  const int ka = r.column("amplitude");
  const core::Row* peak = nullptr;
  for (const auto& row : r.rows)
    if (row.label.empty() && (!peak || row.values[static_cast<std::size_t>(ka)] > peak->values[static_cast<std::size_t>(ka)]))
      peak = &row;
  if (!peak) return;
  auto v = [&](const char* c) { return peak->values[static_cast<std::size_t>(r.column(c))]; };
  r.set("peak_frequency", v("omega"), "rad/s");
  r.set("peak_amplitude", v("amplitude"));
  r.set("peak_input_amplitude", v("input_amplitude"));
}

// The vehicle speed at which the track input has frequency w: V = w L / (2 pi factor).
void add_speed(core::BranchRecord& r, const ForcedOptions& o) {
  if (o.speed_wavelength <= 0.0 || o.sweep != Sweep::frequency) return;
  const auto kw = static_cast<std::size_t>(r.column("omega"));
  r.columns.push_back({"speed", o.speed_unit});
  for (auto& row : r.rows)
    row.values.push_back(row.values[kw] * o.speed_wavelength / (2.0 * std::numbers::pi * o.speed_factor));
  r.plot.x = "speed";
  r.plot.x_label = "speed";
}

// The largest frequency among a branch's points.
double reached(const core::Branch& b, int ifree) {
  double w = 0.0;
  for (const auto& p : b.points) w = std::max(w, p.x(ifree));
  return w;
}

// Points of the DF record df above frequency w, in the order harmonic balance tries them:
// largest amplitude first (at a resonance friction slips most, and the higher harmonics are
// smallest), then the amplitude's quartiles below it.
std::vector<VectorXd> df_points_above(const core::BranchRecord& df, double w) {
  const int kw = df.column("omega"), ka = df.column("amplitude");
  std::vector<const core::Row*> rows;
  for (const auto& row : df.rows)
    if (row.label.empty() && row.values[static_cast<std::size_t>(kw)] > w * (1.0 + 1e-6)) rows.push_back(&row);
  std::sort(rows.begin(), rows.end(), [&](const core::Row* a, const core::Row* b) {
    return a->values[static_cast<std::size_t>(ka)] > b->values[static_cast<std::size_t>(ka)];
  });
  std::vector<VectorXd> out;
  for (double q : {0.0, 0.25, 0.5, 0.75})
    if (!rows.empty()) out.push_back(rows[static_cast<std::size_t>(q * static_cast<double>(rows.size() - 1))]->x);
  return out;
}

// Harmonic balance of a frequency sweep that stopped short of w_max (Newton fails where friction
// sticks at small response, or at a superharmonic resonance): further branches from DF points
// above the highest frequency reached, each raised one harmonic at a time and traced both ways,
// until one reaches w_max or no DF point is left. Each is a branch of its own: the gap between
// them shows in the table, with why each stopped.
template <class Add>
void resume(const model::Model& m, const ForcedOptions& o, double f, const ForcedSetup& su, const core::Options& co,
            double w, Add&& add) {
  constexpr int kPieces = 4;
  if (!(w < o.w_max * (1.0 - 1e-9))) return;
  ForcedOptions dfo = o;
  dfo.harmonics.reset();
  dfo.amplitudes = {f};
  dfo.quiet = true;
  const core::BranchRecord df = trace_forced(m, dfo);  // the DF branch at this A_R, once
  for (int piece = 1; piece < kPieces && w < o.w_max * (1.0 - 1e-9); ++piece) {
    std::optional<core::Branch> next;
    double from_w = 0.0;
    for (const VectorXd& xd : df_points_above(df, w)) {
      const double wd = su.df->w(xd);
      const VectorXd guess = su.hb->lift(su.df->X(xd), wd, wd);
      const core::Correction c = problems::raise_harmonics(*su.hb, guess, su.ifree, co);
      if (!c.ok) continue;
      VectorXd dir = VectorXd::Zero(su.hb->dim());
      dir(su.ifree) = 1.0;
      next = core::trace_both_ways(*su.hb, c.x, dir, co, su.ifree);
      from_w = wd;
      break;
    }
    if (!next || next->points.empty()) return;
    char at[64];
    std::snprintf(at, sizeof at, ", from the DF point at %.4g rad/s", from_w);  // a legend entry: short
    add(*next, at);
    w = std::max(w * (1.0 + 1e-6), reached(*next, su.ifree));
  }
}

void report(const ForcedOptions& o, int id, double f, const std::string& from, const core::Branch& b) {
  if (!o.quiet)
    std::cerr << "forced: branch " << id << " (" << (o.sweep == Sweep::frequency ? "A_R = " : "w = ") << f << from
              << "): " << b.points.size() << " points, " << b.specials.size() << " special points; "
              << (b.start_stop_reason.empty() ? "" : b.start_stop_reason + " | ") << b.stop_reason << "\n";
}

}  // namespace

core::BranchRecord trace_forced(const model::Model& m, const ForcedOptions& o) {
  const bool freq = o.sweep == Sweep::frequency;
  std::vector<double> fixed = freq ? o.amplitudes : std::vector<double>{o.frequency};
  core::BranchRecord r;
  for (double f : fixed) {
    const ForcedSetup su = forced_setup(m, o, f);
    const core::Problem& pr = su.problem();
    if (r.columns.empty()) r = forced_record(m, pr, o);
    VectorXd dir = VectorXd::Zero(pr.dim());
    dir(su.ifree) = 1.0;
    core::Options co = o.steps;
    co.stability = su.stability.get();
    co.line_search = su.hb != nullptr;  // as in hunting: the sign law's stick phases
    const std::string swept = freq ? "frequency" : "input amplitude";
    co.monitors = {core::fold_monitor(su.ifree, swept), core::stability_monitor(),
                   core::bound_monitor(su.ifree, freq ? o.w_min : 0.0, freq ? o.w_max : o.AR_max, swept)};
    const std::string label = freq ? "input_amplitude = " + fmt(f, m.input_unit()) : "omega = " + fmt(f, "rad/s");
    auto add = [&](const core::Branch& b, const std::string& from) {
      const std::size_t first = r.specials.size();
      const int id = core::append_branch(r, pr, b, label + from);
      r.branches.back().values = {{freq ? "input_amplitude" : "omega", f}};
      report(o, id, f, from, b);
      if (freq)
        for (std::size_t k = first; k < r.specials.size(); ++k)
          if (r.specials[k].kind == core::SpecialKind::fold) classify_jump(r, r.specials[k]);
    };
    VectorXd x0 = su.x0;
    if (su.hb) {  // the linear response raised one harmonic at a time; else the trace says why
      const core::Correction c = problems::raise_harmonics(*su.hb, x0, su.ifree, co);
      if (c.ok) x0 = c.x;
    }
    const core::Branch b = core::trace(pr, x0, dir, co, su.ifree);
    add(b, "");
    if (su.hb && freq) resume(m, o, f, su, co, b.points.empty() ? o.w_min : reached(b, su.ifree), add);
  }
  set_hysteresis(r);
  set_peak(r);
  add_speed(r, o);
  return r;
}

core::BranchRecord fold_curve(const model::Model& m, const ForcedOptions& o) {
  ForcedOptions fo = o;
  fo.sweep = Sweep::frequency;
  fo.quiet = true;
  const core::BranchRecord sweep = trace_forced(m, fo);
  const core::SpecialRecord* start = nullptr;
  for (const auto& s : sweep.specials)
    if (!start && (s.kind == core::SpecialKind::fold || s.kind == core::SpecialKind::jump_up ||
                   s.kind == core::SpecialKind::jump_down))
      start = &s;
  if (!start) throw Error("forced --two-parameter: the frequency sweep at A_R = " + fmt(o.amplitudes.front()) +
                          " has no fold to start the fold curve from");
  const core::Row& row = sweep.rows[start->row];
  ForcedSetup su = forced_setup(m, fo, sweep.value(start->row, "input_amplitude"));
  if (su.hb) su.hb->set_reference(row.x); else su.df->set_reference(row.x);
  core::FoldProblem fp(su.problem(), su.ifree, "input_amplitude");
  const VectorXd x0 = fp.start(row.x);
  fp.set_reference(x0);
  core::Options co = o.steps;
  co.tol = std::max(o.steps.tol, 1e-9);  // the determinant row comes from differences
  const double AR_hi = o.AR_max > 0 ? o.AR_max : 10.0 * o.amplitudes.front();
  co.monitors = {core::fold_monitor(fp.index_second(), "input amplitude"),
                 core::bound_monitor(su.ifree, o.w_min, o.w_max, "frequency"),
                 core::bound_monitor(fp.index_second(), 0.0, AR_hi, "input amplitude")};
  core::BranchRecord r = core::make_record(fp, "forced_fold_curve", m.name(), m.units(), "folds", "folds", co.tol);
  r.plot = {"Jump region: " + m.name(), "omega", "input_amplitude", {}, false, false, "forcing frequency",
            "input amplitude", {}};
  VectorXd d = VectorXd::Zero(fp.dim());
  d(fp.index_second()) = 1.0;
  const core::Branch b = core::trace_both_ways(fp, x0, d, co, fp.index_second());
  core::append_branch(r, fp, b, "jump points");
  for (auto& s : r.specials)
    if (s.kind == core::SpecialKind::fold) {
      s.kind = core::SpecialKind::cusp;
      r.rows[s.row].label = core::kind_name(s.kind);
      r.set("cusp_frequency", r.value(s.row, "omega"), "rad/s");
      r.set("cusp_input_amplitude", r.value(s.row, "input_amplitude"));
      r.set("cusp_amplitude", r.value(s.row, "amplitude"));
      break;
    }
  if (!r.result("cusp_frequency")) r.set("cusp_frequency", std::nullopt, "rad/s", "no cusp within the traced range");
  return r;
}

ForcedCase load_forced_case(const std::string& path, const std::vector<std::string>& overrides) {
  Case c = load_case(path, overrides);
  require_section(c, path, "forced");
  return {std::move(c.model), *c.forced};
}

}  // namespace dfcont::analysis
