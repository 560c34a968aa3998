#pragma once
// Generic pseudo-arclength continuation of F(x) = 0, F: R^m -> R^(m-1).
// It knows nothing of rail vehicles: problems (limit cycle, forced response, random response,
// fold curves) are adapters implementing Problem; detections are monitors; stability is an
// interface evaluated at every point.
#include <Eigen/Dense>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "dfcont/core/monitors.hpp"
#include "dfcont/core/parameters.hpp"
#include "dfcont/core/stability.hpp"

namespace dfcont::core {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// A column of a branch table: what a problem records at each point.
struct Column {
  std::string name, unit;
};

class Problem {
 public:
  virtual ~Problem() = default;
  virtual int dim() const = 0;  // m, the number of unknowns
  // Number of equations: m - 1 for a curve (what the tracer follows); fewer for a manifold
  // (a fold surface in several parameters, which only the optimiser walks).
  virtual int equations() const { return dim() - 1; }
  virtual void residual(const VectorXd& x, VectorXd& F) const = 0;
  // Analytic Jacobian (equations() x m); return false to use finite differences.
  virtual bool jacobian(const VectorXd& /*x*/, MatrixXd& /*J*/) const { return false; }
  // Typical magnitude of each unknown: the core works in x / scale.
  virtual VectorXd scale() const { return VectorXd::Ones(dim()); }
  // Optional: new typical magnitudes at a converged point, for branches whose unknowns grow by
  // orders of magnitude (forced response through a resonance). Return true to switch to `next`.
  virtual bool rescale(const VectorXd& /*x*/, const VectorXd& /*current*/, VectorXd& /*next*/) const { return false; }
  // Optional validity check of a converged point (e.g. amplitudes positive); empty = valid.
  virtual std::string invalid(const VectorXd& /*x*/) const { return {}; }
  // Name and unit of each unknown (default x0, x1, ...).
  virtual Layout layout() const;
  // Parameters held fixed by the problem that a wrapper may move (fold curves in a second
  // parameter). Defaults: none.
  virtual std::vector<std::string> parameters() const { return {}; }
  virtual double parameter(const std::string& name) const;
  virtual void set_parameter(const std::string& name, double value);
  // What a branch table records at a point (default: the unknowns as laid out).
  virtual std::vector<Column> columns() const;
  virtual void record(const VectorXd& x, std::vector<double>& row) const;
};

// An interval an unknown must stay in (Ipopt's bounds; monitors for the tracer).
struct Bound {
  int index;
  double lo, hi;
  std::string name;  // for the stop reason
};

// Step control and the detections run at every step. The core guards its own inputs: h0 > 0,
// hmin <= h0 <= hmax, tol > 0, 2 <= max_points <= kMaxPoints (an error names the option).
struct Options {
  static constexpr int kMaxPoints = 1000000;
  double h0 = 0.02, hmin = 1e-6, hmax = 0.2;  // arclength steps, in scaled unknowns
  double tol = 1e-10;                         // residual (max norm) to accept a point
  double step_tol = 1e-10;                    // Newton update (max norm, scaled)
  int max_newton = 12;
  // Folds at corners of the branch (a contact reached at the fold: the test jumps there): with
  // this > 0, a fold whose test stalls the secant is located by meeting the arms' tangent lines
  // and taken as found once its parameter is pinned to this fraction (of its scaled value, at
  // least 1). 0: bisection, to the test's own tolerance. Worth setting near the corrector's
  // accuracy where iterates are costly.
  double turning_tol = 0.0;
  // Largest Newton step (max norm, scaled unknowns) before the corrector gives up as diverged.
  double max_correction = std::numeric_limits<double>::infinity();
  // Newton gives up once its residual has not fallen below its best for this many iterates in a
  // row (0: never), on a step, not at the start point. Where a branch has a kink (a DF gain at a
  // contact) Newton can cycle instead of converging; the step is then rejected after a few
  // iterates instead of max_newton.
  int newton_stall = 0;
  // Each Newton step is shortened by halving until it decreases the residual (with the
  // arclength condition): for set-valued laws by the sign law, where undamped Newton cycles.
  bool line_search = false;
  int max_points = 500;
  double max_turn = 0.35;  // largest angle between successive tangents (rad)
  // Steps sized by the tangent's turn: after a point whose turn was well below max_turn the step
  // grows by up to 3 (not 1.5) and not right after a rejection, and a step rejected for turning
  // too far shrinks by the square of the excess (to a quarter at most; at least by half). Off:
  // the fixed factors.
  bool turn_steps = false;
  // A step rejected for its turn is taken, as a corner's crossing, when half of it (or less)
  // turns as far: at a corner (an orbit reaching a contact) halving never resolves the turn, and
  // the fold or stability monitors then locate what lies at the corner. Off: always halved.
  bool corner_steps = false;
  std::vector<MonitorPtr> monitors;  // run in this order at every step
  const Stability* stability = nullptr;  // evaluated at every point when set
  bool detect_loop = true;
  // Quasi-Newton corrector: it starts from the last point's Jacobian and updates it (Broyden),
  // for problems whose Jacobian costs many residuals (shooting). Off: a Jacobian per iterate.
  bool reuse_jacobian = false;
  // Second-order predictor: the tangent step bent by the curvature the last two tangents show.
  // Off: the tangent alone (the points of a branch then do not depend on its history).
  bool curved_predictor = false;
  // Called after each accepted point with the problem's unknowns and the branch's point count
  // (progress reports); empty: nothing.
  std::function<void(const VectorXd& x, std::size_t points)> on_point;
  void check() const;
  // The step settings an analysis chooses; everything else at its default.
  static Options steps(double h0, double hmax, double tol, int max_points);
};

struct Point {
  VectorXd x, tangent;
  double residual = 0.0;
  int newton = 0;
  Spectrum spectrum;  // empty kind when the trace has no stability interface
};

// Result of one Newton correction (scaled coordinates inside the core).
struct Correction {
  bool ok = false;
  VectorXd x;
  double residual = 0.0;
  int iterations = 0;
  MatrixXd J;  // the last analytic Jacobian Newton formed (within its final step of x; scaled)
  std::string why;  // a failed evaluation's message (an integration that failed, a table left)
};

struct Special {
  SpecialKind kind = SpecialKind::fold;
  std::string name;       // the monitor's name
  Point point;
  std::size_t after = 0;  // index of the branch point it follows, or (on_point) that it is
  bool on_point = false;  // the located point ended the branch and is its point `after`
};

struct Branch {
  std::vector<Point> points;
  std::vector<Special> specials;
  std::string stop_reason;        // why the end of the branch was reached
  std::string start_stop_reason;  // trace_both_ways: why its first point's end was reached
  std::size_t start = 0;          // index of the start point (trace_both_ways: not 0)
  int newton_total = 0;
  int residual_evals = 0;
};

// Newton correction of x0 with the component `fixed` held (a start point from a rough guess);
// Correction::x is in unscaled unknowns (empty when Newton failed).
Correction correct(const Problem& p, const VectorXd& x0, int fixed, const Options& o);

// Corrects x0 (keeping the component `fixed` at its value) and traces from it in the
// direction whose tangent has a positive projection on `direction` (zero: free).
Branch trace(const Problem& p, const VectorXd& x0, const VectorXd& direction, const Options& o, int fixed);

// Both ways from x0, merged into one branch ordered along `direction`: the far end of the
// opposite direction first, the start point once (Branch::start), then the far end of `direction`.
Branch trace_both_ways(const Problem& p, const VectorXd& x0, const VectorXd& direction, const Options& o, int fixed);

}  // namespace dfcont::core
