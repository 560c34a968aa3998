// One run: harmonic balance costs and convergence in H.
// 1. Forced Duffing (m = 1, c = 0.1, k = 1, beta = 0.1, F = 0.5) at H = 7: the branch with both
//    folds, CPU per point and per Newton step against the floor (one dense LU of the extended
//    system), without and with Hill stability at every point.
// 2. The rock-and-roll half-car at H = 2 (target 50 ms).
// 3. AFT transforms: precomputed real DFT matrices against Eigen's FFT module, per element call.
// 4. Wheelset (Table 2-1) hunting loci per H: the nonlinear critical speed against the exact
//    periodic orbits' fold (validation/REPORT.md), and the CPU per locus.
#include <cstdio>
#include <ctime>

#include "timing.hpp"
#include <unsupported/Eigen/FFT>

#include "dfcont/analysis/forced.hpp"
#include "dfcont/analysis/hunting.hpp"
#include "dfcont/problems/harmonic_balance.hpp"

using namespace dfcont;

namespace {

using bench::cpu_ms;

std::string path(const char* c) { return std::string(DFCONT_SOURCE_DIR) + "/cases/" + c; }

// One frequency branch from x0 over [lo, hi] with fold detection (and Hill stability when asked):
// the branch, its fold count and the best CPU time of `repeats` runs.
struct Timed {
  core::Branch b;
  int folds = 0;
  double ms = 0.0;
};
Timed timed_branch(problems::HarmonicBalance& hb, const core::VectorXd& x0, core::Options co, double lo, double hi,
                   bool hill, int repeats) {
  const problems::HillStability st(hb);
  co.monitors = {core::fold_monitor(hb.ifree(), "frequency"), core::bound_monitor(hb.ifree(), lo, hi, "frequency")};
  if (hill) co.stability = &st, co.monitors.push_back(core::stability_monitor());
  core::VectorXd dir = core::VectorXd::Zero(hb.dim());
  dir(hb.ifree()) = 1.0;
  Timed t;
  t.ms = cpu_ms(repeats, [&] {
    hb.set_reference(x0);
    t.b = core::trace(hb, x0, dir, co, hb.ifree());
  });
  for (const auto& sp : t.b.specials) t.folds += sp.kind == core::SpecialKind::fold;
  return t;
}

void duffing(bool hill) {
  analysis::ForcedCase fc = analysis::load_forced_case(path("duffing_hardening.ini"));
  model::VectorXcd shape(1);
  shape(0) = 1.0;
  problems::HarmonicSetup s;
  s.harmonics = 7;
  problems::HarmonicBalance hb(fc.model, shape, problems::Sweep::frequency, 0.5, s);
  problems::ForcedResponse fr(fc.model, shape, problems::Sweep::frequency, 0.5);
  const core::VectorXd x0 = hb.lift(fr.linear_response(0.2, 0.5), 0.2, 0.2);
  const Timed t = timed_branch(hb, x0, fc.options.steps, 0.2, 3.0, hill, 5);
  const core::Branch& b = t.b;
  const int folds = t.folds;
  const double ms = t.ms;
  // Floor: one dense LU of the extended (m x m) system per Newton step.
  core::MatrixXd A = core::MatrixXd::Random(hb.dim(), hb.dim());
  double sink = 0.0;
  const double lu = cpu_ms(3, [&] {
                      for (int i = 0; i < 10000; ++i) sink += Eigen::PartialPivLU<core::MatrixXd>(A).determinant();
                    }) / 10000.0;
  core::MatrixXd J;
  const double jac = cpu_ms(3, [&] { for (int i = 0; i < 2000; ++i) hb.jacobian(b.points[b.points.size() / 2].x, J); }) / 2000.0;
  std::printf("Duffing H = 7, N = %d%s: %zu points, %d folds, %.1f ms CPU (target 30 ms), %.1f us/point, %d Newton steps "
              "(%.1f us/step; Jacobian %.1f us; floor: LU of %d x %d %.2f us)%s\n",
              hb.setup().samples, hill ? ", Hill stability" : "", b.points.size(), folds, ms, 1e3 * ms / b.points.size(),
              b.newton_total, 1e3 * ms / b.newton_total, 1e3 * jac, hb.dim(), hb.dim(), 1e3 * lu, sink == 0.12345 ? "" : "");
}

// The rock-and-roll half-car at H = 2 (the seed's choice), h0 = 0.5 in: one branch with both
// jumps, without and with Hill stability (target: 50 ms).
void halfcar() {
  analysis::ForcedCase fc = analysis::load_forced_case(path("rock_and_roll_halfcar.ini"), {"forced.amplitude=0.0088495575"});
  fc.options.quiet = true;
  fc.options.harmonics = problems::HarmonicSetup{2, 0, false};
  model::VectorXcd shape(1);
  shape(0) = 1.0;
  problems::HarmonicBalance hb(fc.model, shape, problems::Sweep::frequency, fc.options.amplitudes.front(), *fc.options.harmonics);
  problems::ForcedResponse fr(fc.model, shape, problems::Sweep::frequency, fc.options.amplitudes.front());
  const double w0 = fc.options.w_min;
  const core::VectorXd x0 = hb.lift(fr.linear_response(w0, fc.options.amplitudes.front()), w0, w0);
  for (bool hill : {false, true}) {
    const Timed t = timed_branch(hb, x0, fc.options.steps, fc.options.w_min, fc.options.w_max, hill, 3);
    std::printf("half-car H = 2, N = %d%s: %zu points, %d folds, %.1f ms CPU (target 50 ms), %.1f us/point\n",
                hb.setup().samples, hill ? ", Hill stability" : "", t.b.points.size(), t.folds, t.ms,
                1e3 * t.ms / t.b.points.size());
  }
}

void transforms() {
  for (int N : {32, 512}) {
    const int H = 7;
    const numerics::FourierBasis b(H, N);
    Eigen::FFT<double> fft;
    std::vector<double> x(N);
    std::vector<std::complex<double>> X;
    Eigen::VectorXd f = Eigen::VectorXd::Random(N), c;
    double sink = 0.0;
    const int reps = 200000 / N;
    const double dft = cpu_ms(3, [&] { for (int i = 0; i < reps; ++i) c.noalias() = b.analysis() * f, sink += c(1); }) / reps;
    for (int i = 0; i < N; ++i) x[i] = f(i);
    const double ffts = cpu_ms(3, [&] { for (int i = 0; i < reps; ++i) fft.fwd(X, x), sink += X[1].real(); }) / reps;
    std::printf("AFT analysis, H = 7, N = %4d: DFT matrix %.2f us, Eigen FFT %.2f us (all N/2 harmonics)%s\n", N, 1e3 * dft,
                1e3 * ffts, sink == 0.12345 ? "" : "");
  }
}

void wheelset() {
  const double exact = 129.1337763;  // validation/REPORT.md: exact periodic orbits' fold (shooting)
  analysis::HuntingCase hc = analysis::load_hunting_case(path("wheelset_deadband.ini"));
  hc.options.quiet = true;
  for (int H : {0, 1, 3, 5, 7, 9, 13, 17, 23}) {
    analysis::HuntingOptions o = hc.options;
    if (H > 0) o.harmonics = problems::HarmonicSetup{H, 0, false};
    core::BranchRecord r;
    const double ms = cpu_ms(1, [&] { r = analysis::trace_hunting(hc.model, o); });
    const auto& v = r.result("nonlinear_critical_speed")->value;
    if (v)
      std::printf("wheelset %s: critical speed %.4f ft/s (%+.2f %% from the exact %.4f), %zu points, %.0f ms CPU\n",
                  H ? ("H = " + std::to_string(H) + ", N = " + std::to_string(static_cast<int>(r.number("samples")))).c_str()
                    : "DF (H = 1, closed forms)", *v,
                  100.0 * (*v - exact) / exact, exact, r.points().size(), ms);
    else
      std::printf("wheelset H = %d: no locus (%s)\n", H, r.branches.front().stop_reason.c_str());
  }
}

}  // namespace

int main() {
  duffing(false);
  duffing(true);
  halfcar();
  transforms();
  wheelset();
}
