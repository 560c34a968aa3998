#include "dfcont/continuation/continuation.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "dfcont/error.hpp"

namespace dfcont::continuation {

namespace {

// The problem seen in scaled unknowns y = x / s.
struct Scaled {
  const Problem& p;
  VectorXd s;
  int* evals;
  VectorXd x(const VectorXd& y) const { return y.cwiseProduct(s); }
  VectorXd y(const VectorXd& x) const { return x.cwiseQuotient(s); }
  VectorXd F(const VectorXd& y) const {
    VectorXd f(p.dim() - 1);
    p.residual(x(y), f);
    if (evals) ++*evals;
    return f;
  }
  // Jacobian in scaled unknowns. With f0 = F(y) given, forward differences (m evaluations, enough
  // for Newton); without, central differences (2m, for tangents that locate folds).
  MatrixXd J(const VectorXd& y, const VectorXd* f0 = nullptr, bool* analytic = nullptr) const {
    const int m = p.dim();
    MatrixXd J(m - 1, m);
    const bool an = p.jacobian(x(y), J);
    if (analytic) *analytic = an;
    if (an) return J * s.asDiagonal();
    VectorXd yp = y, ym = y;
    for (int j = 0; j < m; ++j) {
      const double h = (f0 ? 1e-8 : 1e-6) * std::max(1.0, std::fabs(y(j)));
      yp(j) = y(j) + h;
      if (f0) {
        J.col(j) = (F(yp) - *f0) / h;
      } else {
        ym(j) = y(j) - h;
        J.col(j) = (F(yp) - F(ym)) / (2.0 * h);
        ym(j) = y(j);
      }
      yp(j) = y(j);
    }
    return J;
  }
};

bool finite(const VectorXd& v) { return v.allFinite(); }

Correction newton(const Scaled& sp, VectorXd y, const VectorXd& a, const VectorXd& yref, const Options& o) {
  Correction c;
  const int m = sp.p.dim();
  const double step_ok = std::max(o.step_tol, 1e-3 * std::sqrt(o.tol));
  double last_step = 0.0;
  for (int it = 0; it <= o.max_newton; ++it) {
    VectorXd f;
    try {
      f = sp.F(y);
    } catch (const Error&) {
      return c;  // the residual is undefined here (e.g. outside a table): not a solution
    }
    if (!finite(f)) return c;
    const double res = f.lpNorm<Eigen::Infinity>();
    // Converged when the residual is small and the last Newton step was already tiny: the
    // error of the current iterate is then below that step's square, no new Jacobian needed.
    if (it > 0 && res <= o.tol && last_step <= step_ok) {
      c.ok = true;
      c.x = y;
      c.residual = res;
      return c;
    }
    MatrixXd G(m, m);
    bool analytic = false;
    const MatrixXd J = sp.J(y, &f, &analytic);
    G.topRows(m - 1) = J;
    // Kept for the tangent only when analytic: forward differences are too coarse to locate folds.
    if (analytic) c.J = J;
    else c.J.resize(0, 0);
    G.row(m - 1) = a.transpose();
    VectorXd rhs(m);
    rhs.head(m - 1) = -f;
    rhs(m - 1) = -a.dot(y - yref);
    Eigen::PartialPivLU<MatrixXd> lu(G);
    const VectorXd dy = lu.solve(rhs);
    if (!finite(dy)) return c;
    last_step = dy.lpNorm<Eigen::Infinity>();
    if (res <= o.tol && last_step <= step_ok) {
      c.ok = true;
      c.x = y;
      c.residual = res;
      c.iterations = it;
      return c;
    }
    y += dy;
    c.iterations = it + 1;
  }
  return c;
}

// Tangent at y; `J` (if given) is a Jacobian formed within a converged Newton step of y, which
// is as good for the tangent and saves forming another.
VectorXd null_vector(const Scaled& sp, const VectorXd& y, const VectorXd& prev, const MatrixXd* J = nullptr) {
  const int m = sp.p.dim();
  MatrixXd G(m, m);
  G.topRows(m - 1) = J && J->rows() == m - 1 ? *J : sp.J(y);
  G.row(m - 1) = prev.transpose();
  VectorXd rhs = VectorXd::Zero(m);
  rhs(m - 1) = 1.0;
  VectorXd t = G.fullPivLu().solve(rhs);
  if (!finite(t) || t.norm() == 0.0) {
    Eigen::JacobiSVD<MatrixXd> svd(G.topRows(m - 1), Eigen::ComputeFullV);
    t = svd.matrixV().col(m - 1);
  }
  t.normalize();
  if (t.dot(prev) < 0.0) t = -t;
  return t;
}

class Tracer {
 public:
  Tracer(const Problem& p, const Options& o) : sp_{p, p.scale(), &evals_}, o_(o) {}

  Branch run(const VectorXd& x0, const VectorXd& direction, int fixed) {
    Branch b;
    const int m = sp_.p.dim();
    if (x0.size() != m) throw Error("continuation: start vector has " + std::to_string(x0.size()) +
                                    " unknowns, the problem has " + std::to_string(m));
    VectorXd a = VectorXd::Zero(m);
    a(fixed) = 1.0;
    const VectorXd y0 = sp_.y(x0);
    Correction c = newton(sp_, y0, a, y0, o_);
    if (!c.ok) {
      b.stop_reason = "the start point did not converge (residual above " + fmt(o_.tol) + ")";
      b.residual_evals = evals_;
      return b;
    }
    VectorXd dir = sp_.y(direction);
    if (dir.norm() == 0.0) dir = VectorXd::Unit(m, fixed == 0 ? 1 : 0);
    VectorXd t = null_vector(sp_, c.x, dir.normalized());
    if (t.dot(dir) < 0.0) t = -t;
    push(b, c, t);
    double h = o_.h0;
    const std::string why = loop(b, h);
    b.stop_reason = why;
    b.residual_evals = evals_;
    return b;
  }

 private:
  void push(Branch& b, const Correction& c, const VectorXd& t) {
    Point pt;
    pt.x = sp_.x(c.x);
    pt.tangent = t;
    pt.residual = c.residual;
    pt.newton = c.iterations;
    b.newton_total += c.iterations;
    b.points.push_back(pt);
    ys_.push_back(c.x);
  }

  // Corrected point at arclength s from y along t (hyperplane orthogonal to t).
  Correction at(const VectorXd& y, const VectorXd& t, double s) const {
    return newton(sp_, y + s * t, t, y + s * t, o_);
  }

  // Locates a sign change of g(corrected point, its tangent) for s in (0, h].
  template <class G>
  std::optional<std::pair<Correction, VectorXd>> locate(const VectorXd& y, const VectorXd& t, double h, double g0,
                                                        double gh, const G& g) {
    double a = 0.0, b = h, fa = g0, fb = gh;
    std::optional<std::pair<Correction, VectorXd>> best;
    for (int it = 0; it < 60; ++it) {
      double s = (fa * b - fb * a) / (fa - fb);
      if (!(s > a && s < b)) s = 0.5 * (a + b);
      Correction c = at(y, t, s);
      if (!c.ok) return best;
      const VectorXd ts = null_vector(sp_, c.x, t);
      const double fs = g(c.x, ts);
      best = std::make_pair(c, ts);
      if (std::fabs(fs) < 1e-12 || b - a < 1e-12 * h) return best;
      if ((fs < 0.0) == (fa < 0.0)) {
        a = s, fa = fs;
        fb *= 0.5;  // Illinois step keeps the bracket shrinking from both sides
      } else {
        b = s, fb = fs;
        fa *= 0.5;
      }
    }
    return best;
  }

  std::string loop(Branch& b, double h) {
    while (true) {
      if (static_cast<int>(b.points.size()) >= o_.max_points)
        return "point budget reached (" + std::to_string(o_.max_points) + " points)";
      const VectorXd y = ys_.back(), t = b.points.back().tangent;
      Correction c = at(y, t, h);
      VectorXd tn;
      if (c.ok) tn = null_vector(sp_, c.x, t, &c.J);
      if (!c.ok || std::acos(std::clamp(tn.dot(t), -1.0, 1.0)) > o_.max_turn) {
        h *= 0.5;
        if (h < o_.hmin)
          return c.ok ? "tangent turns too fast even at the minimum step (possible branch point or cusp)"
                      : "corrector failed to converge at the minimum step " + fmt(o_.hmin) + " (residual tolerance " +
                            fmt(o_.tol) + ")";
        continue;
      }
      const VectorXd xn = sp_.x(c.x);
      if (const std::string bad = sp_.p.invalid(xn); !bad.empty()) return bad;
      // Folds in the chosen component.
      if (o_.fold_index >= 0 && (tn(o_.fold_index) < 0.0) != (t(o_.fold_index) < 0.0)) {
        const int k = o_.fold_index;
        auto f = locate(y, t, h, t(k), tn(k), [k](const VectorXd&, const VectorXd& ts) { return ts(k); });
        if (f) b.specials.push_back({"fold", make_point(f->first, f->second), b.points.size() - 1});
      }
      for (const auto& ev : o_.events) {
        const double g0 = ev.g(sp_.x(y)), g1 = ev.g(xn);
        if ((g0 < 0.0) == (g1 < 0.0)) continue;
        auto f = locate(y, t, h, g0, g1, [&](const VectorXd& yc, const VectorXd&) { return ev.g(sp_.x(yc)); });
        if (f) b.specials.push_back({"event:" + ev.name, make_point(f->first, f->second), b.points.size() - 1});
        if (ev.stop) {
          if (f) push(b, f->first, f->second);
          return "event " + ev.name;
        }
      }
      for (const auto& bd : o_.bounds) {
        const double v = xn(bd.index);
        if (v >= bd.lo && v <= bd.hi) continue;
        const double edge = v < bd.lo ? bd.lo : bd.hi;
        auto g = [&](const VectorXd& yc) { return sp_.x(yc)(bd.index) - edge; };
        auto f = locate(y, t, h, g(y), g(c.x), [&](const VectorXd& yc, const VectorXd&) { return g(yc); });
        if (f) {
          push(b, f->first, f->second);
          b.specials.push_back({"bound", b.points.back(), b.points.size() - 1});
        }
        return "reached " + (bd.name.empty() ? "unknown " + std::to_string(bd.index) : bd.name) + " = " + fmt(edge);
      }
      push(b, c, tn);
      rescale(b, xn);
      if (o_.detect_loop && b.points.size() > 8 && (c.x - ys_.front()).norm() < 0.5 * h &&
          far_ > 4.0 * o_.hmin)
        return "branch closed on itself (returned to the start point)";
      far_ = std::max(far_, (c.x - ys_.front()).norm());
      if (c.iterations <= 3) h = std::min(1.5 * h, o_.hmax);
      else if (c.iterations >= 7) h *= 0.7;
    }
  }

  // Switches to the problem's new scales: stored points and tangents move to the new coordinates.
  void rescale(Branch& b, const VectorXd& x) {
    VectorXd next;
    if (!sp_.p.rescale(x, sp_.s, next) || next.size() != sp_.s.size() || !finite(next) || next.minCoeff() <= 0.0)
      return;
    const VectorXd ratio = sp_.s.cwiseQuotient(next);
    for (auto& y : ys_) y = y.cwiseProduct(ratio);
    for (auto& pt : b.points) pt.tangent = pt.tangent.cwiseProduct(ratio).normalized();
    far_ = 0.0;
    for (const auto& y : ys_) far_ = std::max(far_, (y - ys_.front()).norm());
    sp_.s = next;
  }

  Point make_point(const Correction& c, const VectorXd& t) const {
    Point p;
    p.x = sp_.x(c.x);
    p.tangent = t;
    p.residual = c.residual;
    p.newton = c.iterations;
    return p;
  }

  int evals_ = 0;
  Scaled sp_;
  const Options& o_;
  std::vector<VectorXd> ys_;
  double far_ = 0.0;
};

}  // namespace

Correction correct(const Problem& p, const VectorXd& x0, int fixed, const Options& o) {
  int evals = 0;
  const Scaled sp{p, p.scale(), &evals};
  VectorXd a = VectorXd::Zero(p.dim());
  a(fixed) = 1.0;
  const VectorXd y0 = sp.y(x0);
  Correction c = newton(sp, y0, a, y0, o);
  c.x = sp.x(c.x);
  return c;
}

Branch trace(const Problem& p, const VectorXd& x0, const VectorXd& direction, const Options& o, int fixed) {
  Tracer tr(p, o);
  return tr.run(x0, direction, fixed);
}

}  // namespace dfcont::continuation
