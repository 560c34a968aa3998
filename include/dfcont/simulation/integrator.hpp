#pragma once
// CVODES (BDF or Adams, dense linear solver) over a hybrid system: integrates to output times,
// stops at every switching root, lets the system choose its new modes and reinitialises.
// Optionally carries forward sensitivities S = dy/dy0 (and dy/dp for the continued parameter):
// S' = J S (+ df/dp), J by central differences of the vector field, error-controlled by CVODES,
// and at every event S jumps by the saltation matrix, so S is the derivative of the hybrid flow.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "dfcont/simulation/hybrid_ode.hpp"

namespace dfcont::simulation {

struct IntegratorOptions {
  double rtol = 1e-9, atol = 1e-12;
  bool adams = false;
  long max_steps = 200000;  // per output interval
  bool modes_from_state = false;  // forget the system's modes from an earlier run (shooting)
  // Sensitivities in CVODES's local error test (else they ride on the state's steps).
  bool sensitivity_error_control = false;
  // BDF lowers its order where a lightly damped stiff mode (a contact spring) would make it
  // unstable: the sensitivities, started at the identity, excite such modes that the smooth
  // state does not, and without error control nothing else would see them grow.
  bool stability_limit_detection = false;
};

// Forward sensitivities carried by an Integrator.
struct Sensitivity {
  Eigen::MatrixXd S0;          // initial dy/d(columns): N x k
  bool parameter_column = false;  // the last column is d/dp (forced by df/dp, saltation adds dg/dp)
};

class Integrator {
 public:
  Integrator(HybridSystem& ode, double t0, std::vector<double> y0, const IntegratorOptions& o = {},
             const Sensitivity* sens = nullptr);
  ~Integrator();
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;
  // Advances to t_out through any number of switching events; throws dfcont::Error if CVODE fails.
  // With stop_exactly, CVODE does not step past t_out (a known kink of an input path there).
  void advance(double t_out, bool stop_exactly = false);
  // CVODES does not step past t (set before integrating towards it).
  void stop_at(double t);
  // Starts the method afresh at t() (order 1, history dropped): after a stop where the vector
  // field itself jumps (an input rate Bd u' of a sampled path), the old history would fight it.
  void restart();
  double t() const { return t_; }
  const std::vector<double>& y() const { return y_; }
  long events() const { return events_; }
  // Events whose switching function had (almost) zero rate: the flow has no derivative there and
  // the sensitivities went through them unjumped.
  long grazing_events() const { return grazing_; }
  long steps() const;
  // The sensitivities at t() (N x k); empty without them.
  const Eigen::MatrixXd& sensitivities() {
    if (sens_stale_) read_sensitivities();
    return S_;
  }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  HybridSystem& ode_;
  double t_;
  std::vector<double> y_;
  long events_ = 0, grazing_ = 0;
  Eigen::MatrixXd S_;
  bool sens_stale_ = false;  // S_ is older than t(): read on demand (an interpolation per column)
  bool sens_param_ = false;
  double stop_ = 0.0;
  bool has_stop_ = false;  // re-applied after every reinitialisation
  struct Saltation;
  void read_sensitivities();
  Saltation before_event(const std::vector<int>& found, const std::vector<double>& y_before);
  void after_event(const Saltation& sa);
};

}  // namespace dfcont::simulation
