#include "dfcont/analysis/forced.hpp"

#include "dfcont/analysis/case.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>

#include "dfcont/error.hpp"
#include "dfcont/models/builtin_models.hpp"

namespace dfcont::analysis {

using continuation::VectorXd;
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
  o.output_dof = cfg.integer(s + "output_dof", 0);
  o.shape = cfg.list(s + "shape", std::vector<double>(static_cast<std::size_t>(m.ni()), 1.0));
  o.max_points = cfg.integer(s + "max_points", o.max_points);
  o.h0 = cfg.num(s + "h0", o.h0);
  o.hmax = cfg.num(s + "hmax", o.hmax);
  o.tol = cfg.num(s + "tol", o.tol);
  auto need = [&](bool ok, const std::string& key, double v, const char* what) { cfg.require(ok, "forced." + key, v, what); };
  need(o.w_min > 0, "w_min", o.w_min, "must be > 0");
  need(o.w_max > o.w_min, "w_max", o.w_max, "must exceed w_min");
  for (double a : o.amplitudes) need(a > 0, "amplitude", a, "must be > 0");
  need(o.output_dof >= 0 && o.output_dof < m.n(), "output_dof", o.output_dof, "is not a DOF of the model");
  need(static_cast<int>(o.shape.size()) == m.ni(), "shape", double(o.shape.size()), "entries: one per model input");
  need(o.sweep == Sweep::frequency || (o.frequency > 0 && o.AR_max > 0), "frequency", o.frequency,
       "and AR_max must be > 0 for an amplitude sweep");
  need(o.max_points >= 2, "max_points", o.max_points, "must be >= 2");
  need(o.tol > 0 && o.tol < 1e-3, "tol", o.tol, "must be in (0, 1e-3)");
  return o;
}

namespace {

model::VectorXcd shape_of(const ForcedOptions& o) {
  model::VectorXcd s(static_cast<int>(o.shape.size()));
  for (std::size_t k = 0; k < o.shape.size(); ++k) s(static_cast<int>(k)) = o.shape[k];
  return s;
}

continuation::Options core_options(const ForcedOptions& o, const ForcedResponse& fr, double lo, double hi) {
  continuation::Options co;
  co.h0 = o.h0;
  co.hmax = o.hmax;
  co.tol = o.tol;
  co.max_points = o.max_points;
  co.fold_index = fr.ifree();
  co.bounds = {{fr.ifree(), lo, hi, fr.sweep() == Sweep::frequency ? "frequency" : "input amplitude"}};
  return co;
}

// Where the response goes at a fold of a frequency sweep: the stable solution at the same
// frequency elsewhere on the branch, above (jump up) or below (jump down) the fold.
void classify_jump(const std::vector<ForcedPoint>& pts, int branch, Jump& j) {
  const double wf = j.w, af = j.amplitude;
  double best = -1.0, target = 0.0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const ForcedPoint &a = pts[i], &b = pts[i + 1];
    if (a.branch != branch || b.branch != branch) continue;
    if ((a.w - wf) * (b.w - wf) > 0.0 || a.w == b.w) continue;
    if (!a.stability.stable || !b.stability.stable) continue;
    const double t = (wf - a.w) / (b.w - a.w), amp = a.amplitude + t * (b.amplitude - a.amplitude);
    const double gap = std::fabs(amp - af);
    if (gap > 1e-6 * af && (best < 0 || gap < best)) best = gap, target = amp;
  }
  if (best < 0) return;  // no stable solution to land on within the traced range: a plain fold
  j.kind = target > af ? "jump_up" : "jump_down";
  j.to = target;
}

ForcedPoint make_point(const ForcedResponse& fr, const continuation::Point& pt, int branch, int out) {
  ForcedPoint p;
  p.branch = branch;
  p.w = fr.w(pt.x);
  p.AR = fr.AR(pt.x);
  p.X = fr.X(pt.x);
  p.amplitude = std::abs(p.X(out));
  p.residual = pt.residual;
  p.stability = problems::slow_flow_stability(fr, pt.x);
  return p;
}

}  // namespace

ForcedResult trace_forced(const model::Model& m, const ForcedOptions& o) {
  ForcedResult r;
  const bool freq = o.sweep == Sweep::frequency;
  std::vector<double> fixed = freq ? o.amplitudes : std::vector<double>{o.frequency};
  int branch = 0;
  for (double f : fixed) {
    ForcedResponse fr(m, shape_of(o), o.sweep, f);
    const double start = freq ? o.w_min : 1e-3 * o.AR_max;
    const double w0 = freq ? start : f, AR0 = freq ? f : start;
    const VectorXd x0 = fr.pack(fr.linear_response(w0, AR0), start);
    // Scales from the far end of an amplitude sweep: the response grows with A_R by orders of
    // magnitude, and steps are measured in these scaled unknowns.
    fr.set_reference(freq ? x0 : fr.pack(fr.linear_response(f, o.AR_max), o.AR_max));
    VectorXd dir = VectorXd::Zero(fr.dim());
    dir(fr.ifree()) = 1.0;
    const auto co = core_options(o, fr, freq ? o.w_min : 0.0, freq ? o.w_max : o.AR_max);
    const continuation::Branch b = continuation::trace(fr, x0, dir, co, fr.ifree());
    for (const auto& pt : b.points) r.points.push_back(make_point(fr, pt, branch, o.output_dof));
    for (const auto& sp : b.specials)
      if (sp.kind == "fold")
        r.folds.push_back({fr.w(sp.point.x), fr.AR(sp.point.x), std::abs(fr.X(sp.point.x)(o.output_dof)), "fold",
                           fr.X(sp.point.x)});
    r.branches.push_back({f, static_cast<int>(b.points.size()),
                          b.points.empty() ? "start point: " + b.stop_reason : b.stop_reason});
    if (!o.quiet)
      std::cerr << "forced: branch " << branch << " (" << (freq ? "A_R = " : "w = ") << f << "): " << b.points.size()
                << " points, " << b.specials.size() << " special points; " << b.stop_reason << "\n";
    const std::size_t first_fold = r.folds.size() - static_cast<std::size_t>(std::count_if(
                                                        b.specials.begin(), b.specials.end(),
                                                        [](const auto& s) { return s.kind == "fold"; }));
    if (freq)
      for (std::size_t k = first_fold; k < r.folds.size(); ++k)
        classify_jump(r.points, branch, r.folds[k]);
    ++branch;
  }
  for (const auto& p : r.points)
    if (p.amplitude > r.peak.amplitude) r.peak = p;
  return r;
}

FoldCurveResult fold_curve(const model::Model& m, const ForcedOptions& o) {
  FoldCurveResult out;
  ForcedOptions fo = o;
  fo.sweep = Sweep::frequency;
  fo.quiet = true;
  const ForcedResult sweep = trace_forced(m, fo);
  const Jump* start = nullptr;
  for (const auto& f : sweep.folds) start = start ? start : &f;
  if (!start) throw Error("forced --two-parameter: the frequency sweep at A_R = " + fmt(o.amplitudes.front()) +
                          " has no fold to start the fold curve from");
  problems::FoldCurve fc(m, shape_of(o));
  VectorXd x0(fc.dim());
  for (int j = 0; j < m.n(); ++j) x0(2 * j) = start->X(j).real(), x0(2 * j + 1) = start->X(j).imag();
  x0(fc.iw()) = start->w;
  x0(fc.iAR()) = start->AR;
  fc.set_reference(x0);
  continuation::Options co;
  co.h0 = o.h0;
  co.hmax = o.hmax;
  co.tol = std::max(o.tol, 1e-9);  // the determinant row comes from differences
  co.max_points = o.max_points;
  co.fold_index = fc.iAR();
  const double AR_hi = o.AR_max > 0 ? o.AR_max : 10.0 * o.amplitudes.front();
  co.bounds = {{fc.iw(), o.w_min, o.w_max, "frequency"}, {fc.iAR(), 0.0, AR_hi, "input amplitude"}};
  for (int dir : {-1, +1}) {
    VectorXd d = VectorXd::Zero(fc.dim());
    d(fc.iAR()) = dir;
    const continuation::Branch b = continuation::trace(fc, x0, d, co, fc.iAR());
    auto amp = [&](const VectorXd& x) { return std::hypot(x(2 * o.output_dof), x(2 * o.output_dof + 1)); };
    for (std::size_t i = dir > 0 ? 1 : 0; i < b.points.size(); ++i) {
      const VectorXd& x = b.points[dir > 0 ? i : b.points.size() - 1 - i].x;
      out.points.push_back({x(fc.iw()), x(fc.iAR()), amp(x)});
    }
    for (const auto& sp : b.specials)
      if (sp.kind == "fold" && !out.cusp_found) {
        out.cusp_found = true;
        out.cusp = {sp.point.x(fc.iw()), sp.point.x(fc.iAR()), amp(sp.point.x)};
      }
    out.stop_reasons.push_back(b.stop_reason);
  }
  return out;
}

ForcedCase load_forced_case(const std::string& path, const std::vector<std::string>& overrides) {
  Case c = load_case(path, overrides);
  if (!c.forced) throw Error("case file " + path + ": no [forced] section (needed by a forced-response analysis)");
  return {std::move(c.model), *c.forced};
}

}  // namespace dfcont::analysis
