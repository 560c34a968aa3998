#pragma once
// CVODE (BDF or Adams, dense linear solver) over a HybridOde: integrates to output times,
// stops at every switching root, lets the ODE choose its new modes and reinitialises.
#include <memory>
#include <string>
#include <vector>

#include "dfcont/simulation/hybrid_ode.hpp"

namespace dfcont::simulation {

struct IntegratorOptions {
  double rtol = 1e-9, atol = 1e-12;
  bool adams = false;
  long max_steps = 200000;  // per output interval
};

class Integrator {
 public:
  Integrator(HybridOde& ode, double t0, std::vector<double> y0, const IntegratorOptions& o = {});
  ~Integrator();
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;
  // Advances to t_out through any number of switching events; throws dfcont::Error if CVODE fails.
  // With stop_exactly, CVODE does not step past t_out (a known kink of an input path there).
  void advance(double t_out, bool stop_exactly = false);
  double t() const { return t_; }
  const std::vector<double>& y() const { return y_; }
  long events() const { return events_; }
  long steps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  HybridOde& ode_;
  double t_;
  std::vector<double> y_;
  long events_ = 0;
};

}  // namespace dfcont::simulation
