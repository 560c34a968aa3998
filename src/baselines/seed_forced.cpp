#include "dfcont/baselines/seed_forced.hpp"

#include <cmath>

#include "dfcont/error.hpp"

namespace dfcont::baselines {

using model::cplx;
using model::MatrixXcd;
using model::VectorXcd;

namespace {

// The linear response with every DF frozen at the amplitude of its input under the estimate XE
// (seed Figure 6-1): with the gains fixed the forced equations are linear in X.
VectorXcd computed_response(const problems::ForcedResponse& fr, double w, double AR, const VectorXcd& XE) {
  const model::Model& m = fr.model();
  const model::Matrices mats = m.at(m.parameter_value());
  const cplx jw(0.0, w);
  VectorXcd U(m.ni());
  for (int k = 0; k < m.ni(); ++k) U(k) = AR * fr.shape()(k) * std::exp(-jw * mats.lag(k));
  std::vector<cplx> gains;
  VectorXcd rhs = mats.Bu.cast<cplx>() * U + jw * (mats.Bd.cast<cplx>() * U);
  for (std::size_t e = 0; e < m.elements.size(); ++e) {
    const cplx zu = mats.g[e].cast<cplx>().dot(U) + jw * mats.gd[e].cast<cplx>().dot(U);
    const cplx z = mats.c[e].cast<cplx>().dot(XE) + jw * mats.d[e].cast<cplx>().dot(XE) + zu;
    gains.push_back(m.elements[e].element->sidf(std::abs(z), w));
    rhs -= gains.back() * zu * mats.b[e].cast<cplx>();
  }
  const MatrixXcd D = model::dynamic_matrix(mats, w, gains);
  return D.partialPivLu().solve(rhs);
}

double rel_change(const VectorXcd& a, const VectorXcd& b) { return (a - b).norm() / std::max(b.norm(), 1e-300); }

VectorXcd polar(const Eigen::VectorXd& amp, const Eigen::VectorXd& ph) {
  VectorXcd X(amp.size());
  for (int i = 0; i < amp.size(); ++i) X(i) = std::polar(amp(i), ph(i));
  return X;
}

}  // namespace

SeedForcedResult seed_forced(const problems::ForcedResponse& fr, double w, double AR, VectorXcd X0, SeedForced method,
                             double p, double tol, int max_iter) {
  SeedForcedResult r;
  if (fr.model().ni() == 0) throw Error("seed forced-response baseline: the model has no inputs");
  const int n = static_cast<int>(X0.size());
  VectorXcd XE = X0, XC_prev = X0, XC = computed_response(fr, w, AR, X0);
  // Approximate Newton state: previous estimate and its misfit F = f(E) - E, per amplitude/phase.
  Eigen::VectorXd Ea = XE.cwiseAbs(), Ep(n), Fa_prev(n), Fp_prev(n), Ea_prev(n), Ep_prev(n);
  for (int i = 0; i < n; ++i) Ep(i) = std::arg(XE(i));
  bool have_prev = false;
  for (int it = 1; it <= max_iter; ++it) {
    r.iterations = it;
    if (!XC.allFinite()) {
      r.why = "the linear solve produced a non-finite response";
      return r;
    }
    if (rel_change(XC, XE) < tol) {
      r.ok = true;
      r.X = XC;
      return r;
    }
    if (method == SeedForced::direct_substitution) {
      // 6-5 on amplitudes and phases: computed value plus p times the last computed change.
      Eigen::VectorXd a(n), ph(n);
      for (int i = 0; i < n; ++i) {
        a(i) = std::abs(XC(i)) + p * (std::abs(XC(i)) - std::abs(XC_prev(i)));
        ph(i) = std::arg(XC(i)) + p * std::remainder(std::arg(XC(i)) - std::arg(XC_prev(i)), 2 * M_PI);
      }
      XE = polar(a.cwiseMax(0.0), ph);
    } else {
      // 6-12 with the seed's schedule of p (1, 0.5, 0.25, ... every 10 iterations).
      const double pk = std::ldexp(1.0, -((it - 1) / 10));
      Eigen::VectorXd Fa(n), Fp(n), Ea_new(n), Ep_new(n);
      for (int i = 0; i < n; ++i) {
        Fa(i) = std::abs(XC(i)) - Ea(i);
        Fp(i) = std::remainder(std::arg(XC(i)) - Ep(i), 2 * M_PI);
        auto step = [&](double F, double Fprev, double E, double Eprev) {
          const double dE = E - Eprev;
          const double slope = have_prev && std::fabs(dE) > 1e-14 * (1 + std::fabs(E)) ? (F - Fprev) / dE : -1.0;
          // Overflow guard (the seed's "additional logic"): fall back to substitution on a flat slope.
          return std::fabs(slope) > 1e-12 ? E - pk * F / slope : E + pk * F;
        };
        Ea_new(i) = std::max(step(Fa(i), Fa_prev(i), Ea(i), Ea_prev(i)), 0.0);
        Ep_new(i) = step(Fp(i), Fp_prev(i), Ep(i), Ep_prev(i));
      }
      Ea_prev = Ea, Ep_prev = Ep, Fa_prev = Fa, Fp_prev = Fp;
      Ea = Ea_new, Ep = Ep_new;
      have_prev = true;
      XE = polar(Ea, Ep);
    }
    XC_prev = XC;
    XC = computed_response(fr, w, AR, XE);
  }
  r.why = "no convergence in " + std::to_string(max_iter) + " iterations";
  return r;
}

SeedSweep seed_sweep(const problems::ForcedResponse& fr, const std::vector<double>& grid, double AR,
                     SeedForced method, double p) {
  SeedSweep s;
  if (grid.empty()) return s;
  VectorXcd X = fr.linear_response(grid.front(), AR);
  for (double w : grid) {
    SeedForcedResult r = seed_forced(fr, w, AR, X, method, p);
    s.iterations += r.iterations;
    if (r.ok) {
      ++s.converged;
      X = r.X;
    }
    s.w.push_back(w);
    s.at.push_back(std::move(r));
  }
  return s;
}

}  // namespace dfcont::baselines
