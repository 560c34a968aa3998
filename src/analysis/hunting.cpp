#include "dfcont/analysis/hunting.hpp"

#include "dfcont/analysis/case.hpp"
#include "dfcont/analysis/steps.hpp"
#include "dfcont/core/fold_problem.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <numbers>

#include "dfcont/error.hpp"
#include "dfcont/io/progress.hpp"
#include "dfcont/models/builtin_models.hpp"
#include "dfcont/optimize/constrained_min.hpp"

namespace dfcont::analysis {

using core::VectorXd;
using problems::LimitCycle;

HuntingOptions HuntingOptions::read(io::CaseConfig& cfg, const std::string& s, const model::Model& m) {
  HuntingOptions o;
  o.p_min = cfg.num(s + ".p_min");
  o.p_max = cfg.num(s + ".p_max");
  o.A_max = cfg.num(s + ".A_max");
  o.A_min = cfg.num(s + ".A_min", o.A_min);
  o.A_start = cfg.list(s + ".A_start", std::vector<double>{});
  o.p_start = cfg.num(s + ".p_start", o.p_start);
  o.ref_dof = read_dof(cfg, s + ".ref_dof", m.dofs(), o.ref_dof);
  o.steps = read_steps(cfg, s, o.steps);
  o.xi = cfg.num(s + ".xi", o.xi);
  o.turn_steps = cfg.choice(s + ".step_control", {"turn", "fixed"}, "turn") == "turn";
  o.harmonics = read_harmonics(cfg, s);
  auto need = [&](bool ok, const std::string& key, double v, const char* what) { cfg.require(ok, s + "." + key, v, what); };
  need(o.p_min > 0, "p_min", o.p_min, "must be > 0");
  need(o.p_max > o.p_min, "p_max", o.p_max, "must exceed p_min");
  need(o.A_max > 0, "A_max", o.A_max, "must be > 0");
  need(o.A_min >= 0 && o.A_min < o.A_max, "A_min", o.A_min, "must be in [0, A_max)");
  for (double a : o.A_start) need(a > 0 && a < o.A_max, "A_start", a, "must be in (0, A_max)");
  need(o.p_start == 0.0 || (o.p_start >= o.p_min && o.p_start <= o.p_max), "p_start", o.p_start,
       "must lie in [p_min, p_max]");
  need(o.p_start == 0.0 || o.A_start.size() == 1, "p_start", o.p_start, "needs exactly one A_start (the guess)");
  need(o.xi > 0 && o.xi < 0.1, "xi", o.xi, "must be in (0, 0.1)");
  return o;
}

namespace {

// Index of the least damped oscillatory eigenvalue (positive imaginary part), -1 when none.
int least_damped_oscillatory(const Eigen::EigenSolver<Eigen::MatrixXd>& es) {
  int best = -1;
  for (int i = 0; i < es.eigenvalues().size(); ++i)
    if (es.eigenvalues()(i).imag() > 0 && (best < 0 || es.eigenvalues()(i).real() > es.eigenvalues()(best).real()))
      best = i;
  return best;
}

// Least damped eigenvector of the linear model at parameter p (position part).
model::VectorXcd linear_mode(const model::Model& m, double p, double* w) {
  const auto g = model::linear_gains(m);
  Eigen::EigenSolver<Eigen::MatrixXd> es(model::state_matrix(m.at(p), 0.0, g));
  const int best = least_damped_oscillatory(es);
  if (best < 0) throw Error("model '" + m.name() + "': the linear model has no oscillatory mode at " +
                            m.parameter() + " = " + fmt(p));
  *w = es.eigenvalues()(best).imag();
  return es.eigenvectors().col(best).head(m.n());
}

// Least damped oscillatory mode of the quasi-linear model with the reference DOF at amplitude A,
// the gains taken from the mode itself (a few fixed-point passes): the start guess where the
// linear model has no oscillatory mode (a hollow tread, negative conicity at the centre, whose
// wheelset oscillates only once the flange is reached).
std::optional<model::VectorXcd> quasi_linear_mode(const LimitCycle& lc, double p, double A, double* w) {
  const model::Matrices& mats = lc.matrices(p);
  const int r = lc.ref();
  model::VectorXcd X = model::VectorXcd::Zero(lc.model().n());
  X(r) = A;
  double wk = mats.M(r, r) > 0.0 && mats.K(r, r) > 0.0 ? std::sqrt(mats.K(r, r) / mats.M(r, r)) : 1.0;
  for (int it = 0; it < 20; ++it) {
    Eigen::EigenSolver<Eigen::MatrixXd> es(model::state_matrix(mats, wk, lc.gains(mats, X, wk)));
    const int best = least_damped_oscillatory(es);
    if (best < 0 || std::abs(es.eigenvectors()(r, best)) == 0.0) return std::nullopt;
    const model::VectorXcd v = es.eigenvectors().col(best).head(lc.model().n());
    X = v * (A / v(r));
    wk = es.eigenvalues()(best).imag();
  }
  *w = wk;
  return X;
}

// A record with the locus columns and the hunting headline results.
core::BranchRecord hunting_record(const model::Model& m, const LimitCycle& lc, const HuntingOptions& o) {
  core::BranchRecord r = core::make_record(lc, "hunting", m.name(), m.units(), "branch", "locus", o.steps.tol);
  r.stability = "table 4-1";
  r.plot = {"Hunting locus: " + m.name(), m.parameter(), "amplitude", {}, false, false, "",
            "limit-cycle amplitude of " + m.dofs()[static_cast<std::size_t>(o.ref_dof)], {"linear_critical_speed"}};
  const model::HopfPoint hopf = model::linear_hopf(m, o.p_min, o.p_max);
  const std::string unit = lc.layout()[lc.ip()].unit;
  r.set("linear_critical_speed", hopf.found ? std::optional<double>(hopf.p) : std::nullopt, unit, hopf.why);
  r.set("linear_frequency", hopf.found ? std::optional<double>(hopf.w / (2 * std::numbers::pi)) : std::nullopt, "Hz");
  return r;
}

// The lowest speed of one branch's cycles (points and folds), and why it is not a critical
// speed when it is where the branch stopped while its speed still fell (a bound, the budget, a
// failed step) rather than a fold or the branch's own start.
double six_digits(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return std::strtod(b, nullptr);
}

struct BranchLowest {
  std::optional<double> p;
  std::string not_critical;
};
BranchLowest branch_lowest(const core::BranchRecord& r, const core::BranchInfo& b, int ip, const std::string& name,
                           const std::string& unit) {
  std::vector<const core::Row*> rows;
  for (const auto& row : r.rows)
    if (row.branch == b.id && (row.label.empty() || row.label == "fold")) rows.push_back(&row);
  BranchLowest out;
  if (rows.empty()) return out;
  std::size_t k = 0;
  for (std::size_t i = 1; i < rows.size(); ++i)
    if (rows[i]->values[static_cast<std::size_t>(ip)] < rows[k]->values[static_cast<std::size_t>(ip)]) k = i;
  out.p = rows[k]->values[static_cast<std::size_t>(ip)];
  if (rows[k]->label == "fold" || rows.size() < 2) return out;
  // An end at the branch's smallest amplitude, well below its largest, is its Hopf side: the
  // speed the cycles grow from (a cycle of one amplitude at every speed, Rayleigh's, has none).
  const auto ia = static_cast<std::size_t>(r.column("amplitude"));
  const double a_end = rows[k]->values[ia];
  bool smallest = true;
  double a_max = a_end;
  for (const core::Row* row : rows) smallest = smallest && row->values[ia] >= a_end, a_max = std::max(a_max, row->values[ia]);
  const bool hopf_side = smallest && a_end < 0.5 * a_max;
  const bool last = k + 1 == rows.size(), first_far = k == 0 && !b.start_stop_reason.empty();
  if ((last || first_far) && !hopf_side)
    out.not_critical = "the branch stops at " + name + " = " + fmt(six_digits(*out.p), unit) + " while " +
                       name + " still falls (" +
                       (last ? b.stop_reason : b.start_stop_reason) + "): no fold there";
  return out;
}

// The lowest parameter of every limit cycle found (bound rows included) is lowest_cycle_speed;
// it is the nonlinear critical speed only where it is a fold or a branch's start (the Hopf
// side): a locus still falling where it stops gives none, and says why.
void set_nonlinear_critical(core::BranchRecord& r, const model::Model& m, const std::string& unit) {
  const int ip = r.column(m.parameter());
  std::optional<double> lo, lowest_uncut;
  for (double v : r.values(m.parameter(), true)) lo = lo ? std::min(*lo, v) : v;
  std::string cut;
  for (const auto& b : r.branches) {
    const BranchLowest bl = branch_lowest(r, b, ip, m.parameter(), unit);
    if (!bl.p || (lowest_uncut && *bl.p >= *lowest_uncut)) continue;
    lowest_uncut = bl.p, cut = bl.not_critical;
  }
  std::string note = lo ? "" : "no limit cycle found";
  // Above the linear one: no cycle was found at the small amplitudes, where the linear model
  // would hold if nothing held the motion; friction does (its DF damping grows as 1/A), so the
  // linear critical speed is not the small-amplitude limit.
  const core::Scalar* lin = r.result("linear_critical_speed");
  if (lo && lin && lin->value && *lo > *lin->value) {
    bool friction = false;
    for (const auto& e : m.elements) friction = friction || e.element->coulomb_level() > 0.0;
    note = "above the linear critical speed (" + fmt(*lin->value, unit) + "): no limit cycle at the smallest amplitudes tried" +
           (friction ? "; friction holds small motions (its describing function's damping grows as 1/A), so the "
                       "friction-free linear model is not their limit"
                     : "; a branch at smaller amplitude may have been missed (try smaller A_start)");
  }
  if (cut.empty()) r.set("nonlinear_critical_speed", lo, unit, note);
  else r.set("nonlinear_critical_speed", std::nullopt, unit, "not found: " + cut);
  r.set("lowest_cycle_speed", lo, unit,
        "the lowest " + m.parameter() + " of any limit cycle found" +
            (cut.empty() ? "" : ", where the locus was cut off: not a critical speed") + (note.empty() ? "" : "; " + note));
}

// Folds and stability changes located, parameter and amplitude bounded (unknowns ip and iA).
core::Options core_options(const HuntingOptions& o, int ip, int iA, const core::Stability& st, const std::string& par) {
  core::Options co = o.steps;
  co.stability = &st;
  // The DF gains of contacts have kinks where the amplitude reaches a clearance: Newton cycles
  // there, and the steps shrink to pass them and then grow back. (Harmonic balance keeps the
  // fixed factors: its branches were not measured with these.)
  if (o.turn_steps && !o.harmonics) co.newton_stall = 3, co.turn_steps = true;
  // Harmonic balance of Coulomb friction by the sign law: undamped Newton cycles where the
  // rate's plateau (the stick phase) dips across zero.
  co.line_search = o.harmonics.has_value();
  co.monitors = {core::fold_monitor(ip, par), core::stability_monitor(), core::bound_monitor(ip, o.p_min, o.p_max, par),
                 core::bound_monitor(iA, o.A_min, o.A_max, "amplitude")};
  return co;
}

void progress(const HuntingOptions& o, int id, const std::string& from, const core::Branch& b) {
  if (!o.quiet)
    std::cerr << "hunting: branch " << id << " (" << from << "): " << b.points.size() << " points, " << b.specials.size()
              << " special points; ends: " << (b.start_stop_reason.empty() ? "" : b.start_stop_reason + " | ")
              << b.stop_reason << "\n";
}

// DF points of a branch to start harmonic balance from, in the order tried: the branch's start,
// then its median and largest amplitudes (friction sticks least there, so higher harmonics are
// smaller and Newton's start is closer).
std::vector<std::size_t> start_candidates(const core::BranchRecord& df, const core::BranchInfo& bi) {
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < df.rows.size(); ++i)
    if (df.rows[i].branch == bi.id && df.rows[i].label.empty()) rows.push_back(i);
  const auto k = static_cast<std::size_t>(df.column("amplitude"));
  std::sort(rows.begin(), rows.end(), [&](std::size_t a, std::size_t b) { return df.rows[a].values[k] < df.rows[b].values[k]; });
  std::vector<std::size_t> out{bi.start_row};
  for (double q : {0.5, 0.9})
    if (!rows.empty()) out.push_back(rows[static_cast<std::size_t>(q * static_cast<double>(rows.size() - 1))]);
  return out;
}

// Harmonic balance from the start point of every DF branch.
core::BranchRecord harmonic_hunting(const model::Model& m, const HuntingOptions& o) {
  HuntingOptions dfo = o;
  dfo.harmonics.reset();
  dfo.quiet = true;
  const core::BranchRecord df = trace_hunting(m, dfo);
  const LimitCycle lc(m, o.ref_dof);
  problems::HarmonicBalance hb(m, o.ref_dof, *o.harmonics);
  const int H = hb.basis().harmonics(), N = hb.basis().samples();
  core::BranchRecord r = core::make_record(hb, "hunting", m.name(), m.units(), "branch", "locus", o.steps.tol);
  r.stability = "hill";
  const std::string ref = m.dofs()[static_cast<std::size_t>(o.ref_dof)];
  r.plot = {"Hunting locus: " + m.name() + " (harmonic balance, H = " + std::to_string(H) + ")", m.parameter(), "amplitude",
            {}, false, false, "", "first-harmonic amplitude of " + ref, {"linear_critical_speed"}};
  for (const char* k : {"linear_critical_speed", "linear_frequency"})
    if (const core::Scalar* v = df.result(k)) r.set(v->name, v->value, v->unit, v->note);
  if (const core::Scalar* v = df.result("nonlinear_critical_speed"))
    r.set("df_critical_speed", v->value, v->unit, "lowest parameter of the DF locus");
  r.set("harmonics", H, "", "bias and harmonics 1..H per DOF");
  r.set("samples", N, "", "AFT samples per period");
  core::add_overlay(r, df, m.parameter(), "amplitude", "DF");
  r.series_label = "HB";
  const problems::HillStability st(hb);
  const core::Options co = core_options(o, hb.ip(), hb.iA(), st, m.parameter());
  for (const core::BranchInfo& bi : df.branches) {
    const std::string from = "from the DF point of branch " + std::to_string(bi.id);
    if (bi.rows == 0) {
      core::Branch none;
      none.stop_reason = "the DF branch has no point to start from: " + bi.stop_reason;
      core::append_branch(r, hb, none, from);
      continue;
    }
    const int fixed = o.p_start > 0.0 ? hb.ip() : hb.iA();
    core::Correction c;
    const core::Row* row = nullptr;
    std::string tried;
    for (std::size_t i : start_candidates(df, bi)) {
      row = &df.rows[i];
      c = problems::raise_harmonics(hb, hb.lift(lc.X(row->x), row->x(lc.iw()), row->x(lc.ip())), fixed, co);
      if (c.ok) break;
      tried += (tried.empty() ? "" : "; ") + std::string("at A = ") + fmt(row->x(lc.iA())) + ": " + c.why;
    }
    if (!c.ok) {
      core::Branch none;
      none.stop_reason = "no harmonic-balance orbit from the DF points " + tried;
      core::append_branch(r, hb, none, from);
      continue;
    }
    const VectorXd x0 = c.x;
    hb.set_reference(x0);
    VectorXd d = VectorXd::Zero(hb.dim());
    d(fixed) = 1.0;
    const core::Branch b = core::trace_both_ways(hb, x0, d, co, fixed);
    progress(o, core::append_branch(r, hb, b, from + " (A = " + fmt(row->x(lc.iA()), m.dof_unit(o.ref_dof)) + ")"), from, b);
  }
  set_nonlinear_critical(r, m, hb.layout()[hb.ip()].unit);
  return r;
}

// The branch of r that passes through the start x0 (amplitude unknown iA): where a branch's
// amplitude brackets x0's, Newton at that amplitude from the interpolated point lands where it
// lands from x0 (1e-6, scaled). -1 when none does: x0 starts a branch of its own.
int branch_through(const core::BranchRecord& r, const LimitCycle& lc, const VectorXd& x0, const core::Options& steps) {
  const int iA = lc.iA();
  const double A = x0(iA);
  const VectorXd s = lc.scale();
  core::Options no = steps;
  no.max_newton = 8;
  const core::Correction start = core::correct(lc, x0, iA, no);  // a start from the eigenvalue method is loose
  if (!start.ok) return -1;
  const VectorXd& x = start.x;
  for (const auto& b : r.branches) {
    const core::Row* prev = nullptr;
    for (const core::Row& row : r.rows) {
      if (row.branch != b.id || !row.label.empty() || row.x.size() != x.size()) continue;
      if (prev && (prev->x(iA) - A) * (row.x(iA) - A) <= 0.0 && prev->x(iA) != row.x(iA)) {
        const double t = (A - prev->x(iA)) / (row.x(iA) - prev->x(iA));
        const VectorXd guess = (1.0 - t) * prev->x + t * row.x;
        const core::Correction c = core::correct(lc, guess, iA, no);
        if (c.ok && ((c.x - x).cwiseQuotient(s)).lpNorm<Eigen::Infinity>() < 1e-6) return b.id;
      }
      prev = &row;
    }
  }
  return -1;
}

// One branch from a saved point (--start): corrected at its amplitude, traced both ways.
void restart(core::BranchRecord& r, LimitCycle& lc, const core::Options& co, const HuntingOptions& o) {
  const HuntingOptions::Start& s = *o.start;
  if (s.X.size() != lc.model().n())
    throw Error("hunting: the start point has " + std::to_string(s.X.size()) + " DOFs, the model " +
                std::to_string(lc.model().n()));
  const VectorXd x0 = lc.pack(s.X, s.w, s.p);
  lc.set_reference(x0);
  VectorXd d = VectorXd::Zero(lc.dim());
  d(lc.ip()) = 1.0;
  const core::Branch b = core::trace_both_ways(lc, x0, d, co, lc.iA());
  progress(o, core::append_branch(r, lc, b, s.from), s.from, b);
}

}  // namespace

core::BranchRecord trace_hunting(const model::Model& m, const HuntingOptions& o) {
  if (o.ref_dof < 0 || o.ref_dof >= m.n())
    throw Error("hunting: ref_dof = " + std::to_string(o.ref_dof) + " is not a DOF of model '" + m.name() + "'");
  if (o.harmonics) return harmonic_hunting(m, o);
  LimitCycle lc(m, o.ref_dof);
  core::BranchRecord r = hunting_record(m, lc, o);
  const core::Scalar& hopf = *r.result("linear_critical_speed");
  std::vector<double> starts = o.A_start;
  if (starts.empty()) {
    if (!hopf.value) throw Error("hunting: " + hopf.note + " and no start amplitude (A_start) was given");
    starts.push_back(1e-3 * o.A_max);
  }
  const double p_guess = hopf.value ? *hopf.value : 0.5 * (o.p_min + o.p_max);
  double w_guess = 0.0;
  std::optional<model::VectorXcd> linear;  // the linear mode; without one, each start takes the quasi-linear one
  std::string no_linear_mode;
  try {
    linear = linear_mode(m, p_guess, &w_guess);
  } catch (const Error& e) {
    if (o.p_start > 0.0) throw;
    no_linear_mode = e.what();
  }
  const problems::Table41 st(lc, o.xi);
  const core::Options co = core_options(o, lc.ip(), lc.iA(), st, m.parameter());
  if (o.start) {
    restart(r, lc, co, o);
    set_nonlinear_critical(r, m, lc.layout()[lc.ip()].unit);
    return r;
  }
  for (double A0 : starts) {
    // Start at a fixed amplitude (Newton from the linear mode, or the seed's eigenvalue method),
    // or at a fixed parameter with the linear mode as the guess (loci flat in amplitude, e.g. Rayleigh).
    const bool at_p = o.p_start > 0.0;
    problems::EigenStart es;
    if (at_p) {
      double w0 = 0.0;
      const model::VectorXcd X0 = linear_mode(m, o.p_start, &w0);
      es.ok = true;
      es.x = lc.pack(X0 * (A0 / std::abs(X0(o.ref_dof))), w0, o.p_start);
    } else {
      // Newton straight from the linear mode at the Hopf point is cheap when it works (a loose
      // eigen-method solve costs ~100 eigenvalue problems); the seed's method is the fallback.
      model::VectorXcd X_guess;
      if (linear) {
        X_guess = *linear;
      } else if (auto q = quasi_linear_mode(lc, p_guess, A0, &w_guess)) {
        X_guess = *q;
      } else {
        core::Branch none;
        none.stop_reason = "no limit cycle found at A = " + fmt(A0) + ": " + no_linear_mode +
                           ", nor the quasi-linear model at that amplitude";
        core::append_branch(r, lc, none, "from A = " + fmt(A0, m.dof_unit(o.ref_dof)));
        continue;
      }
      const VectorXd guess = lc.pack(X_guess * (A0 / std::abs(X_guess(o.ref_dof))), w_guess, p_guess);
      lc.set_reference(guess);
      core::Options no = o.steps;
      no.max_newton = 15;
      const core::Correction c = core::correct(lc, guess, lc.iA(), no);
      if (c.ok && lc.invalid(c.x).empty() && c.x(lc.ip()) >= o.p_min && c.x(lc.ip()) <= o.p_max) {
        es.ok = true;
        es.x = c.x;
      } else {
        es = problems::eigen_method(lc, A0, X_guess, w_guess, p_guess, o.p_min, o.p_max, 1e-3);
      }
    }
    const std::string from = "from A = " + fmt(A0, m.dof_unit(o.ref_dof));
    if (!es.ok) {
      core::Branch none;
      none.stop_reason = "no limit cycle found at A = " + fmt(A0) + ": " + es.why;
      core::append_branch(r, lc, none, from);
      continue;
    }
    lc.set_reference(es.x);
    // Several start amplitudes often lie on one locus: each is traced once.
    if (const int k = at_p ? -1 : branch_through(r, lc, es.x, o.steps); k >= 0) {
      r.branches[static_cast<std::size_t>(k)].description += "; " + from + " lies on it";
      if (!o.quiet) std::cerr << "hunting: the start " << from << " lies on branch " << k << ": not traced again\n";
      continue;
    }
    VectorXd d = VectorXd::Zero(lc.dim());
    d(at_p ? lc.ip() : lc.iA()) = 1.0;
    const core::Branch b = core::trace_both_ways(lc, es.x, d, co, at_p ? lc.ip() : lc.iA());
    progress(o, core::append_branch(r, lc, b, from), from, b);
  }
  set_nonlinear_critical(r, m, lc.layout()[lc.ip()].unit);
  return r;
}

core::BranchRecord eigen_hunting(const model::Model& m, const HuntingOptions& o, int steps) {
  if (o.A_start.empty()) throw Error("hunting --method eigen: needs A_start (the first amplitude)");
  if (steps < 2 || steps > core::Options::kMaxPoints)
    throw Error("hunting --method eigen: --steps " + std::to_string(steps) + " must be in [2, " +
                std::to_string(core::Options::kMaxPoints) + "]");
  LimitCycle lc(m, o.ref_dof);
  core::BranchRecord r = hunting_record(m, lc, o);
  const problems::Table41 st(lc, o.xi);
  const auto& hopf = *r.result("linear_critical_speed");
  double p = hopf.value ? *hopf.value : 0.5 * (o.p_min + o.p_max), w = 0.0;
  model::VectorXcd X = linear_mode(m, p, &w);
  core::Branch b;
  b.stop_reason = "reached amplitude = " + fmt(o.A_max);
  io::Progress bar("hunting eigen: amplitude step", steps, o.quiet);
  for (int i = 0; i < steps; ++i) {
    const double A = o.A_start[0] + (o.A_max - o.A_start[0]) * i / (steps - 1);
    bar.step(i + 1, "A = " + fmt(A));
    const problems::EigenStart es = problems::eigen_method(lc, A, X, w, p, o.p_min, o.p_max);
    if (!es.ok) {
      b.stop_reason = "eigenvalue method failed at A = " + fmt(A) + ": " + es.why;
      break;
    }
    core::Point pt;
    pt.x = es.x;
    p = es.x(lc.ip()), w = es.x(lc.iw()), X = lc.X(es.x);
    VectorXd F;
    lc.set_reference(es.x);
    lc.residual(es.x, F);
    pt.residual = F.lpNorm<Eigen::Infinity>();
    pt.spectrum = st(es.x);
    b.points.push_back(pt);
    // Folds in the parameter where its increments change sign (to the amplitude grid's resolution).
    const std::size_t k = b.points.size();
    auto par = [&](std::size_t j) { return b.points[j].x(lc.ip()); };
    if (k >= 3 && (par(k - 1) - par(k - 2)) * (par(k - 2) - par(k - 3)) < 0)
      b.specials.push_back({core::SpecialKind::fold, "fold (amplitude grid)", b.points[k - 2], k - 2, false});
  }
  core::append_branch(r, lc, b, "from A = " + fmt(o.A_start[0], m.dof_unit(o.ref_dof)) + " (eigenvalue method)");
  set_nonlinear_critical(r, m, lc.layout()[lc.ip()].unit);
  return r;
}

const core::Row* lowest_fold(const core::BranchRecord& r, const model::Model& m) {
  const core::Row* best = nullptr;
  const int k = r.column(m.parameter());
  for (const core::Row* f : r.rows_of(core::SpecialKind::fold))
    if (!best || f->values[static_cast<std::size_t>(k)] < best->values[static_cast<std::size_t>(k)]) best = f;
  return best;
}

core::BranchRecord hunting_fold_curve(const model::Model& m, const HuntingOptions& o, const std::string& name,
                                      double lo, double hi) {
  if (name == m.parameter()) throw Error("hunting --two-parameter: '" + name + "' is already the continuation parameter");
  const double q0 = m.parameters().get(name);
  if (!(lo < hi) || q0 < lo || q0 > hi)
    throw Error("hunting --two-parameter: the range [" + fmt(lo) + ", " + fmt(hi) + "] of '" + name +
                "' must contain its case value " + fmt(q0));
  HuntingOptions one = o;
  one.quiet = true;
  const core::BranchRecord locus = trace_hunting(m, one);
  const core::Row* fold = lowest_fold(locus, m);
  if (!fold) throw Error("hunting --two-parameter: the hunting locus has no fold to start from (" + m.name() + ")");
  LimitCycle lc(m, o.ref_dof);
  lc.set_reference(fold->x);
  const std::string unit = m.parameters().at(name).unit;
  core::FoldProblem fp(lc, lc.ip(), name, unit);
  const VectorXd x0 = fp.start(fold->x);
  fp.set_reference(x0);
  core::Options co = o.steps;
  co.tol = std::max(o.steps.tol, 1e-9);  // the determinant row comes from the Jacobian's differences
  co.monitors = {core::fold_monitor(fp.index_second(), name), core::bound_monitor(fp.index_second(), lo, hi, name),
                 core::bound_monitor(lc.ip(), o.p_min, o.p_max, m.parameter()),
                 core::bound_monitor(lc.iA(), o.A_min, o.A_max, "amplitude")};
  core::BranchRecord r = core::make_record(fp, "hunting_fold_curve", m.name(), m.units(), "folds", "folds", co.tol);
  r.plot = {"Nonlinear critical speed versus " + name + ": " + m.name(), name, m.parameter(), {}, false, false, "", "", {}};
  r.set("start_fold_speed", fold->values[static_cast<std::size_t>(locus.column(m.parameter()))],
        lc.layout()[lc.ip()].unit);
  r.set("start_value", q0, unit);
  VectorXd d = VectorXd::Zero(fp.dim());
  d(fp.index_second()) = 1.0;
  const core::Branch b = core::trace_both_ways(fp, x0, d, co, fp.index_second());
  core::append_branch(r, fp, b, "fold of the hunting locus in (" + m.parameter() + ", " + name + ")");
  if (!o.quiet)
    std::cerr << "hunting: fold curve in " << name << ": " << b.points.size() << " points; ends: " << b.start_stop_reason
              << " | " << b.stop_reason << "\n";
  return r;
}

CriticalPoint ipopt_critical(const model::Model& m, const HuntingOptions& o) {
  CriticalPoint c;
  const model::HopfPoint hopf = model::linear_hopf(m, o.p_min, o.p_max);
  double p0 = hopf.found ? hopf.p : 0.5 * (o.p_min + o.p_max), w0 = 0.0;
  model::VectorXcd X0 = linear_mode(m, p0, &w0);
  LimitCycle lc(m, o.ref_dof);
  const double A_lo = std::max(o.A_min, 1e-3 * o.A_max);
  // Ipopt is local: start it from the lowest-speed point of a coarse eigenvalue-method scan
  // over log-spaced amplitudes (each scan point seeds the next).
  // Ipopt is local, and near a flange fold the speed is a sharp corner in amplitude. So a coarse
  // eigenvalue-method scan over log-spaced amplitudes (each point seeding the next) brackets the
  // lowest speed, and Ipopt solves inside that bracket of the amplitude.
  constexpr int kScan = 16;
  std::vector<double> amps;
  std::vector<problems::EigenStart> scan;
  int best = -1;
  for (int i = 0; i <= kScan; ++i) {
    amps.push_back(A_lo * std::pow(o.A_max / A_lo, double(i) / kScan));
    scan.push_back(problems::eigen_method(lc, amps.back(), X0, w0, p0, o.p_min, o.p_max, 1e-6));
    const problems::EigenStart& e = scan.back();
    if (!e.ok) continue;
    X0 = lc.X(e.x), w0 = e.x(lc.iw()), p0 = e.x(lc.ip());
    if (best < 0 || p0 < scan[best].x(lc.ip())) best = i;
  }
  if (best < 0) {
    c.status = "no start point: the eigenvalue method found no limit cycle for A in [" + fmt(A_lo) + ", " +
               fmt(o.A_max) + "]";
    return c;
  }
  const problems::EigenStart& es = scan[best];
  const double b_lo = amps[std::max(best - 1, 0)], b_hi = amps[std::min(best + 1, kScan)];
  lc.set_reference(es.x);
  // The minimum is below the best scan speed, and its frequency near the scan's: bounding both
  // keeps Ipopt's early steps from leaving for other solutions of the equations.
  const double p_best = es.x(lc.ip()), w_best = es.x(lc.iw());
  const std::vector<core::Bound> bounds = {{lc.ip(), o.p_min, std::min(1.01 * p_best, o.p_max), m.parameter()},
                                                   {lc.iA(), b_lo, b_hi, "amplitude"},
                                                   {lc.iw(), 0.5 * w_best, 2.0 * w_best, "frequency"}};
  optimize::MinimizeOptions mo;
  mo.constraint_tol = std::max(o.steps.tol, 1e-12);
  const optimize::MinimizeResult r = optimize::extremum(lc, es.x, lc.ip(), bounds, mo);
  c.status = r.status;
  c.iterations = r.iterations;
  c.residual = r.residual;
  c.ok = r.ok;
  if (r.x.size() == 0) return c;
  c.p = r.x(lc.ip());
  c.A = r.x(lc.iA());
  c.w = r.x(lc.iw());
  auto on = [&](double b) { return std::fabs(c.A - b) <= 1e-6 * b; };
  c.at_amplitude_bound = on(A_lo) || on(o.A_max);
  if (c.ok && !c.at_amplitude_bound && (on(b_lo) || on(b_hi))) {
    c.ok = false;
    c.status = "the minimum lies on the edge of the scan bracket [" + fmt(b_lo) + ", " + fmt(b_hi) + "]";
  }
  return c;
}

HuntingCase load_hunting_case(const std::string& path, const std::vector<std::string>& overrides) {
  Case c = load_case(path, overrides);
  require_section(c, path, "hunting");
  return {std::move(c.model), *c.hunting};
}

}  // namespace dfcont::analysis
