#include "dfcont/optimize/constrained_min.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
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

namespace {

// The NLP in scaled unknowns y = x / s. Derivatives by central differences; the Hessian of the
// Lagrangian by differences of its gradient (the problems are small: a handful of unknowns).
class Nlp : public Ipopt::TNLP {
 public:
  Nlp(const core::Problem& p, const VectorXd& x0, int index, const std::vector<core::Bound>& b,
      double sign)
      : p_(p), s_(p.scale()), y0_(x0.cwiseQuotient(s_)), k_(index), sign_(sign), lo_(y0_.size()), hi_(y0_.size()) {
    const double inf = 2e19;
    lo_.setConstant(-inf);
    hi_.setConstant(inf);
    for (const auto& bd : b) {
      lo_(bd.index) = bd.lo / s_(bd.index);
      hi_(bd.index) = bd.hi / s_(bd.index);
    }
  }
  VectorXd y_best;
  Ipopt::SolverReturn status = Ipopt::INTERNAL_ERROR;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = static_cast<Index>(y0_.size());
    m = n - 1;
    nnz_jac = n * m;
    nnz_h = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    for (Index i = 0; i < n; ++i) {
      xl[i] = lo_(i);
      xu[i] = hi_(i);
    }
    for (Index j = 0; j < m; ++j) gl[j] = gu[j] = 0.0;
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
    VectorXd F;
    if (!F_at(map(n, y), F)) return false;
    for (Index j = 0; j < F.size(); ++j) g[j] = F(j);
    return true;
  }
  bool eval_jac_g(Index n, const Number* y, bool, Index m, Index, Index* row, Index* col, Number* v) override {
    if (!v) {
      for (Index j = 0, k = 0; j < m; ++j)
        for (Index i = 0; i < n; ++i, ++k) row[k] = j, col[k] = i;
      return true;
    }
    MatrixXd J;
    if (!jac(map(n, y), J)) return false;
    for (Index j = 0, k = 0; j < m; ++j)
      for (Index i = 0; i < n; ++i, ++k) v[k] = J(j, i);
    return true;
  }
  bool eval_h(Index n, const Number* y, bool, Number, Index m, const Number* lambda, bool, Index, Index* row,
              Index* col, Number* v) override {
    if (!v) {
      for (Index i = 0, k = 0; i < n; ++i)
        for (Index j = 0; j <= i; ++j, ++k) row[k] = i, col[k] = j;
      return true;
    }
    // The objective is linear: H = sum_j lambda_j F_j'' = d/dy (J^T lambda), by central differences.
    const VectorXd y0 = map(n, y);
    const Eigen::Map<const VectorXd> lam(lambda, m);
    auto grad = [&](const VectorXd& yy, VectorXd& g) {
      MatrixXd J;
      if (!jac(yy, J)) return false;
      g = J.transpose() * lam;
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
  void finalize_solution(Ipopt::SolverReturn st, Index n, const Number* y, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    status = st;
    y_best = map(n, y);
  }

 private:
  static VectorXd map(Index n, const Number* y) { return Eigen::Map<const VectorXd>(y, n); }
  // A residual the problem cannot evaluate (throws or is not finite) tells Ipopt to step back.
  bool F_at(const VectorXd& y, VectorXd& F) const {
    try {
      F.resize(p_.dim() - 1);
      p_.residual(y.cwiseProduct(s_), F);
    } catch (const Error&) {
      return false;
    }
    return F.allFinite();
  }
  bool jac(const VectorXd& y, MatrixXd& J) const {
    const int n = static_cast<int>(y.size());
    J.resize(n - 1, n);
    if (p_.jacobian(y.cwiseProduct(s_), J)) {
      J = J * s_.asDiagonal();
      return J.allFinite();
    }
    return numerics::central_jacobian([&](const VectorXd& yy, VectorXd& F) { return F_at(yy, F); }, y,
                                      [&](Eigen::Index i) { return 1e-6 * std::max(1.0, std::fabs(y(i))); }, J);
  }

  const core::Problem& p_;
  VectorXd s_, y0_;
  Index k_;
  double sign_;
  VectorXd lo_, hi_;
};

std::string status_text(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "solved";
    case Ipopt::Solved_To_Acceptable_Level: return "solved to acceptable level";
    case Ipopt::Infeasible_Problem_Detected: return "infeasible: no solution of F = 0 within the bounds";
    case Ipopt::Maximum_Iterations_Exceeded: return "maximum iterations exceeded";
    case Ipopt::Restoration_Failed: return "restoration phase failed";
    case Ipopt::Error_In_Step_Computation: return "error in step computation";
    case Ipopt::Invalid_Number_Detected: return "invalid number detected";
    default: return "Ipopt status " + std::to_string(static_cast<int>(s));
  }
}

}  // namespace

MinimizeResult extremum(const core::Problem& p, const VectorXd& x0, int index,
                        const std::vector<core::Bound>& bounds, const MinimizeOptions& o) {
  if (index < 0 || index >= p.dim()) throw Error("extremum: unknown index " + std::to_string(index));
  Ipopt::SmartPtr<Nlp> nlp = new Nlp(p, x0, index, bounds, o.maximize ? -1.0 : 1.0);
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
  if (IsValid(app->Statistics())) r.iterations = app->Statistics()->IterationCount();
  if (nlp->y_best.size() == 0) return r;
  r.x = nlp->y_best.cwiseProduct(p.scale());
  VectorXd F(p.dim() - 1);
  p.residual(r.x, F);
  r.residual = F.lpNorm<Eigen::Infinity>();
  r.ok = (st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level) &&
         r.residual <= o.constraint_tol * 10.0;
  if (!r.ok && st == Ipopt::Solve_Succeeded)
    r.status = "Ipopt converged but the residual " + fmt(r.residual) + " is above tolerance";
  return r;
}

}  // namespace dfcont::optimize
