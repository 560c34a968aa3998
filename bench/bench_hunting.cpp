// Hunting locus of wheelset_deadband: time per locus and per converged point, residual
// evaluations and Newton iterations per point (counters), and the seed's eigenvalue method
// at fixed amplitude for comparison of cost per point.
#include <benchmark/benchmark.h>

#include "dfcont/analysis/hunting.hpp"
#include "dfcont/models/builtin_models.hpp"

using namespace dfcont;

namespace {
analysis::HuntingCase load() {
  auto hc = analysis::load_hunting_case(std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini");
  hc.options.quiet = true;
  return hc;
}
}  // namespace

static void BM_HuntingLocusContinuation(benchmark::State& st) {
  auto s = load();
  std::size_t points = 0;
  int evals = 0, newton = 0;
  for (auto _ : st) {
    const auto r = analysis::trace_hunting(s.model, s.options);
    points = r.points().size();
    evals = newton = 0;
    for (const auto& b : r.branches) evals += b.residual_evals, newton += b.newton;
    benchmark::DoNotOptimize(r.number("nonlinear_critical_speed"));
  }
  st.counters["points"] = static_cast<double>(points);
  st.counters["us_per_point"] = benchmark::Counter(static_cast<double>(points) * st.iterations() * 1e-6,
                                                   benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.counters["residuals_per_point"] = static_cast<double>(evals) / static_cast<double>(points);
  st.counters["newton_per_point"] = static_cast<double>(newton) / static_cast<double>(points);
}
BENCHMARK(BM_HuntingLocusContinuation)->Unit(benchmark::kMillisecond);

static void BM_EigenMethodOnePoint(benchmark::State& st) {
  auto s = load();
  problems::LimitCycle lc(s.model, 0);
  const auto h = model::linear_hopf(s.model, 20, 400);
  double w = h.w;
  Eigen::EigenSolver<Eigen::MatrixXd> es(model::state_matrix(s.model.at(h.p), 0.0, model::linear_gains(s.model)));
  int best = 0;
  for (int i = 0; i < es.eigenvalues().size(); ++i)
    if (es.eigenvalues()(i).real() > es.eigenvalues()(best).real() && es.eigenvalues()(i).imag() > 0) best = i;
  const model::VectorXcd X = es.eigenvectors().col(best).head(2);
  for (auto _ : st) benchmark::DoNotOptimize(problems::eigen_method(lc, 0.02, X, w, h.p, 20, 400));
}
BENCHMARK(BM_EigenMethodOnePoint)->Unit(benchmark::kMillisecond);
