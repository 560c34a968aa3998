#pragma once
// Generic pseudo-arclength continuation of F(x) = 0, F: R^m -> R^(m-1).
// It knows nothing of rail vehicles: problems (limit cycle, forced response,
// random response, harmonic balance) are adapters implementing Problem.
#include <Eigen/Dense>
#include <functional>
#include <string>
#include <vector>

namespace dfcont::continuation {

using Eigen::MatrixXd;
using Eigen::VectorXd;

class Problem {
 public:
  virtual ~Problem() = default;
  virtual int dim() const = 0;  // m, the number of unknowns (one more than equations)
  virtual void residual(const VectorXd& x, VectorXd& F) const = 0;
  // Analytic Jacobian (m-1 x m); return false to use finite differences.
  virtual bool jacobian(const VectorXd& /*x*/, MatrixXd& /*J*/) const { return false; }
  // Typical magnitude of each unknown: the core works in x / scale.
  virtual VectorXd scale() const { return VectorXd::Ones(dim()); }
  // Optional: new typical magnitudes at a converged point, for branches whose unknowns grow by
  // orders of magnitude (forced response through a resonance). Return true to switch to `next`.
  virtual bool rescale(const VectorXd& /*x*/, const VectorXd& /*current*/, VectorXd& /*next*/) const { return false; }
  // Optional validity check of a converged point (e.g. amplitudes positive); empty = valid.
  virtual std::string invalid(const VectorXd& /*x*/) const { return {}; }
};

struct Bound {
  int index;
  double lo, hi;
  std::string name;  // for the stop reason
};

// A scalar function whose zero crossings are located and reported.
struct Event {
  std::string name;
  std::function<double(const VectorXd&)> g;
  bool stop = false;
};

struct Options {
  double h0 = 0.02, hmin = 1e-6, hmax = 0.2;  // arclength steps, in scaled unknowns
  double tol = 1e-10;                         // residual (max norm) to accept a point
  double step_tol = 1e-10;                    // Newton update (max norm, scaled)
  int max_newton = 12;
  int max_points = 500;
  double max_turn = 0.35;  // largest angle between successive tangents (rad)
  int fold_index = -1;     // folds: sign changes of this tangent component
  std::vector<Bound> bounds;
  std::vector<Event> events;
  bool detect_loop = true;
};

struct Point {
  VectorXd x, tangent;
  double residual = 0.0;
  int newton = 0;
};

// Result of one Newton correction (scaled coordinates inside the core).
struct Correction {
  bool ok = false;
  VectorXd x;
  double residual = 0.0;
  int iterations = 0;
  MatrixXd J;  // the last analytic Jacobian Newton formed (within its final step of x; scaled)
};

struct Special {
  std::string kind;  // "fold", "event:<name>", "bound"
  Point point;
  std::size_t after = 0;  // index of the branch point it follows
};

struct Branch {
  std::vector<Point> points;
  std::vector<Special> specials;
  std::string stop_reason;
  int newton_total = 0;
  int residual_evals = 0;
};

// Newton correction of x0 with the component `fixed` held (a start point from a rough guess);
// Correction::x is in unscaled unknowns.
Correction correct(const Problem& p, const VectorXd& x0, int fixed, const Options& o);

// Corrects x0 (keeping the component `fixed` at its value) and traces from it in the
// direction whose tangent has a positive projection on `direction` (zero: free).
Branch trace(const Problem& p, const VectorXd& x0, const VectorXd& direction, const Options& o, int fixed);

}  // namespace dfcont::continuation
