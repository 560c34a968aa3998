#pragma once
// Monitors: the detections the tracer runs at every step (folds, bounds, events, changes of
// stability). Each gives a scalar test along the step; a sign change is located by the same
// secant method on the arclength, whatever the monitor.
#include <Eigen/Dense>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dfcont/core/stability.hpp"

namespace dfcont::core {

enum class SpecialKind { fold, bound, event, stability_change, jump_up, jump_down, cusp };
const char* kind_name(SpecialKind k);

// A point seen by a monitor: unknowns (unscaled), tangent (in the core's scaled unknowns) and,
// when the trace has a stability interface, the spectrum.
struct Sample {
  const Eigen::VectorXd& x;
  const Eigen::VectorXd& tangent;
  const Spectrum* spectrum = nullptr;
};

class Monitor {
 public:
  virtual ~Monitor() = default;
  virtual SpecialKind kind() const = 0;
  virtual std::string name() const = 0;
  // Scalar whose zero is the special point, for samples on the step from a to b.
  virtual double test(const Sample& s, const Sample& a, const Sample& b) const = 0;
  // Whether the step from a to b passes a special point (default: the test changes sign).
  virtual bool crossed(const Sample& a, const Sample& b) const;
  virtual bool needs_spectrum() const { return false; }
  // Whether the test reads the sample's tangent: without, location iterates skip forming it (a
  // Jacobian: for shooting a monodromy).
  virtual bool needs_tangent() const { return true; }
  // Location stops when |test| falls below this (given the step's ends and their tests) or the
  // arclength bracket below `bracket` times the step.
  virtual double tolerance(const Sample& /*a*/, const Sample& /*b*/, double /*ga*/, double /*gb*/) const { return 1e-12; }
  virtual double bracket() const { return 1e-12; }
  // The unknown whose turning point the special point is (a fold's), or -1: location then also
  // stops when the bracket pins that unknown's value (a corner, where the test jumps).
  virtual int turning() const { return -1; }
  // A located special point that ends the branch; it is then also the branch's last point.
  virtual bool stops() const { return false; }
  // Why the branch stopped, given the step's end b.
  virtual std::string stop_reason(const Sample& b) const;
};
using MonitorPtr = std::shared_ptr<const Monitor>;

// Sign change of one tangent component: a fold in that unknown (named for messages).
MonitorPtr fold_monitor(int index, std::string name);
// Leaving [lo, hi] in one unknown: the edge is located, becomes the last point, and the branch stops.
MonitorPtr bound_monitor(int index, double lo, double hi, std::string name);
// Zero of a user function of the unknowns; optionally stops the branch. Located to 1e-12, or
// with `relative` > 0 to that fraction of the function's values at the step's ends and of the
// step (a function of a sampled orbit is not smooth enough for a finer secant).
MonitorPtr event_monitor(std::string name, std::function<double(const Eigen::VectorXd&)> g, bool stop = false,
                         double relative = 0.0);
// Change of the unstable count of the trace's stability interface.
MonitorPtr stability_monitor();

}  // namespace dfcont::core
