#include "dfcont/simulation/flow.hpp"

#include <algorithm>
#include <cmath>

#include "dfcont/error.hpp"

namespace dfcont::simulation {

const char* derivatives_name(Derivatives d) {
  switch (d) {
    case Derivatives::none: return "none";
    case Derivatives::sensitivities: return "CVODES forward sensitivities with saltation matrices at events";
    case Derivatives::differences: return "central differences of the flow map";
  }
  return "?";
}

namespace {

IntegratorOptions fresh(IntegratorOptions io) {
  io.modes_from_state = true;
  return io;
}

Eigen::VectorXd field(HybridSystem& sys, double t, const std::vector<double>& y) {
  Eigen::VectorXd f(sys.size());
  sys.rhs(t, y.data(), f.data());
  return f;
}

// One run; the field at the start is taken with the modes the run starts in.
Flow run(HybridSystem& sys, double t0, const std::vector<double>& y0, double tau, const FlowOptions& o,
         const Sensitivity* sens) {
  Integrator in(sys, t0, y0, fresh(o.integrator), sens);
  Flow f;
  f.f_start = field(sys, t0, y0);
  if (o.samples > 1) {
    in.stop_at(t0 + tau);
    f.samples.push_back(y0);
    for (int k = 1; k < o.samples; ++k) {
      in.advance(k == o.samples - 1 ? t0 + tau : t0 + tau * k / (o.samples - 1));
      f.samples.push_back(in.y());
    }
  } else {
    in.advance(t0 + tau, true);
  }
  f.y = in.y();
  f.f_end = field(sys, t0 + tau, f.y);
  f.events = in.events();
  f.steps = in.steps();
  f.grazing = in.grazing_events();
  if (sens) {
    const int N = sys.size();
    f.Phi = in.sensitivities().leftCols(N);
    if (o.parameter) f.dp = in.sensitivities().col(N);
  }
  return f;
}

std::vector<double> end_state(HybridSystem& sys, double t0, const std::vector<double>& y0, double tau,
                              const FlowOptions& o) {
  Integrator in(sys, t0, y0, fresh(o.integrator));
  in.advance(t0 + tau, true);
  return in.y();
}

// Central differences along each state direction (and the parameter), steps relative to the
// component and floored by the state's size.
void differences(HybridSystem& sys, double t0, const std::vector<double>& y0, double tau, const FlowOptions& o,
                 Flow& f) {
  const int N = sys.size();
  double size = 0.0;
  for (double v : y0) size = std::max(size, std::fabs(v));
  f.Phi.resize(N, N);
  std::vector<double> y = y0;
  for (int j = 0; j < N; ++j) {
    const auto J = static_cast<std::size_t>(j);
    const double typical = J < o.difference_scale.size() ? o.difference_scale[J] : 1e-3 * size + 1e-300;
    const double h = o.difference_step * std::max(std::fabs(y0[J]), typical);
    y[J] = y0[J] + h;
    const auto plus = end_state(sys, t0, y, tau, o);
    y[J] = y0[J] - h;
    const auto minus = end_state(sys, t0, y, tau, o);
    y[J] = y0[J];
    for (int i = 0; i < N; ++i) f.Phi(i, j) = (plus[static_cast<std::size_t>(i)] - minus[static_cast<std::size_t>(i)]) / (2 * h);
  }
  if (!o.parameter) return;
  const double p = sys.continued(), h = o.difference_step * std::max(std::fabs(p), 1e-6);
  sys.set_continued(p + h);
  const auto plus = end_state(sys, t0, y0, tau, o);
  sys.set_continued(p - h);
  const auto minus = end_state(sys, t0, y0, tau, o);
  sys.set_continued(p);
  f.dp.resize(N);
  for (int i = 0; i < N; ++i) f.dp(i) = (plus[static_cast<std::size_t>(i)] - minus[static_cast<std::size_t>(i)]) / (2 * h);
}

}  // namespace

Flow flow(HybridSystem& sys, double t0, const std::vector<double>& y0, double tau, const FlowOptions& o) {
  const int N = sys.size();
  if (static_cast<int>(y0.size()) != N) throw Error("flow: the state has " + std::to_string(y0.size()) +
                                                    " components, the system " + std::to_string(N));
  if (!(tau > 0.0) || !std::isfinite(tau)) throw Error("flow: interval " + fmt(tau) + " must be positive");
  if (o.derivatives != Derivatives::sensitivities) {
    Flow f = run(sys, t0, y0, tau, o, nullptr);
    if (o.derivatives == Derivatives::differences) differences(sys, t0, y0, tau, o, f);
    return f;
  }
  Sensitivity s;
  s.S0 = Eigen::MatrixXd::Zero(N, N + (o.parameter ? 1 : 0));
  s.S0.leftCols(N).setIdentity();
  s.parameter_column = o.parameter;
  return run(sys, t0, y0, tau, o, &s);
}

std::vector<std::vector<double>> sample_flow(HybridSystem& sys, double t0, const std::vector<double>& y0, double tau,
                                             int samples, const IntegratorOptions& io) {
  if (samples < 2) return {y0};
  FlowOptions o;
  o.integrator = io;
  o.derivatives = Derivatives::none;
  o.samples = samples;
  return run(sys, t0, y0, tau, o, nullptr).samples;
}

}  // namespace dfcont::simulation
