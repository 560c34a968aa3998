#include "dfcont/analysis/simulate.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>

#include "dfcont/error.hpp"
#include "dfcont/simulation/hybrid_ode.hpp"
#include "dfcont/simulation/integrator.hpp"

namespace dfcont::analysis {

namespace {
std::string option_name(const std::string& key, bool cli) {
  if (cli) return "--" + key;
  std::string k = key;
  std::replace(k.begin(), k.end(), '-', '_');
  return k;
}
}  // namespace

void SimulateOptions::check(const model::Model& m) const {
  auto name = [this](const std::string& k) { return option_name(k, cli); };
  if (!(t_end > 0.0) || !std::isfinite(t_end)) throw Error(name("t-end") + " = " + fmt(t_end) + " must be > 0");
  if (samples < 2 || samples > 10000000)
    throw Error(name("samples") + " = " + std::to_string(samples) + " must be in [2, 10000000]");
  if ((frequency != 0.0) != (amplitude != 0.0)) throw Error(name("frequency") + " and " + name("amplitude") + " go together");
  const auto n = static_cast<std::size_t>(m.n());
  // The history is held, written as CSV and drawn: about 25 bytes of text per value.
  const double values = (samples + 1.0) * (2.0 * static_cast<double>(n) + 1.0);
  if (values > kMaxValues && !force_large)
    throw Error(name("samples") + " = " + std::to_string(samples) + " asks for about " + fmt(values) +
                " output values (" + fmt(std::round(values * 25e-6)) + " MB of CSV), above the limit of " +
                fmt(kMaxValues) + "; give " + (cli ? "--force-large" : "force_large=True") + " to run it anyway");
  if (!y0.empty() && y0.size() != n && y0.size() != 2 * n)
    throw Error(name("y0") + " has " + std::to_string(y0.size()) + " values; model '" + m.name() + "' needs " +
                std::to_string(n) + " positions (or " + std::to_string(2 * n) + " with velocities)");
}

TimeHistory simulate_case(const Case& c, const SimulateOptions& o) {
  const model::Model& m = c.model;
  o.check(m);
  const int n = m.n();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n), v = Eigen::VectorXd::Zero(n);
  if (!o.y0.empty()) {
    for (int i = 0; i < n; ++i) q(i) = o.y0[static_cast<std::size_t>(i)];
    if (static_cast<int>(o.y0.size()) == 2 * n)
      for (int i = 0; i < n; ++i) v(i) = o.y0[static_cast<std::size_t>(n + i)];
  } else if (c.hunting && !c.hunting->A_start.empty()) {
    q(c.hunting->ref_dof) = c.hunting->A_start.front();
  }
  simulation::HybridOde ode(m, c.sim.ode);
  if (o.frequency != 0.0)
    ode.set_input({o.frequency, o.amplitude, c.forced ? c.forced->shape : std::vector<double>{}, nullptr});
  simulation::Integrator in(ode, 0.0, ode.initial_state(q, v), c.sim.integrator);
  TimeHistory h;
  h.y.resize(o.samples + 1, 2 * n);
  const int every = std::max(1, o.samples / 10);
  for (int k = 0; k <= o.samples; ++k) {
    if (k > 0) in.advance(o.t_end * k / o.samples);
    h.t.push_back(in.t());
    for (int i = 0; i < 2 * n; ++i) h.y(k, i) = in.y()[static_cast<std::size_t>(i)];
    if (!o.quiet && k > 0 && k % every == 0)
      std::cerr << "simulate: t = " << in.t() << " of " << o.t_end << " (" << in.events() << " switching events)\n";
  }
  h.events = in.events();
  h.steps = in.steps();
  return h;
}

}  // namespace dfcont::analysis
