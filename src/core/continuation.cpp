#include "dfcont/core/continuation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "dfcont/error.hpp"

namespace dfcont::core {

namespace {

// The problem seen in scaled unknowns y = x / s.
struct Scaled {
  const Problem& p;
  VectorXd s;
  int* evals;
  VectorXd x(const VectorXd& y) const { return y.cwiseProduct(s); }
  VectorXd y(const VectorXd& x) const { return x.cwiseQuotient(s); }
  // Into existing storage: Newton evaluates this at every iterate, and for small problems an
  // allocation costs as much as the residual.
  void F(const VectorXd& y, VectorXd& f) const {
    thread_local VectorXd xs;
    xs = y.cwiseProduct(s);
    f.resize(p.dim() - 1);
    p.residual(xs, f);
    if (evals) ++*evals;
  }
  VectorXd F(const VectorXd& y) const {
    VectorXd f;
    F(y, f);
    return f;
  }
  // Jacobian in scaled unknowns, into J. With f0 = F(y) given, forward differences (m
  // evaluations, enough for Newton); without, central differences (2m, for tangents that locate
  // folds).
  void J(const VectorXd& y, MatrixXd& J, const VectorXd* f0 = nullptr, bool* analytic = nullptr) const {
    const int m = p.dim();
    J.resize(m - 1, m);
    thread_local VectorXd xs;
    xs = y.cwiseProduct(s);
    const bool an = p.jacobian(xs, J);
    if (analytic) *analytic = an;
    if (an) {
      J.array().rowwise() *= s.transpose().array();
      return;
    }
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
  }
  MatrixXd J(const VectorXd& y) const {
    MatrixXd out;
    J(y, out);
    return out;
  }
};

bool finite(const VectorXd& v) { return v.allFinite(); }

// A quasi-Newton iterate is kept while its residual falls at least by this factor.
constexpr double kQuasiDecrease = 0.5;

// The analytic or difference Jacobian at y (scaled) into J; `analytic` says which. False (with
// the reason in c.why) where the problem cannot form it.
bool formed_jacobian(const Scaled& sp, const VectorXd& y, const VectorXd& f, MatrixXd& J, bool& analytic,
                     Correction& c) {
  try {
    sp.J(y, J, &f, &analytic);
    return true;
  } catch (const Error& e) {
    c.why = e.what();
    return false;
  }
}

// Residual and arclength condition together, the merit the line search decreases.
double merit(const VectorXd& f, const VectorXd& a, const VectorXd& y, const VectorXd& yref) {
  const double r = a.dot(y - yref);
  return std::sqrt(f.squaredNorm() + r * r);
}

// The fraction of the Newton step dy from y that decreases the merit (Armijo, halving up to
// 2^-10), with the residual there left in f_try; 0 when none does or a trial's residual is
// undefined (then the full step, and Newton's own tests decide). A set-valued law (Coulomb
// friction by the sign law) makes the residual's derivative unbounded where a pair of sign
// changes is born, and undamped Newton then cycles between two such sign patterns.
double backtrack(const Scaled& sp, const VectorXd& y, const VectorXd& dy, const VectorXd& a, const VectorXd& yref,
                 const VectorXd& f, VectorXd& f_try) {
  const double m0 = merit(f, a, y, yref);
  VectorXd trial;
  double lambda = 1.0;
  for (int k = 0; k <= 10; ++k, lambda *= 0.5) {
    trial = y + lambda * dy;
    try {
      sp.F(trial, f_try);
    } catch (const Error&) {
      return 0.0;
    }
    if (finite(f_try) && merit(f_try, a, trial, yref) <= (1.0 - 1e-4 * lambda) * m0) return lambda;
  }
  return 0.0;
}

// `quasi` (scaled; empty: none) is a Jacobian from near y, the last converged point's. Given,
// Newton starts from it and improves it by Broyden's update, forming the Jacobian only where the
// residual stops falling: a problem whose Jacobian costs many residuals (shooting: a monodromy
// is an integration with N + 1 sensitivities) forms few. Without it, a Jacobian per iterate.
Correction newton(const Scaled& sp, VectorXd y, const VectorXd& a, const VectorXd& yref, const Options& o,
                  const MatrixXd* quasi = nullptr) {
  Correction c;
  const int m = sp.p.dim();
  const double step_ok = std::max(o.step_tol, 1e-3 * std::sqrt(o.tol));
  double last_step = 0.0, last_res = 0.0;
  const bool broyden = quasi && quasi->rows() == m - 1 && quasi->cols() == m;
  MatrixXd Jq = broyden ? *quasi : MatrixXd();
  VectorXd f, f_prev, dy, rhs(m);
  double best = std::numeric_limits<double>::infinity();
  int since_best = 0;
  bool have_f = false;  // the line search has evaluated the residual at y already
  for (int it = 0; it <= o.max_newton; ++it) {
    if (!have_f) {
      try {
        sp.F(y, f);
      } catch (const Error& e) {
        c.why = e.what();  // the residual is undefined here (e.g. outside a table): not a solution
        return c;
      }
    }
    have_f = false;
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
    if (res < best) best = res, since_best = 0;
    else if (o.newton_stall > 0 && ++since_best >= o.newton_stall) {
      c.why = "the corrector stalled (residual " + fmt(res) + ", not below its best " + fmt(best) + " for " +
              std::to_string(since_best) + " iterates)";
      return c;
    }
    // One bordered matrix and LU per thread: Newton runs at every step and every location
    // iterate, and for small problems their allocations cost as much as the factorisation.
    thread_local MatrixXd G;
    thread_local Eigen::PartialPivLU<MatrixXd> lu;
    G.resize(m, m);
    const bool update = broyden && (it == 0 || res <= kQuasiDecrease * last_res);
    if (update) {
      if (it > 0 && dy.squaredNorm() > 0.0) Jq += ((f - f_prev) - Jq * dy) * (dy.transpose() / dy.squaredNorm());
      G.topRows(m - 1) = Jq;
      c.J.resize(0, 0);  // an approximation: the tangent forms its own
    } else {
      bool analytic = false;
      if (!formed_jacobian(sp, y, f, c.J, analytic, c)) return c;
      G.topRows(m - 1) = c.J;
      if (broyden) Jq = c.J;
      // Kept for the tangent only when analytic: forward differences are too coarse to locate folds.
      if (!analytic) c.J.resize(0, 0);
    }
    G.row(m - 1) = a.transpose();
    rhs.head(m - 1) = -f;
    rhs(m - 1) = -a.dot(y - yref);
    lu.compute(G);
    dy = lu.solve(rhs);
    if (!finite(dy)) return c;
    last_step = dy.lpNorm<Eigen::Infinity>();
    if (last_step > o.max_correction) {
      // Far outside the neighbourhood the guess stood for: the residual there may cost much to
      // evaluate (an orbit of a speed of the wrong sign runs the integrator to its step limit).
      c.why = "the corrector diverged (a Newton step of " + fmt(last_step) + " scaled units)";
      return c;
    }
    if (res <= o.tol && last_step <= step_ok) {
      c.ok = true;
      c.x = y;
      c.residual = res;
      c.iterations = it;
      return c;
    }
    f_prev.swap(f), last_res = res;
    if (o.line_search) {
      const double lambda = backtrack(sp, y, dy, a, yref, f_prev, f);
      if (lambda > 0.0 && lambda < 1.0) dy *= lambda, last_step *= lambda;
      have_f = lambda > 0.0;
    }
    y += dy;
    c.iterations = it + 1;
  }
  return c;
}

// Sign of det(G) from its LU factors (the product of the pivots can overflow).
int determinant_sign(const Eigen::FullPivLU<MatrixXd>& lu) {
  int sign = static_cast<int>(lu.permutationP().determinant() * lu.permutationQ().determinant());
  const auto d = lu.matrixLU().diagonal();
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    if (d(i) == 0.0 || !std::isfinite(d(i))) return 0;
    if (d(i) < 0.0) sign = -sign;
  }
  return sign;
}

// Tangent at y; `J` (if given and formed) is a Jacobian formed within a converged Newton step of
// y, which is as good for the tangent and saves forming another; given but empty, it receives
// the Jacobian formed here. `orientation` (if given) receives the sign of det [J; t^T], which
// keeps its sign along a smooth branch, folds included (0: unknown).
VectorXd null_vector(const Scaled& sp, const VectorXd& y, const VectorXd& prev, MatrixXd* J = nullptr,
                     int* orientation = nullptr) {
  const int m = sp.p.dim();
  thread_local MatrixXd G, Jy;
  thread_local VectorXd rhs;
  G.resize(m, m);
  if (J && J->rows() != m - 1) sp.J(y, *J);
  if (!J) sp.J(y, Jy);
  G.topRows(m - 1) = J ? *J : Jy;
  G.row(m - 1) = prev.transpose();
  rhs.setZero(m);
  rhs(m - 1) = 1.0;
  // Full pivoting: partial pivoting, cheaper, moves the tangent by round-off, and that alone
  // lost one of the half car's two DF rock-and-roll folds.
  thread_local Eigen::FullPivLU<MatrixXd> lu;
  lu.compute(G);
  VectorXd t = lu.solve(rhs);
  // t solves G t = e_m, so prev.t = 1 and det [J; t^T] = |t|^2 det G: the same sign.
  int sign = determinant_sign(lu);
  if (!finite(t) || t.norm() == 0.0) {
    Eigen::JacobiSVD<MatrixXd> svd(G.topRows(m - 1), Eigen::ComputeFullV);
    t = svd.matrixV().col(m - 1);
    sign = 0;
  }
  t.normalize();
  if (t.dot(prev) < 0.0) t = -t;
  if (orientation) *orientation = sign;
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
    if (fixed < 0 || fixed >= m) throw Error("continuation: the held unknown " + std::to_string(fixed) + " is not one of " + std::to_string(m));
    VectorXd a = VectorXd::Zero(m);
    a(fixed) = 1.0;
    const VectorXd y0 = sp_.y(x0);
    // A start guess may lie far off: Newton is given every iterate there, stalls or not.
    Options start = o_;
    start.newton_stall = 0;
    Correction c = newton(sp_, y0, a, y0, start);
    if (!c.ok) {
      b.stop_reason = "the start point did not converge (residual above " + fmt(o_.tol) + ")" +
                      (c.why.empty() ? "" : ": " + c.why);
      b.residual_evals = evals_;
      return b;
    }
    VectorXd dir = sp_.y(direction);
    if (dir.norm() == 0.0) dir = VectorXd::Unit(m, fixed == 0 ? 1 : 0);
    VectorXd t;
    Spectrum s0;
    try {
      t = null_vector(sp_, c.x, dir.normalized(), &quasi_, &orientation_);
      s0 = spectrum(sp_.x(c.x));
    } catch (const Error& e) {
      b.stop_reason = std::string("the start point converged but its tangent or stability failed: ") + e.what();
      b.residual_evals = evals_;
      return b;
    }
    if (t.dot(dir) < 0.0) t = -t, orientation_ = -orientation_;
    push(b, c, t, std::move(s0));
    double h = o_.h0;
    const std::string why = loop(b, h);
    b.stop_reason = why;
    b.residual_evals = evals_;
    return b;
  }

 private:
  Spectrum spectrum(const VectorXd& x) const { return o_.stability ? (*o_.stability)(x) : Spectrum{}; }

  void push(Branch& b, const Correction& c, const VectorXd& t, Spectrum s) {
    b.points.push_back(make_point(c, t));
    b.points.back().spectrum = std::move(s);
    if (o_.on_point) o_.on_point(b.points.back().x, b.points.size());
    b.newton_total += c.iterations;
    ys_.push_back(c.x);
  }

  // Newton's first iterate at arclength s from the last point y along its tangent t: on the
  // tangent, or with Options::curved_predictor also bent by the branch's curvature, estimated
  // from the last two tangents (a second-order predictor: a smaller first residual, fewer
  // corrector iterates at the same step).
  VectorXd predicted(const VectorXd& y, const VectorXd& t, double s) const {
    // A turn over the step beyond the largest one a step may take is not a curvature but a
    // corner the last step crossed (a contact reached): the tangent alone then.
    if (!o_.curved_predictor || curv_.size() != y.size() || s * curv_.norm() > o_.max_turn) return y + s * t;
    return y + s * t + (0.5 * s * s) * curv_;
  }

  // Corrected point at arclength s from y along t (hyperplane orthogonal to t).
  // `near` (reuse_jacobian only; empty: none): a Jacobian formed nearer than the step's start,
  // Broyden's start instead of the extrapolated one (a special point's location iterates).
  Correction at(const VectorXd& y, const VectorXd& t, double s, const MatrixXd* near = nullptr) const {
    if (!o_.reuse_jacobian) return newton(sp_, predicted(y, t, s), t, y + s * t, o_);
    if (near && near->rows() == quasi_.rows() && near->cols() == quasi_.cols())
      return newton(sp_, predicted(y, t, s), t, y + s * t, o_, near);
    // The last two points' Jacobians extrapolated along the branch: an error of order s^2
    // instead of s, so that the quasi-Newton iterates contract fast from the start.
    MatrixXd J = quasi_;
    if (quasi_prev_.rows() == J.rows() && quasi_prev_.cols() == J.cols() && quasi_gap_ > 0.0)
      J += (quasi_ - quasi_prev_) * (s / quasi_gap_);
    return newton(sp_, predicted(y, t, s), t, y + s * t, o_, &J);
  }

  // A step whose orientation (det [J; t^T]) flips either crossed a branch point or left its arm:
  // it overshot a sharp fold, or where two arms run close Newton landed on the other one, whose
  // tangent, turned to agree with t, points back along it (the branch then retraces itself).
  // Two half steps tell: across a branch point they reach the full step's point and flip too;
  // from another arm they stay on their own. When a half step fails, the step is kept.
  bool crosses_branch_point(const VectorXd& y, const VectorXd& t, double h, const VectorXd& full) const {
    Correction a = at(y, t, 0.5 * h);
    if (!a.ok) return true;
    int oa = 0, ob = 0;
    const VectorXd ta = null_vector(sp_, a.x, t, &a.J, &oa);
    if (oa * orientation_ < 0) return false;  // flips within the first half: halve
    const VectorXd guess = a.x + 0.5 * h * ta;
    Correction b = newton(sp_, guess, ta, guess, o_, o_.reuse_jacobian ? &a.J : nullptr);
    if (!b.ok) return true;
    null_vector(sp_, b.x, ta, &b.J, &ob);
    return ob * orientation_ < 0 && (b.x - full).norm() < 0.1 * h;
  }

  struct Located {
    Correction c;
    VectorXd t;
    double s = 0.0;  // arclength from the step's start
  };

  // The bracket's ends: corrected point and tangent (scaled).
  struct End {
    VectorXd y, t;
  };

  // Unknown k near a turning point, seen from the bracket's ends: the lines through the ends'
  // values along their tangents meet at arclength `s` (from y along t), and the turning value
  // lies between the meeting value and the ends' values, for a smooth fold and for a corner
  // alike, so `spread` bounds its error. Parallel lines: NaN and an infinite spread.
  struct Turning {
    double s = std::numeric_limits<double>::quiet_NaN(), meet = s, spread = std::numeric_limits<double>::infinity();
  };
  static Turning turning_point(const VectorXd& y, const VectorXd& t, const End& a, const End& b, int k) {
    Turning r;
    const double sa = t.dot(a.y - y), sb = t.dot(b.y - y);
    const double da = a.t(k) / t.dot(a.t), db = b.t(k) / t.dot(b.t);  // dy_k / ds at each end
    if (!(std::fabs(da - db) > 0.0)) return r;
    r.s = (b.y(k) - a.y(k) + da * sa - db * sb) / (da - db);
    r.meet = a.y(k) + da * (r.s - sa);
    r.spread = std::max(std::fabs(a.y(k) - r.meet), std::fabs(b.y(k) - r.meet));
    return r;
  }

  // Locates a sign change of g(corrected point, its tangent) for s in (0, h] by the Illinois
  // secant. `guess` (in (0, h), else ignored) is tried first: special points cluster (a fold and
  // the change of stability it causes), so one located in the same step is a good start. For a
  // turning point of unknown `turning` (>= 0, Monitor::turning) with Options::turning_tol set,
  // an iterate whose test stays far from zero suggests a corner of the branch (an orbit grazing
  // a contact), where the test jumps and then dithers and no secant drives it to zero: the
  // bracket is then split where the arms' tangent lines from its ends `ea`, `eb` meet (exact
  // for straight arms), and location stops once those pin the turning value to turning_tol.
  template <class G>
  std::optional<Located> locate(const VectorXd& y, const VectorXd& t, double h, double g0, double gh, const G& g,
                                double ftol, double stol, double guess, End ea, End eb, int turning, bool tangents) {
    double a = 0.0, b = h, fa = g0, fb = gh;
    std::optional<Located> best;
    int side = 0;                     // which end the last iterate replaced (-1: a, +1: b)
    double width1 = h, width2 = h;    // the bracket one and two iterations back
    bool bisect = false;
    const bool corners = turning >= 0 && o_.turning_tol > 0.0;
    bool split = false, stalled = false;  // the last / some iterate's test stayed far from zero
    MatrixXd near;                        // the last iterate's Jacobian (Options::reuse_jacobian)
    for (int it = 0; it < 60; ++it) {
      double s = bisect ? 0.5 * (a + b) : (fa * b - fb * a) / (fa - fb);
      double predicted = std::numeric_limits<double>::quiet_NaN();  // turning value where split
      if (split) {
        const Turning c = turning_point(y, t, ea, eb, turning);
        const double margin = 0.01 * (b - a);
        if (c.s > a + margin && c.s < b - margin) s = c.s, predicted = c.meet;
        // Meeting next to an end: that end is near the corner, the other far off, and its
        // tangent line is a poor guide. A probe as far beyond the meeting point brings it in.
        else if (c.s > a && c.s <= a + margin) s = a + 2.0 * (c.s - a);
        else if (c.s < b && c.s >= b - margin) s = b - 2.0 * (b - c.s);
      }
      if (it == 0 && guess > a && guess < b) s = guess;
      if (it == 1 && best && best->s == guess) {  // a probe just past the guess, on the root's side
        const double d = 1e-4 * h;
        s = guess == a ? std::min(a + d, b) : std::max(b - d, a);
      }
      if (!(s > a && s < b)) s = 0.5 * (a + b);
      Correction c = at(y, t, s, &near);
      if (!c.ok && near.size() > 0) c = at(y, t, s);  // the nearest Jacobian may be a fold's other side
      if (!c.ok) return best;
      // The tangent from the Jacobian at the iterate itself (a fold's test is no more accurate
      // than it); quasi-Newton then starts the next iterate's corrector from that Jacobian.
      VectorXd ts;
      if (tangents || corners) {
        if (o_.reuse_jacobian) near.resize(0, 0);
        ts = null_vector(sp_, c.x, t, o_.reuse_jacobian ? &near : nullptr);
      }
      const double fs = g(c.x, ts);
      best = Located{std::move(c), std::move(ts), s};
      if (std::fabs(fs) < ftol || b - a < stol * h) return best;
      // Illinois: an end kept twice running has its value halved, so that the secant moves it.
      if ((fs < 0.0) == (fa < 0.0)) {
        a = s, fa = fs;
        if (corners) ea = {best->c.x, best->t};
        if (side == -1) fb *= 0.5;
        side = -1;
      } else {
        b = s, fb = fs;
        if (corners) eb = {best->c.x, best->t};
        if (side == +1) fa *= 0.5;
        side = +1;
      }
      if (corners) {
        // The arms met where their tangent lines said, or the bracket's ends pin the value (to
        // turning_tol of it, or of its scale where it is smaller: a turning value of 0 is pinned too).
        const double q = best->c.x(turning), pin = o_.turning_tol * std::max(std::fabs(q), 1.0);
        if (std::fabs(q - predicted) <= pin || (stalled && turning_point(y, t, ea, eb, turning).spread <= pin))
          return best;
      }
      // A test that jumps (a verdict, a contact) defeats any secant: bisect when two iterates
      // together did not halve the bracket. Once it has jumped, the arms' tangent lines guide
      // every iterate: where an arm flattens into the corner its test is small, and a secant
      // would creep along it.
      bisect = b - a > 0.5 * width2;
      split = corners && (stalled || std::fabs(fs) > 0.25 * std::min(std::fabs(g0), std::fabs(gh)));
      stalled = stalled || split;
      width2 = width1, width1 = b - a;
    }
    return best;
  }

  // Runs every monitor on the step from the last point to (c, tn); returns a stop reason when
  // a stopping monitor fired (its located point is then the branch's last).
  std::optional<std::string> monitor(Branch& b, const VectorXd& y, const VectorXd& t, double h, const VectorXd& xn,
                                     const VectorXd& tn, const Spectrum& sn) {
    // `a` refers to the last point: only a stopping monitor adds a point, and it returns then.
    const Point& prev = b.points.back();
    const Sample a{prev.x, t, &prev.spectrum}, e{xn, tn, &sn};
    double found = -1.0;  // arclength of a special point located in this step
    for (const MonitorPtr& mon : o_.monitors) {
      if (!mon->crossed(a, e)) continue;
      auto g = [&](const VectorXd& yc, const VectorXd& ts) {
        const VectorXd xc = sp_.x(yc);
        const Spectrum sc = mon->needs_spectrum() ? spectrum(xc) : Spectrum{};
        return mon->test(Sample{xc, ts, &sc}, a, e);
      };
      const double ga = mon->test(a, a, e), gb = mon->test(e, a, e);
      // The step's ends, for a fold that may be a corner (only then are they looked at).
      const bool corner = mon->turning() >= 0 && o_.turning_tol > 0.0;
      auto f = locate(y, t, h, ga, gb, g, mon->tolerance(a, e, ga, gb), mon->bracket(), found,
                      corner ? End{y, t} : End{}, corner ? End{sp_.y(xn), tn} : End{}, mon->turning(),
                      mon->needs_tangent());
      if (f && f->t.size() == 0) f->t = null_vector(sp_, f->c.x, t);  // only the located point's
      if (f) {
        found = f->s;
        Point sp = make_point(f->c, f->t);
        sp.spectrum = spectrum(sp.x);
        if (mon->stops()) {
          push(b, f->c, f->t, sp.spectrum);
          b.specials.push_back({mon->kind(), mon->name(), sp, b.points.size() - 1, true});
        } else {
          b.specials.push_back({mon->kind(), mon->name(), sp, b.points.size() - 1, false});
        }
      }
      if (mon->stops()) return mon->stop_reason(e);
    }
    return std::nullopt;
  }

  std::string loop(Branch& b, double h) {
    bool retried = false;  // the step was rejected since the last point
    double turned_h = 0.0, turned = 0.0;  // the last step rejected for its turn since the last point
    while (true) {
      if (static_cast<int>(b.points.size()) >= o_.max_points)
        return "point budget reached (" + std::to_string(o_.max_points) + " points)";
      const VectorXd y = ys_.back(), t = b.points.back().tangent;
      Correction c = at(y, t, h);
      VectorXd tn;
      Spectrum sn;
      int orientation = 0;
      bool jumped = false;
      try {
        if (c.ok) tn = null_vector(sp_, c.x, t, &c.J, &orientation);
        jumped = c.ok && orientation * orientation_ < 0 && 0.5 * h >= o_.hmin && !crosses_branch_point(y, t, h, c.x);
      } catch (const Error& e) {
        return std::string("stopped at a converged point whose tangent or stability failed: ") + e.what();
      }
      const double turn = c.ok ? std::acos(std::clamp(tn.dot(t), -1.0, 1.0)) : 0.0;
      if (c.ok && !jumped && turn > o_.max_turn && !corner(h, turn, turned_h, turned)) {
        turned_h = h, turned = turn;
        h *= o_.turn_steps ? turn_shrink(turn) : 0.5;
        retried = true;
        if (h < o_.hmin) return "tangent turns too fast even at the minimum step (possible branch point or cusp)";
        continue;
      }
      if (!c.ok || jumped) {
        h *= 0.5;
        retried = true;
        if (h < o_.hmin)
          return c.ok ? "tangent turns too fast even at the minimum step (possible branch point or cusp)"
                      : "corrector failed to converge at the minimum step " + fmt(o_.hmin) + " (residual tolerance " +
                            fmt(o_.tol) + ")" + (c.why.empty() ? "" : ": " + c.why);
        continue;
      }
      turned_h = 0.0;
      const VectorXd xn = sp_.x(c.x);
      if (const std::string bad = sp_.p.invalid(xn); !bad.empty()) return bad;
      try {
        sn = spectrum(xn);
      } catch (const Error& e) {
        return std::string("stopped at a converged point whose tangent or stability failed: ") + e.what();
      }
      try {
        if (auto stop = monitor(b, y, t, h, xn, tn, sn)) return *stop;
      } catch (const Error& e) {
        return std::string("stopped while locating a special point: ") + e.what();
      }
      push(b, c, tn, std::move(sn));
      if (orientation != 0) orientation_ = orientation;
      quasi_prev_ = std::move(quasi_);  // the Jacobians of the tangents at the last two points
      quasi_ = std::move(c.J);
      quasi_gap_ = (c.x - y).norm();
      curv_ = (tn - t) / quasi_gap_;  // the tangent's turn per unit arclength
      rescale(b, xn);
      if (o_.detect_loop && b.points.size() > 8 && (c.x - ys_.front()).norm() < 0.5 * h &&
          far_ > 4.0 * o_.hmin)
        return "branch closed on itself (returned to the start point)";
      far_ = std::max(far_, (c.x - ys_.front()).norm());
      // Quasi-Newton converges superlinearly, not quadratically: two more iterates for the same step.
      const int slack = o_.reuse_jacobian ? 2 : 0;
      // With turn_steps, not right after a rejection: on the near side of a kink the step that
      // reached it would be tried again, and rejected again.
      const bool hold = o_.turn_steps && retried;
      retried = false;
      if (c.iterations <= 3 + slack && !hold) h = std::min(growth(turn) * h, o_.hmax);
      else if (c.iterations >= 7 + slack) h *= 0.7;
    }
  }

  // With Options::corner_steps, whether a step of length h that turned `turn` > max_turn crosses
  // a corner of the branch: the step that was rejected before it, at least twice as long, turned
  // as far (`prev_h`, `prev`; 0: none). Across a corner every step lands on the far arm with its
  // tangent, so halving does not reduce the turn; a curvature's turn falls with the step.
  bool corner(double h, double turn, double prev_h, double prev) const {
    return o_.corner_steps && prev_h >= 2.0 * h * (1.0 - 1e-12) && turn >= 0.9 * prev;
  }

  // Step factor after a step rejected for turning `turn` > max_turn: a turn grows like the step
  // or, next to a kink, like its square root, so by the square of the excess.
  double turn_shrink(double turn) const {
    const double excess = o_.max_turn / turn;
    return std::clamp(0.8 * excess * excess, 0.25, 0.5);
  }

  // Step growth after a point whose corrector converged fast, given its tangent's turn.
  double growth(double turn) const {
    if (!o_.turn_steps) return 1.5;
    return turn > 0.0 ? std::clamp(0.5 * o_.max_turn / turn, 1.5, 3.0) : 3.0;
  }

  // Switches to the problem's new scales: stored points and tangents move to the new coordinates.
  void rescale(Branch& b, const VectorXd& x) {
    VectorXd next;
    if (!sp_.p.rescale(x, sp_.s, next) || next.size() != sp_.s.size() || !finite(next) || next.minCoeff() <= 0.0)
      return;
    const VectorXd ratio = sp_.s.cwiseQuotient(next);
    quasi_.resize(0, 0), quasi_prev_.resize(0, 0), curv_.resize(0);  // the problem may have rescaled its equations too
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
  MatrixXd quasi_, quasi_prev_;  // scaled Jacobians at the last two points (Options::reuse_jacobian)
  double quasi_gap_ = 0.0;        // their distance
  VectorXd curv_;                 // curvature of the branch at the last point (curved_predictor)
  int orientation_ = 0;           // sign of det [J; t^T] at the last point (0: unknown)
  double far_ = 0.0;
};

// The backward half reversed in front of the forward half; the start point kept once.
Branch merge(Branch fwd, Branch bwd) {
  Branch m;
  const std::size_t nb = bwd.points.size();
  for (std::size_t i = nb; i-- > 1;) {
    m.points.push_back(std::move(bwd.points[i]));
    m.points.back().tangent *= -1.0;
  }
  m.start = m.points.size();
  for (auto& p : fwd.points) m.points.push_back(std::move(p));
  for (auto& s : bwd.specials) {
    // Between backward points i and i + 1 is between merged points nb - 2 - i and nb - 1 - i.
    if (s.on_point) s.after = nb - 1 - s.after;
    else s.after = nb >= 2 + s.after ? nb - 2 - s.after : 0;
    s.point.tangent *= -1.0;
    m.specials.push_back(std::move(s));
  }
  for (auto& s : fwd.specials) {
    s.after += m.start;
    m.specials.push_back(std::move(s));
  }
  std::stable_sort(m.specials.begin(), m.specials.end(), [](const Special& a, const Special& b) { return a.after < b.after; });
  m.stop_reason = std::move(fwd.stop_reason);
  m.start_stop_reason = std::move(bwd.stop_reason);
  m.newton_total = fwd.newton_total + bwd.newton_total;
  m.residual_evals = fwd.residual_evals + bwd.residual_evals;
  return m;
}

}  // namespace

Layout Problem::layout() const {
  Layout l;
  for (int i = 0; i < dim(); ++i) l.add(std::string("x").append(std::to_string(i)), "");
  return l;
}

double Problem::parameter(const std::string& name) const {
  throw Error("the problem has no parameter '" + name + "' to vary");
}

void Problem::set_parameter(const std::string& name, double) {
  throw Error("the problem has no parameter '" + name + "' to vary");
}

std::vector<Column> Problem::columns() const {
  std::vector<Column> c;
  const Layout l = layout();
  for (int i = 0; i < l.size(); ++i) c.push_back({l[i].name, l[i].unit});
  return c;
}

void Problem::record(const VectorXd& x, std::vector<double>& row) const { row.assign(x.data(), x.data() + x.size()); }

Options Options::steps(double h0, double hmax, double tol, int max_points) {
  Options o;
  o.h0 = h0;
  o.hmax = hmax;
  o.tol = tol;
  o.max_points = max_points;
  return o;
}

void Options::check() const {
  auto bad = [](const std::string& what, double v, const std::string& rule) {
    throw Error("continuation option " + what + " = " + fmt(v) + " " + rule);
  };
  if (!(h0 > 0.0)) bad("h0", h0, "must be > 0");
  if (!(hmin > 0.0 && hmin <= h0)) bad("hmin", hmin, "must be in (0, h0 = " + fmt(h0) + "]");
  if (!(hmax >= h0)) bad("hmax", hmax, "must be >= h0 = " + fmt(h0));
  if (!(tol > 0.0)) bad("tol", tol, "must be > 0");
  if (max_points < 2 || max_points > kMaxPoints) bad("max_points", max_points, "must be in [2, " + std::to_string(kMaxPoints) + "]");
  if (max_newton < 1) bad("max_newton", max_newton, "must be >= 1");
  if (newton_stall < 0) bad("newton_stall", newton_stall, "must be >= 0");
  if (!(max_correction > 0.0)) bad("max_correction", max_correction, "must be > 0");
  if (!(turning_tol >= 0.0)) bad("turning_tol", turning_tol, "must be >= 0");
}

namespace {
void require_curve(const Problem& p) {
  if (p.equations() != p.dim() - 1)
    throw Error("continuation: a problem of " + std::to_string(p.dim()) + " unknowns needs " +
                std::to_string(p.dim() - 1) + " equations to define a curve; it has " + std::to_string(p.equations()));
}
}  // namespace

Correction correct(const Problem& p, const VectorXd& x0, int fixed, const Options& o) {
  o.check();
  require_curve(p);
  int evals = 0;
  const Scaled sp{p, p.scale(), &evals};
  VectorXd a = VectorXd::Zero(p.dim());
  a(fixed) = 1.0;
  const VectorXd y0 = sp.y(x0);
  Correction c = newton(sp, y0, a, y0, o);
  if (c.ok) c.x = sp.x(c.x);
  return c;
}

Branch trace(const Problem& p, const VectorXd& x0, const VectorXd& direction, const Options& o, int fixed) {
  o.check();
  require_curve(p);
  Tracer tr(p, o);
  return tr.run(x0, direction, fixed);
}

Branch trace_both_ways(const Problem& p, const VectorXd& x0, const VectorXd& direction, const Options& o, int fixed) {
  Branch fwd = trace(p, x0, direction, o, fixed);
  if (fwd.points.empty()) return fwd;
  // From the converged start, not the guess: Newton there takes one iterate (shooting: one
  // monodromy, not the start's half dozen).
  const VectorXd start = fwd.points.front().x;
  return merge(std::move(fwd), trace(p, start, -direction, o, fixed));
}

}  // namespace dfcont::core
