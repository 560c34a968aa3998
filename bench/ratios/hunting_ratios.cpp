// One run, three solvers, the same hunting locus (wheelset_deadband): pseudo-arclength
// continuation (the product), the seed's eigenvalue/eigenvector method (section 4.3) and the
// seed's LIMCY pattern search (4-4, 4-6), each over the same amplitude range. Prints time per
// locus and per point, and ratios to continuation measured in this run.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "timing.hpp"
#include "dfcont/analysis/hunting.hpp"
#include "dfcont/baselines/limcy.hpp"

using namespace dfcont;
using dfcont::bench::best_ms;

namespace {


struct Row {
  std::string method;
  int points = 0, failed = 0;
  double ms = 0.0, min_p = 0.0;
};

// LIMCY over an amplitude grid, each search started from the previous solution.
struct Start {
  double p, w, A, B;  // speed, frequency, amplitudes of y_w and psi_w
};
Start start_of(const core::BranchRecord& r, const core::Row& row) {
  auto v = [&](const char* c) { return row.values[static_cast<std::size_t>(r.column(c))]; };
  return {v("V"), v("omega"), v("amplitude"), v("amp_psi_w")};
}

// The increasing-amplitude half of a locus traced both ways from its start.
std::vector<const core::Row*> upper_half(const core::BranchRecord& r) {
  std::vector<const core::Row*> out;
  const auto pts = r.points();
  const double A0 = r.value(r.branches[0].start_row, "amplitude");
  for (const core::Row* p : pts)
    if (p->branch == 0 && p->values[static_cast<std::size_t>(r.column("amplitude"))] >= A0) out.push_back(p);
  return out;
}

Row limcy_locus(const analysis::HuntingCase& hc, const std::vector<double>& amps, const Start& start) {
  Row r{"LIMCY pattern search (seed 4.2.1)"};
  double p = start.p, w = start.w, B = start.B / start.A;
  r.min_p = 1e300;
  for (double A : amps) {
    const auto s = baselines::limcy(hc.model, 0, A, p, w, {A, B * A});
    if (!s.ok) {
      ++r.failed;
      continue;
    }
    ++r.points;
    p = s.p, w = s.w, B = s.amplitudes[1] / A;
    r.min_p = std::min(r.min_p, s.p);
  }
  return r;
}

}  // namespace

int main() {
  auto hc = analysis::load_hunting_case(std::string(DFCONT_SOURCE_DIR) + "/cases/wheelset_deadband.ini");
  hc.options.quiet = true;
  const auto& o = hc.options;

  core::BranchRecord cont;
  Row c{"continuation (dfcont)"};
  c.ms = best_ms(20, [&] { cont = analysis::trace_hunting(hc.model, o); });
  c.points = static_cast<int>(cont.points().size());
  c.min_p = cont.number("nonlinear_critical_speed");

  // The baselines step in amplitude over the increasing-amplitude half of the continued locus.
  std::vector<double> amps;
  const auto up = upper_half(cont);
  for (const core::Row* pt : up) amps.push_back(pt->values[static_cast<std::size_t>(cont.column("amplitude"))]);
  std::sort(amps.begin(), amps.end());
  analysis::HuntingOptions eo = o;
  eo.A_start = {amps.front()};
  eo.A_max = amps.back();
  const int steps = static_cast<int>(amps.size());
  core::BranchRecord eig;
  Row e{"eigenvalue method (seed 4.3)"};
  e.ms = best_ms(3, [&] { eig = analysis::eigen_hunting(hc.model, eo, steps); });
  e.points = static_cast<int>(eig.points().size());
  e.failed = steps - e.points;
  e.min_p = eig.number("nonlinear_critical_speed");

  const Start start = start_of(cont, *up.front());
  Row l;
  const double lms = best_ms(3, [&] { l = limcy_locus(hc, amps, start); });
  l.ms = lms;

  std::printf("hunting locus of wheelset_deadband, %d amplitudes for the baselines\n", steps);
  std::printf("%-36s %7s %7s %10s %10s %9s %14s\n", "method", "points", "failed", "ms/locus", "us/point", "ratio",
              "min speed ft/s");
  const double ref = c.ms / c.points;
  for (const Row* r : {&c, &e, &l})
    std::printf("%-36s %7d %7d %10.3f %10.1f %9.1f %14.6f\n", r->method.c_str(), r->points, r->failed, r->ms,
                1e3 * r->ms / std::max(r->points, 1), (r->ms / std::max(r->points, 1)) / ref, r->min_p);
  // The target's locus: the same case traced with smaller steps until it has >= 200 points.
  analysis::HuntingOptions dense = o;
  core::BranchRecord dr;
  double dms = 0.0;
  for (int k = 0; k < 20 && dr.points().size() < 200; ++k) {
    dense.steps.hmax *= 0.9;
    dms = best_ms(20, [&] { dr = analysis::trace_hunting(hc.model, dense); });
  }
  const std::size_t np = dr.points().size();
  std::printf("dense locus (hmax %.3g): %zu points, %zu folds, %.3f ms (%.1f us/point)\n", dense.steps.hmax, np,
              dr.rows_of(core::SpecialKind::fold).size(), dms, 1e3 * dms / static_cast<double>(np));
  std::printf("ratio = time per converged point relative to continuation (measured in this run);\n"
              "continuation locates the fold, the baselines only bracket it on their amplitude grid.\n"
              "issue-3 target: >= 200 points including folds in <= 2 ms (see the dense locus above).\n");
  return 0;
}
