#include "dfcont/analysis/hunting.hpp"

#include "dfcont/analysis/case.hpp"

#include <cmath>
#include <iostream>

#include "dfcont/error.hpp"
#include "dfcont/models/builtin_models.hpp"
#include "dfcont/optimize/constrained_min.hpp"

namespace dfcont::analysis {

using continuation::VectorXd;
using problems::LimitCycle;

HuntingOptions HuntingOptions::read(io::CaseConfig& cfg, const std::string& s) {
  HuntingOptions o;
  o.p_min = cfg.num(s + ".p_min");
  o.p_max = cfg.num(s + ".p_max");
  o.A_max = cfg.num(s + ".A_max");
  o.A_min = cfg.num(s + ".A_min", o.A_min);
  o.A_start = cfg.list(s + ".A_start", std::vector<double>{});
  o.p_start = cfg.num(s + ".p_start", o.p_start);
  o.ref_dof = cfg.integer(s + ".ref_dof", o.ref_dof);
  o.max_points = cfg.integer(s + ".max_points", o.max_points);
  o.h0 = cfg.num(s + ".h0", o.h0);
  o.hmax = cfg.num(s + ".hmax", o.hmax);
  o.tol = cfg.num(s + ".tol", o.tol);
  o.xi = cfg.num(s + ".xi", o.xi);
  auto need = [&](bool ok, const std::string& key, double v, const char* what) { cfg.require(ok, s + "." + key, v, what); };
  need(o.p_min > 0, "p_min", o.p_min, "must be > 0");
  need(o.p_max > o.p_min, "p_max", o.p_max, "must exceed p_min");
  need(o.A_max > 0, "A_max", o.A_max, "must be > 0");
  need(o.A_min >= 0 && o.A_min < o.A_max, "A_min", o.A_min, "must be in [0, A_max)");
  for (double a : o.A_start) need(a > 0 && a < o.A_max, "A_start", a, "must be in (0, A_max)");
  need(o.p_start == 0.0 || (o.p_start >= o.p_min && o.p_start <= o.p_max), "p_start", o.p_start,
       "must lie in [p_min, p_max]");
  need(o.p_start == 0.0 || o.A_start.size() == 1, "p_start", o.p_start, "needs exactly one A_start (the guess)");
  need(o.max_points >= 2, "max_points", o.max_points, "must be >= 2");
  need(o.tol > 0 && o.tol < 1e-3, "tol", o.tol, "must be in (0, 1e-3)");
  need(o.xi > 0 && o.xi < 0.1, "xi", o.xi, "must be in (0, 0.1)");
  return o;
}

namespace {

// Least damped eigenvector of the linear model at parameter p (position part).
model::VectorXcd linear_mode(const model::Model& m, double p, double* w) {
  const auto g = model::linear_gains(m);
  Eigen::EigenSolver<Eigen::MatrixXd> es(model::state_matrix(m.at(p), 0.0, g));
  int best = -1;
  for (int i = 0; i < es.eigenvalues().size(); ++i)
    if (es.eigenvalues()(i).imag() > 0 && (best < 0 || es.eigenvalues()(i).real() > es.eigenvalues()(best).real()))
      best = i;
  if (best < 0) throw Error("model '" + m.name() + "': the linear model has no oscillatory mode at " +
                            m.parameter() + " = " + fmt(p));
  *w = es.eigenvalues()(best).imag();
  return es.eigenvectors().col(best).head(m.n());
}

// Lowest parameter over every limit cycle found (points and located folds).
void set_nonlinear_critical(HuntingResult& r) {
  r.any = !r.points.empty();
  if (!r.any) return;
  r.nonlinear_critical = r.points.front().p;
  for (const auto& p : r.points) r.nonlinear_critical = std::min(r.nonlinear_critical, p.p);
  for (const auto& f : r.folds) r.nonlinear_critical = std::min(r.nonlinear_critical, f.p);
}

}  // namespace

HuntingResult trace_hunting(const model::Model& m, const HuntingOptions& o) {
  HuntingResult r;
  if (o.ref_dof < 0 || o.ref_dof >= m.n())
    throw Error("hunting: ref_dof = " + std::to_string(o.ref_dof) + " is not a DOF of model '" + m.name() + "'");
  r.linear = model::linear_hopf(m, o.p_min, o.p_max);
  std::vector<double> starts = o.A_start;
  if (starts.empty()) {
    if (!r.linear.found) throw Error("hunting: " + r.linear.why + " and no start amplitude (A_start) was given");
    starts.push_back(1e-3 * o.A_max);
  }
  LimitCycle lc(m, o.ref_dof);
  const double p_guess = r.linear.found ? r.linear.p : 0.5 * (o.p_min + o.p_max);
  double w_guess = 0.0;
  const model::VectorXcd X_guess = linear_mode(m, p_guess, &w_guess);
  int branch_id = 0;
  for (double A0 : starts) {
    // Start at a fixed amplitude (the seed's eigenvalue method gives the point), or at a fixed
    // parameter with the linear mode as the guess (loci flat in amplitude, e.g. Rayleigh).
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
      const VectorXd guess = lc.pack(X_guess * (A0 / std::abs(X_guess(o.ref_dof))), w_guess, p_guess);
      lc.set_reference(guess);
      continuation::Options no;
      no.tol = o.tol;
      no.max_newton = 15;
      const continuation::Correction c = continuation::correct(lc, guess, lc.iA(), no);
      if (c.ok && lc.invalid(c.x).empty() && c.x(lc.ip()) >= o.p_min && c.x(lc.ip()) <= o.p_max) {
        es.ok = true;
        es.x = c.x;
      } else {
        es = problems::eigen_method(lc, A0, X_guess, w_guess, p_guess, o.p_min, o.p_max, 1e-3);
      }
    }
    if (!es.ok) {
      r.branches.push_back({0, "start", "no limit cycle found at A = " + fmt(A0) + ": " + es.why, A0});
      continue;
    }
    lc.set_reference(es.x);
    continuation::Options co;
    co.h0 = o.h0;
    co.hmax = o.hmax;
    co.tol = o.tol;
    co.max_points = o.max_points;
    co.fold_index = lc.ip();
    co.bounds = {{lc.ip(), o.p_min, o.p_max, m.parameter()}, {lc.iA(), o.A_min, o.A_max, "amplitude"}};
    for (int dir : {+1, -1}) {
      VectorXd d = VectorXd::Zero(lc.dim());
      d(at_p ? lc.ip() : lc.iA()) = dir;
      const continuation::Branch b = continuation::trace(lc, es.x, d, co, at_p ? lc.ip() : lc.iA());
      r.residual_evals += b.residual_evals;
      r.newton_total += b.newton_total;
      BranchInfo info{static_cast<int>(b.points.size()), std::string(dir > 0 ? "increasing " : "decreasing ") + (at_p ? m.parameter() : "amplitude"),
                      b.stop_reason, A0};
      // The start point is shared by both directions: keep it once.
      const std::size_t first = dir > 0 ? 0 : 1;
      if (b.points.empty()) info.stop_reason = "start point: " + b.stop_reason;
      for (std::size_t i = first; i < b.points.size(); ++i) {
        const auto& pt = b.points[i];
        LocusPoint lp;
        lp.branch = branch_id;
        lp.x = pt.x;
        lp.p = pt.x(lc.ip());
        lp.A = pt.x(lc.iA());
        lp.w = pt.x(lc.iw());
        lp.residual = pt.residual;
        lp.X = lc.X(pt.x);
        lp.stability = problems::table41_stability(lc, pt.x, o.xi);
        r.points.push_back(lp);
      }
      for (const auto& sp : b.specials)
        if (sp.kind == "fold") r.folds.push_back({sp.point.x(lc.ip()), sp.point.x(lc.iA()), sp.point.x(lc.iw())});
      r.branches.push_back(info);
      if (!o.quiet)
        std::cerr << "hunting: branch " << branch_id << " (" << info.direction << " from A = " << A0 << "): "
                  << info.points << " points, " << b.specials.size() << " special points; " << b.stop_reason << "\n";
      ++branch_id;
    }
  }
  set_nonlinear_critical(r);
  return r;
}

HuntingResult eigen_hunting(const model::Model& m, const HuntingOptions& o, int steps) {
  HuntingResult r;
  if (o.A_start.empty()) throw Error("hunting --method eigen: needs A_start (the first amplitude)");
  if (steps < 2) throw Error("hunting --method eigen: needs at least 2 amplitude steps");
  r.linear = model::linear_hopf(m, o.p_min, o.p_max);
  LimitCycle lc(m, o.ref_dof);
  double p = r.linear.found ? r.linear.p : 0.5 * (o.p_min + o.p_max), w = 0.0;
  model::VectorXcd X = linear_mode(m, p, &w);
  BranchInfo info{0, "increasing amplitude (eigenvalue method)", "reached amplitude = " + fmt(o.A_max), o.A_start[0]};
  for (int i = 0; i < steps; ++i) {
    const double A = o.A_start[0] + (o.A_max - o.A_start[0]) * i / (steps - 1);
    const problems::EigenStart es = problems::eigen_method(lc, A, X, w, p, o.p_min, o.p_max);
    if (!es.ok) {
      info.stop_reason = "eigenvalue method failed at A = " + fmt(A) + ": " + es.why;
      break;
    }
    LocusPoint lp;
    lp.x = es.x;
    lp.p = p = es.x(lc.ip());
    lp.A = A;
    lp.w = w = es.x(lc.iw());
    lp.X = X = lc.X(es.x);
    VectorXd F;
    lc.set_reference(es.x);
    lc.residual(es.x, F);
    lp.residual = F.lpNorm<Eigen::Infinity>();
    lp.stability = problems::table41_stability(lc, es.x, o.xi);
    r.points.push_back(lp);
    const std::size_t k = r.points.size();
    if (k >= 3 && (r.points[k - 1].p - r.points[k - 2].p) * (r.points[k - 2].p - r.points[k - 3].p) < 0)
      r.folds.push_back({r.points[k - 2].p, r.points[k - 2].A, r.points[k - 2].w});
    ++info.points;
  }
  r.branches.push_back(info);
  set_nonlinear_critical(r);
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
  const std::vector<continuation::Bound> bounds = {{lc.ip(), o.p_min, std::min(1.01 * p_best, o.p_max), m.parameter()},
                                                   {lc.iA(), b_lo, b_hi, "amplitude"},
                                                   {lc.iw(), 0.5 * w_best, 2.0 * w_best, "frequency"}};
  optimize::MinimizeOptions mo;
  mo.constraint_tol = std::max(o.tol, 1e-12);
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
  if (!c.hunting) throw Error("case file " + path + ": no [hunting] section (needed by a hunting analysis)");
  return {std::move(c.model), *c.hunting};
}

}  // namespace dfcont::analysis
