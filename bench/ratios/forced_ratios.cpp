// One run: forced-response continuation against the seed's iterations (6-5 direct substitution,
// 6-12 approximate Newton) stepped in frequency, on the hardening Duffing case and the
// tabulated-geometry wheelset. Prints where each baseline fails and its cost per converged
// point relative to continuation, measured in this run.
#include <algorithm>
#include <cstdio>
#include <string>

#include "timing.hpp"
#include "dfcont/analysis/forced.hpp"
#include "dfcont/baselines/seed_forced.hpp"

using namespace dfcont;
using dfcont::bench::best_ms;

namespace {


// Frequency intervals where a sweep failed, as "a-b" (rad/s).
std::string failures(const baselines::SeedSweep& s) {
  std::string out;
  for (std::size_t i = 0; i < s.w.size(); ++i) {
    if (s.at[i].ok) continue;
    std::size_t j = i;
    while (j + 1 < s.w.size() && !s.at[j + 1].ok) ++j;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%.3g-%.3g", out.empty() ? "" : ", ", s.w[i], s.w[j]);
    out += buf;
    i = j;
  }
  return out.empty() ? "none" : out;
}

void compare(const std::string& name, double AR) {
  auto fc = analysis::load_forced_case(std::string(DFCONT_SOURCE_DIR) + "/cases/" + name,
                                       {"forced.amplitude=" + std::to_string(AR)});
  fc.options.quiet = true;
  core::BranchRecord r;
  const double cms = best_ms(5, [&] { r = analysis::trace_forced(fc.model, fc.options); });
  const std::size_t np = r.points().size();
  const double per = cms / static_cast<double>(np);
  const std::size_t nf = r.rows_of(core::SpecialKind::fold).size() + r.rows_of(core::SpecialKind::jump_up).size() +
                         r.rows_of(core::SpecialKind::jump_down).size();
  std::printf("\n%s, A_R = %g: continuation %zu points, %zu folds, %.2f ms (%.1f us/point); %s\n", name.c_str(), AR,
              np, nf, cms, 1e3 * per, r.branches.front().stop_reason.c_str());
  problems::ForcedResponse fr(fc.model, model::VectorXcd::Ones(fc.model.ni()), problems::Sweep::frequency, AR);
  std::vector<double> grid;
  const int N = static_cast<int>(np);
  for (int i = 0; i < N; ++i) grid.push_back(fc.options.w_min + (fc.options.w_max - fc.options.w_min) * i / (N - 1));
  for (auto [method, label] : {std::pair{baselines::SeedForced::direct_substitution, "direct substitution (6-5)"},
                               std::pair{baselines::SeedForced::approximate_newton, "approximate Newton (6-12)"}}) {
    baselines::SeedSweep s;
    const double ms = best_ms(3, [&] { s = baselines::seed_sweep(fr, grid, AR, method); });
    std::printf("  %-28s converged %4d/%d, %6.2f ms, ratio per converged point %6.1f, failed at w = %s\n", label,
                s.converged, N, ms, (ms / std::max(s.converged, 1)) / per, failures(s).c_str());
  }
}

}  // namespace

int main() {
  std::printf("forced response: continuation vs the seed's iterations on a frequency grid of the same size\n"
              "(the baselines step upward in frequency and cannot reach unstable or turned-back branches)\n");
  compare("duffing_hardening.ini", 0.5);
  compare("wheelset_forced_geometry.ini", 0.01);
  return 0;
}
