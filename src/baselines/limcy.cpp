#include "dfcont/baselines/limcy.hpp"

#include <cmath>

#include "dfcont/error.hpp"

namespace dfcont::baselines {

using model::cplx;
using model::MatrixXcd;
using model::MatrixXd;

namespace {

// The one DOF each element is driven by (position or rate input), as LIMCY assumes.
std::vector<int> element_dofs(const model::Model& m) {
  std::vector<int> dof;
  for (const auto& e : m.elements) {
    int found = -1, count = 0;
    for (int j = 0; j < m.n(); ++j)
      if (e.c[j].c0 != 0 || e.c[j].cp != 0 || e.c[j].cinv != 0 || e.d[j].c0 != 0 || e.d[j].cp != 0 ||
          e.d[j].cinv != 0)
        found = j, ++count;
    if (count != 1)
      throw Error("LIMCY baseline: " + e.element->label() + " is not driven by exactly one DOF of model '" +
                  m.name() + "'");
    dof.push_back(found);
  }
  return dof;
}

struct Objective {
  const model::Model& m;
  std::vector<int> dof;
  int n;
  // u = (p, w, amplitudes of the non-reference DOFs); A fixed.
  std::vector<cplx> gains(const model::Matrices& mats, const std::vector<double>& amps, double w) const {
    std::vector<cplx> g;
    for (std::size_t e = 0; e < dof.size(); ++e) {
      const int j = dof[e];
      const double gain_in = std::hypot(mats.c[e](j), w * mats.d[e](j));  // |c + jw d| on that DOF
      g.push_back(m.elements[e].element->sidf(gain_in * amps[static_cast<std::size_t>(j)], w));
    }
    return g;
  }
  double operator()(double p, double w, const std::vector<double>& amps, MatrixXd* state = nullptr) const {
    if (!(p > 0) || !(w > 0)) return HUGE_VAL;
    for (double a : amps)
      if (!(a > 0)) return HUGE_VAL;
    const model::Matrices mats = m.at(p);
    const MatrixXd S = model::state_matrix(mats, w, gains(mats, amps, w));
    if (state) *state = S;
    const MatrixXcd D = cplx(0.0, w) * MatrixXcd::Identity(2 * n, 2 * n) - S.cast<cplx>();
    const cplx det = D.partialPivLu().determinant();
    return std::fabs(det.real()) + std::fabs(det.imag());
  }
};

}  // namespace

namespace {

// Hooke-Jeeves pattern search of f over u (steps in the units of u), from u.
template <class F>
std::vector<double> pattern_search(const F& f, std::vector<double> base, const LimcyOptions& o, int* evals) {
  auto eval = [&](const std::vector<double>& v) {
    ++*evals;
    return f(v);
  };
  // Exploratory moves: each coordinate +-step, keeping what improves.
  auto explore = [&](std::vector<double> x, double fx, double step, double* fout) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      for (double s : {step, -step}) {
        x[i] += s;
        const double ft = eval(x);
        if (ft < fx) {
          fx = ft;
          break;
        }
        x[i] -= s;
      }
    }
    *fout = fx;
    return x;
  };
  double fb = eval(base), step = o.step0;
  while (step > o.step_min && *evals < o.max_evals) {
    double fn = 0.0;
    std::vector<double> x = explore(base, fb, step, &fn);
    if (!(fn < fb)) {
      step *= 0.5;
      continue;
    }
    // Pattern moves while they keep improving.
    while (*evals < o.max_evals) {
      std::vector<double> pattern(x.size());
      for (std::size_t i = 0; i < x.size(); ++i) pattern[i] = 2 * x[i] - base[i];
      base = x;
      fb = fn;
      double fp = 0.0;
      std::vector<double> xp = explore(pattern, eval(pattern), step, &fp);
      if (!(fp < fb)) break;
      x = xp, fn = fp;
    }
  }
  return base;
}

}  // namespace

LimcyResult limcy(const model::Model& m, int ref, double A, double p0, double w0, std::vector<double> amps,
                  const LimcyOptions& o) {
  LimcyResult r;
  const Objective f{m, element_dofs(m), m.n()};
  if (static_cast<int>(amps.size()) != m.n()) throw Error("LIMCY baseline: one start amplitude per DOF needed");
  amps[static_cast<std::size_t>(ref)] = A;
  // PATSH over (log p, log w) with the amplitudes held; CHECK/EIGVEC compare the eigenvector
  // amplitudes with the assumed ones (4-6); SETPT restarts from the eigenvector's amplitudes.
  // Search variables: log p and log(p/w) (the kinematic wavelength for a vehicle, nearly constant
  // along the valley of OBJ, which defeats a coordinate search in (p, w)).
  std::vector<double> u = {std::log(p0), std::log(p0 / w0)};
  double re = 0.0, dw = 0.0;
  for (int restart = 0; restart < o.max_restarts && r.evaluations < o.max_evals; ++restart) {
    u = pattern_search([&](const std::vector<double>& v) { return f(std::exp(v[0]), std::exp(v[0] - v[1]), amps); },
                       u, o, &r.evaluations);
    r.p = std::exp(u[0]);
    r.w = std::exp(u[0] - u[1]);
    MatrixXd S;
    r.obj = f(r.p, r.w, amps, &S);
    Eigen::EigenSolver<MatrixXd> es(S);
    int best = 0;
    for (int i = 1; i < es.eigenvalues().size(); ++i)
      if (std::abs(es.eigenvalues()(i) - cplx(0, r.w)) < std::abs(es.eigenvalues()(best) - cplx(0, r.w))) best = i;
    const Eigen::VectorXcd v = es.eigenvectors().col(best).head(m.n());
    re = es.eigenvalues()(best).real();
    dw = std::fabs(es.eigenvalues()(best).imag() - r.w);
    r.mismatch = 0.0;
    std::vector<double> predicted(amps.size());
    for (int j = 0; j < m.n(); ++j) {
      predicted[static_cast<std::size_t>(j)] = A * std::abs(v(j)) / std::abs(v(ref));
      r.mismatch = std::max(r.mismatch, std::fabs(predicted[static_cast<std::size_t>(j)] - amps[static_cast<std::size_t>(j)]) /
                                            predicted[static_cast<std::size_t>(j)]);
    }
    r.amplitudes = amps;
    r.restarts = restart;
    r.ok = r.mismatch <= o.accept && std::fabs(re) <= o.accept * r.w && dw <= o.accept * r.w;
    if (r.ok) return r;
    amps = predicted;
  }
  r.why = "no limit cycle by 4-6 after " + std::to_string(r.restarts + 1) + " pattern searches: OBJ = " +
          fmt(r.obj) + ", eigenvector mismatch " + fmt(r.mismatch) + ", Re(lambda) = " + fmt(re);
  if (r.evaluations >= o.max_evals) r.why += "; evaluation budget spent";
  return r;
}

}  // namespace dfcont::baselines
