// Cost of one describing-function evaluation: closed form versus the numeric path.
#include <benchmark/benchmark.h>

#include "dfcont/elements/catalog.hpp"
#include "dfcont/elements/numeric_df.hpp"

using namespace dfcont::elements;

static void BM_DeadbandClosed(benchmark::State& st) {
  auto e = make_element("deadband", "db", {{"K", "1e6"}, {"delta", "0.03"}});
  double A = 0.031;
  for (auto _ : st) {
    benchmark::DoNotOptimize(e->sidf(A, 10.0));
    A += 1e-9;
  }
}
BENCHMARK(BM_DeadbandClosed);

static void BM_DeadbandNumeric(benchmark::State& st) {
  auto e = make_element("deadband", "db", {{"K", "1e6"}, {"delta", "0.03"}});
  for (auto _ : st) benchmark::DoNotOptimize(numeric_sidf(*e, 0.05, 10.0));
}
BENCHMARK(BM_DeadbandNumeric);

static void BM_JenkinsClosed(benchmark::State& st) {
  auto e = make_element("jenkins", "yaw", {{"K", "105630"}, {"psi0", "0.00436"}});
  for (auto _ : st) benchmark::DoNotOptimize(e->sidf(0.01, 10.0));
}
BENCHMARK(BM_JenkinsClosed);
