#pragma once
// The flow map of a hybrid system over a time interval, y(t0 + tau; t0, y0, p), with its
// derivatives: the state-transition matrix Phi = dy/dy0 and dy/dp. Two ways, chosen per use:
//  - sensitivities: CVODES forward sensitivities with a saltation jump at every event (one
//    integration, exact to the integration tolerance as long as no event grazes);
//  - differences: central differences of whole integrations along each direction (2N + 2 runs),
//    which needs no derivative of any element law.
// Each run starts from modes derived from the state alone, so every call sees the same map.
#include <Eigen/Dense>
#include <vector>

#include "dfcont/simulation/integrator.hpp"

namespace dfcont::simulation {

enum class Derivatives { none, sensitivities, differences };
const char* derivatives_name(Derivatives d);

struct FlowOptions {
  IntegratorOptions integrator;
  Derivatives derivatives = Derivatives::sensitivities;
  bool parameter = true;      // also dy/dp of the continued parameter
  double difference_step = 1e-6;  // relative, for Derivatives::differences
  // Typical size of each state (difference steps are relative to it; empty: the state's size).
  std::vector<double> difference_scale;
  // > 1: also the states at that many equal steps of the interval, both ends included
  // (Flow::samples); the integration stops at each, which costs little beside sensitivities.
  int samples = 0;
};

struct Flow {
  std::vector<double> y;     // y(t0 + tau)
  Eigen::MatrixXd Phi;       // dy/dy0 (empty with Derivatives::none)
  Eigen::VectorXd dp;        // dy/dp (empty unless asked)
  Eigen::VectorXd f_start, f_end;  // the vector field at both ends (modes as integrated)
  long events = 0, steps = 0;
  long grazing = 0;  // events without a derivative (see Integrator::grazing_events)
  std::vector<std::vector<double>> samples;  // FlowOptions::samples
};

Flow flow(HybridSystem& sys, double t0, const std::vector<double>& y0, double tau, const FlowOptions& o);

// States on [t0, t0 + tau] at `samples` equal steps (both ends included), no derivatives.
std::vector<std::vector<double>> sample_flow(HybridSystem& sys, double t0, const std::vector<double>& y0, double tau,
                                             int samples, const IntegratorOptions& io);

}  // namespace dfcont::simulation
