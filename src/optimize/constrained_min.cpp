#include "dfcont/optimize/constrained_min.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "dfcont/error.hpp"
#include "dfcont/numerics/differences.hpp"

namespace dfcont::optimize {

using core::MatrixXd;
using core::VectorXd;
using Ipopt::Index;
using Ipopt::Number;

double Kkt::worst() const { return std::max({stationarity, feasibility, complementarity, sign}); }

namespace {

constexpr double kInf = 2e19;  // Ipopt's default bound infinity is 1e19

// The NLP in scaled unknowns y = x / s. Derivatives by central differences where the problem has
// none; the Hessian of the Lagrangian by differences of its gradient (the problems are small: a
// handful of unknowns). Constraints: the problem's equations, then the inequalities.
class Nlp : public Ipopt::TNLP {
 public:
  Nlp(const core::Problem& p, const VectorXd& x0, int index, const std::vector<core::Bound>& b, double sign,
      const std::vector<Inequality>& ineq, std::function<void(const Iterate&)> on_iterate)
      : on_iterate_(std::move(on_iterate)), p_(p), ineq_(ineq), s_(p.scale()), y0_(x0.cwiseQuotient(s_)), k_(index), sign_(sign) {
    lo = VectorXd::Constant(y0_.size(), -kInf);
    hi = VectorXd::Constant(y0_.size(), kInf);
    for (const auto& bd : b) {
      lo(bd.index) = std::isfinite(bd.lo) ? bd.lo / s_(bd.index) : -kInf;
      hi(bd.index) = std::isfinite(bd.hi) ? bd.hi / s_(bd.index) : kInf;
    }
  }
  int equations() const { return p_.equations(); }
  int constraints() const { return equations() + static_cast<int>(ineq_.size()); }
  VectorXd y_best, lambda, z_lower, z_upper;
  VectorXd lo, hi;
  Ipopt::SolverReturn status = Ipopt::INTERNAL_ERROR;
  std::vector<Iterate> iterates;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = static_cast<Index>(y0_.size());
    m = constraints();
    nnz_jac = n * m;
    nnz_h = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    for (Index i = 0; i < n; ++i) {
      xl[i] = lo(i);
      xu[i] = hi(i);
    }
    for (Index j = 0; j < m; ++j) {
      const bool eq = j < equations();
      const Inequality* c = eq ? nullptr : &ineq_[static_cast<std::size_t>(j - equations())];
      gl[j] = eq ? 0.0 : std::isfinite(c->lo) ? c->lo : -kInf;
      gu[j] = eq ? 0.0 : std::isfinite(c->hi) ? c->hi : kInf;
    }
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    for (Index i = 0; i < n; ++i) x[i] = y0_(i);
    return true;
  }
  bool eval_f(Index, const Number* y, bool, Number& f) override {
    f = sign_ * y[k_];
    return true;
  }
  bool eval_grad_f(Index n, const Number*, bool, Number* g) override {
    for (Index i = 0; i < n; ++i) g[i] = i == k_ ? sign_ : 0.0;
    return true;
  }
  bool eval_g(Index n, const Number* y, bool, Index, Number* g) override {
    VectorXd G;
    if (!g_at(map(n, y), G)) return false;
    for (Index j = 0; j < G.size(); ++j) g[j] = G(j);
    return true;
  }
  bool eval_jac_g(Index n, const Number* y, bool, Index m, Index, Index* row, Index* col, Number* v) override {
    if (!v) {
      for (Index j = 0, k = 0; j < m; ++j)
        for (Index i = 0; i < n; ++i, ++k) row[k] = j, col[k] = i;
      return true;
    }
    last_ = map(n, y);  // Jacobians are formed at iterates, not at line-search trial points
    MatrixXd J;
    if (!jacobian(last_, J)) return false;
    for (Index j = 0, k = 0; j < m; ++j)
      for (Index i = 0; i < n; ++i, ++k) v[k] = J(j, i);
    return true;
  }
  bool eval_h(Index n, const Number* y, bool, Number, Index m, const Number* lam, bool, Index, Index* row,
              Index* col, Number* v) override {
    if (!v) {
      for (Index i = 0, k = 0; i < n; ++i)
        for (Index j = 0; j <= i; ++j, ++k) row[k] = i, col[k] = j;
      return true;
    }
    // The objective is linear: H = sum_j lambda_j g_j'' = d/dy (J^T lambda), by central differences.
    const VectorXd y0 = map(n, y);
    const Eigen::Map<const VectorXd> l(lam, m);
    auto grad = [&](const VectorXd& yy, VectorXd& g) {
      MatrixXd J;
      if (!jacobian(yy, J)) return false;
      g = J.transpose() * l;
      return true;
    };
    MatrixXd H;
    if (!numerics::central_jacobian(grad, y0, [&](Eigen::Index i) { return 1e-7 * std::max(1.0, std::fabs(y0(i))); }, H))
      return false;
    H = 0.5 * (H + H.transpose());
    for (Index i = 0, k = 0; i < n; ++i)
      for (Index j = 0; j <= i; ++j, ++k) v[k] = H(i, j);
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number obj, Number inf_pr, Number inf_du, Number,
                             Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    const VectorXd y = last_.size() ? last_ : y0_;
    iterates.push_back({static_cast<int>(iter), sign_ * obj * s_(k_), inf_pr, inf_du, y.cwiseProduct(s_)});
    if (on_iterate_) on_iterate_(iterates.back());
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn st, Index n, const Number* y, const Number* zl, const Number* zu, Index m,
                         const Number*, const Number* lam, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    status = st;
    y_best = map(n, y);
    z_lower = map(n, zl);
    z_upper = map(n, zu);
    lambda = map(m, lam);
  }

  // All constraints at scaled y: F, then the inequalities. An evaluation the problem cannot do
  // (throws or is not finite) tells Ipopt to step back.
  bool g_at(const VectorXd& y, VectorXd& G) const {
    try {
      const VectorXd x = y.cwiseProduct(s_);
      VectorXd F(equations());
      p_.residual(x, F);
      G.resize(constraints());
      G.head(equations()) = F;
      for (std::size_t i = 0; i < ineq_.size(); ++i) G(equations() + static_cast<Index>(i)) = ineq_[i].value(x);
    } catch (const Error&) {
      return false;
    }
    return G.allFinite();
  }
  bool jacobian(const VectorXd& y, MatrixXd& J) const {
    const int n = static_cast<int>(y.size());
    auto step = [&](Eigen::Index i) { return 1e-6 * std::max(1.0, std::fabs(y(i))); };
    MatrixXd JF(equations(), n);
    bool ok;
    try {
      ok = p_.jacobian(y.cwiseProduct(s_), JF);
    } catch (const Error&) {
      return false;
    }
    if (!ok) return numerics::central_jacobian([&](const VectorXd& yy, VectorXd& G) { return g_at(yy, G); }, y, step, J);
    J.resize(constraints(), n);
    J.topRows(equations()) = JF * s_.asDiagonal();
    if (!ineq_.empty()) {
      MatrixXd Jc;
      auto c = [&](const VectorXd& yy, VectorXd& G) {
        if (!g_at(yy, G)) return false;
        G = G.tail(static_cast<Index>(ineq_.size())).eval();
        return true;
      };
      if (!numerics::central_jacobian(c, y, step, Jc)) return false;
      J.bottomRows(static_cast<Index>(ineq_.size())) = Jc;
    }
    return J.allFinite();
  }
  double objective_sign() const { return sign_; }
  int objective_index() const { return static_cast<int>(k_); }

 private:
  static VectorXd map(Index n, const Number* y) { return Eigen::Map<const VectorXd>(y, n); }
  std::function<void(const Iterate&)> on_iterate_;
  const core::Problem& p_;
  const std::vector<Inequality>& ineq_;
  VectorXd s_, y0_, last_;
  Index k_;
  double sign_;
};

std::string status_text(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "solved";
    case Ipopt::Solved_To_Acceptable_Level: return "solved to acceptable level";
    case Ipopt::Infeasible_Problem_Detected: return "infeasible: no solution of the constraints within the bounds";
    case Ipopt::Maximum_Iterations_Exceeded: return "maximum iterations exceeded";
    case Ipopt::Restoration_Failed: return "restoration phase failed";
    case Ipopt::Error_In_Step_Computation: return "error in step computation";
    case Ipopt::Invalid_Number_Detected: return "invalid number detected";
    default: return "Ipopt status " + std::to_string(static_cast<int>(s));
  }
}

// An interior point stops at a distance ~ mu / z from an active bound: a bound (or an inequality's
// side) is active where its multiplier exceeds the distance to it.
bool active(double distance, double multiplier) { return std::fabs(multiplier) > std::fabs(distance); }

// Optimality recomputed at Ipopt's answer (scaled unknowns), and the active bounds and inequalities.
void check_kkt(const Nlp& nlp, const core::Problem& p, const std::vector<core::Bound>& bounds,
               const std::vector<Inequality>& ineq, MinimizeResult& r) {
  const VectorXd& y = nlp.y_best;
  VectorXd G;
  MatrixXd J;
  if (!nlp.g_at(y, G) || !nlp.jacobian(y, J) || nlp.lambda.size() != G.size()) {
    r.kkt.stationarity = std::numeric_limits<double>::infinity();
    return;
  }
  VectorXd grad = VectorXd::Zero(y.size());
  grad(nlp.objective_index()) = nlp.objective_sign();
  r.kkt.stationarity = (grad + J.transpose() * nlp.lambda - nlp.z_lower + nlp.z_upper).lpNorm<Eigen::Infinity>();
  Kkt& k = r.kkt;
  const int ne = p.equations();
  k.feasibility = G.head(ne).lpNorm<Eigen::Infinity>();
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    k.feasibility = std::max({k.feasibility, nlp.lo(i) - y(i), y(i) - nlp.hi(i)});
    if (nlp.lo(i) > -kInf) k.complementarity = std::max(k.complementarity, std::fabs(nlp.z_lower(i) * (y(i) - nlp.lo(i))));
    if (nlp.hi(i) < kInf) k.complementarity = std::max(k.complementarity, std::fabs(nlp.z_upper(i) * (nlp.hi(i) - y(i))));
    k.sign = std::max({k.sign, -nlp.z_lower(i), -nlp.z_upper(i)});
  }
  r.inequality_values = G.tail(static_cast<Eigen::Index>(ineq.size()));
  for (std::size_t j = 0; j < ineq.size(); ++j) {
    const double c = G(ne + static_cast<Eigen::Index>(j)), l = nlp.lambda(ne + static_cast<Eigen::Index>(j));
    const Inequality& q = ineq[j];
    k.feasibility = std::max(k.feasibility, std::max(std::isfinite(q.lo) ? q.lo - c : 0.0, std::isfinite(q.hi) ? c - q.hi : 0.0));
    // Ipopt's Lagrangian is f + lambda^T g: an active upper side has lambda >= 0, a lower side <= 0.
    if (l > 0) std::isfinite(q.hi) ? k.complementarity = std::max(k.complementarity, l * (q.hi - c)) : k.sign = std::max(k.sign, l);
    if (l < 0) std::isfinite(q.lo) ? k.complementarity = std::max(k.complementarity, -l * (c - q.lo)) : k.sign = std::max(k.sign, -l);
    if (l < 0 && std::isfinite(q.lo) && active(c - q.lo, l)) r.active.push_back(q.name + " (lower side)");
    if (l > 0 && std::isfinite(q.hi) && active(q.hi - c, l)) r.active.push_back(q.name + " (upper side)");
  }
  for (const auto& b : bounds) {
    const int i = b.index;
    if (nlp.lo(i) > -kInf && active(y(i) - nlp.lo(i), nlp.z_lower(i))) r.active.push_back(b.name + " lower bound");
    if (nlp.hi(i) < kInf && active(nlp.hi(i) - y(i), nlp.z_upper(i))) r.active.push_back(b.name + " upper bound");
  }
}

}  // namespace

MinimizeResult extremum(const core::Problem& p, const VectorXd& x0, int index, const std::vector<core::Bound>& bounds,
                        const MinimizeOptions& o, const std::vector<Inequality>& inequalities) {
  if (index < 0 || index >= p.dim()) throw Error("extremum: unknown index " + std::to_string(index));
  if (p.equations() >= p.dim()) throw Error("extremum: the problem's equations leave no freedom to optimise");
  Ipopt::SmartPtr<Nlp> nlp = new Nlp(p, x0, index, bounds, o.maximize ? -1.0 : 1.0, inequalities, o.on_iterate);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  // DFCONT_IPOPT_PRINT=1 shows Ipopt's iteration log (debugging a case that does not converge).
  app->Options()->SetIntegerValue("print_level", std::getenv("DFCONT_IPOPT_PRINT") ? 5 : 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", o.tol);
  app->Options()->SetNumericValue("constr_viol_tol", o.constraint_tol);
  app->Options()->SetIntegerValue("max_iter", o.max_iter);
  app->Options()->SetNumericValue("acceptable_tol", 1e-6);
  MinimizeResult r;
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    r.status = "Ipopt failed to initialise";
    return r;
  }
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  r.status = status_text(st);
  r.iterates = nlp->iterates;
  if (IsValid(app->Statistics())) {
    r.iterations = app->Statistics()->IterationCount();
    Number du, pr, co, kkt;
    app->Statistics()->ScaledInfeasibilities(du, pr, co, kkt);
    r.ipopt_kkt_error = kkt;
  }
  if (nlp->y_best.size() == 0) return r;
  r.x = nlp->y_best.cwiseProduct(p.scale());
  VectorXd F(p.equations());
  p.residual(r.x, F);
  r.residual = F.lpNorm<Eigen::Infinity>();
  r.lambda = nlp->lambda;
  check_kkt(*nlp, p, bounds, inequalities, r);
  r.ok = (st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level) &&
         r.residual <= o.constraint_tol * 10.0;
  if (!r.ok && st == Ipopt::Solve_Succeeded)
    r.status = "Ipopt converged but the residual " + fmt(r.residual) + " is above tolerance";
  return r;
}

}  // namespace dfcont::optimize
