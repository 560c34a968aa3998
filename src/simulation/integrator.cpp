#include "dfcont/simulation/integrator.hpp"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "dfcont/error.hpp"

namespace dfcont::simulation {

namespace {
// CVODES user data: the system, and whether the last sensitivity column is d/dp.

struct UserData {
  HybridSystem* ode;
  bool parameter_column = false;
  // The last Jacobian the sensitivities used: CVODES asks again at the same state for each
  // sensitivity corrector iterate. Dropped at every event (the modes change, the state not).
  struct {
    bool valid = false;
    double t = 0.0, p = 0.0;
    std::vector<double> y;
    Eigen::MatrixXd J;
    Eigen::VectorXd dp;
  } last;
};

// CVODES's own messages are dropped: a failure reaches the caller as a flag that advance() turns
// into an error naming it, and warnings (a step at rounding level in a Newton iterate that goes
// astray) would only clutter stderr of a run that recovers from them.
void quiet_cb(int, const char*, const char*, char*, void*) {}

int rhs_cb(realtype t, N_Vector y, N_Vector dy, void* data) {
  auto* ode = static_cast<UserData*>(data)->ode;
  try {
    ode->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(dy));
  } catch (...) {
    return -1;  // unrecoverable: CVODE stops and advance() reports it
  }
  for (int i = 0; i < ode->size(); ++i)
    if (!std::isfinite(N_VGetArrayPointer(dy)[i])) return 1;  // recoverable: CVODE retries smaller
  return 0;
}
int root_cb(realtype t, N_Vector y, realtype* g, void* data) {
  auto* ode = static_cast<UserData*>(data)->ode;
  try {
    ode->roots(t, N_VGetArrayPointer(y), g);
  } catch (...) {
    return -1;
  }
  return 0;
}

// Difference steps: relative to the component, floored by the state's size (a slider at zero).
double step_for(double v, double floor) { return 6e-6 * std::max(std::fabs(v), floor); }

double state_floor(const double* y, int N) {
  double m = 0.0;
  for (int i = 0; i < N; ++i) m = std::max(m, std::fabs(y[i]));
  return std::max(1e-3 * m, 1e-12);
}

// J = df/dy by central differences (modes held), and df/dp when `dp` is given.
void jacobian(HybridSystem& ode, double t, const double* y, Eigen::MatrixXd& J, Eigen::VectorXd* dp) {
  const int N = ode.size();
  std::vector<double> yy(y, y + N), fp(static_cast<std::size_t>(N)), fm(static_cast<std::size_t>(N));
  const double floor = state_floor(y, N);
  const bool analytic = ode.has_jacobian() && ode.jacobian(t, y, J);
  if (!analytic) J.resize(N, N);
  for (int j = 0; j < N && !analytic; ++j) {
    const double h = step_for(y[j], floor);
    yy[static_cast<std::size_t>(j)] = y[j] + h;
    ode.rhs(t, yy.data(), fp.data());
    yy[static_cast<std::size_t>(j)] = y[j] - h;
    ode.rhs(t, yy.data(), fm.data());
    yy[static_cast<std::size_t>(j)] = y[j];
    for (int i = 0; i < N; ++i) J(i, j) = (fp[static_cast<std::size_t>(i)] - fm[static_cast<std::size_t>(i)]) / (2 * h);
  }
  if (!dp) return;
  const double p = ode.continued(), h = step_for(p, 1e-6);
  ode.set_continued(p + h);
  ode.rhs(t, y, fp.data());
  ode.set_continued(p - h);
  ode.rhs(t, y, fm.data());
  ode.set_continued(p);
  dp->resize(N);
  for (int i = 0; i < N; ++i) (*dp)(i) = (fp[static_cast<std::size_t>(i)] - fm[static_cast<std::size_t>(i)]) / (2 * h);
}

int jac_cb(realtype t, N_Vector y, N_Vector, SUNMatrix Jm, void* data, N_Vector, N_Vector, N_Vector) {
  auto* ode = static_cast<UserData*>(data)->ode;
  try {
    Eigen::MatrixXd J;
    if (!ode->jacobian(t, N_VGetArrayPointer(y), J)) return -1;
    const auto N = static_cast<sunindextype>(J.rows());
    for (sunindextype j = 0; j < N; ++j)
      for (sunindextype i = 0; i < N; ++i) SM_ELEMENT_D(Jm, i, j) = J(i, j);
  } catch (...) {
    return -1;
  }
  return 0;
}

int sens_cb(int Ns, realtype t, N_Vector y, N_Vector, N_Vector* yS, N_Vector* ySdot, void* data, N_Vector, N_Vector) {
  auto* ud = static_cast<UserData*>(data);
  auto* ode = ud->ode;
  const bool with_p = ud->parameter_column;
  try {
    const int N = ode->size();
    const double* yy = N_VGetArrayPointer(y);
    auto& c = ud->last;
    if (!(c.valid && c.t == t && c.p == ode->continued() && std::equal(c.y.begin(), c.y.end(), yy))) {
      jacobian(*ode, t, yy, c.J, with_p ? &c.dp : nullptr);
      c.valid = true, c.t = t, c.p = ode->continued();
      c.y.assign(yy, yy + N);
    }
    const Eigen::MatrixXd& J = c.J;
    const Eigen::VectorXd& dp = c.dp;
    for (int k = 0; k < Ns; ++k) {
      const Eigen::Map<const Eigen::VectorXd> s(N_VGetArrayPointer(yS[k]), N);
      Eigen::Map<Eigen::VectorXd> ds(N_VGetArrayPointer(ySdot[k]), N);
      ds = J * s;
      if (with_p && k == Ns - 1) ds += dp;
    }
  } catch (...) {
    return -1;
  }
  return 0;
}
}  // namespace

struct Integrator::Impl {
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr;
  N_Vector* yS = nullptr;
  int Ns = 0;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  UserData data;
  ~Impl() {
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (yS) N_VDestroyVectorArray(yS, Ns);
    if (y) N_VDestroy(y);
    if (mem) CVodeFree(&mem);
    if (ctx) SUNContext_Free(&ctx);
  }
};

namespace {
void check(int flag, const char* what) {
  if (flag < 0) throw Error(std::string("CVODES: ") + what + " failed (flag " + std::to_string(flag) + ")");
}
}  // namespace

Integrator::Integrator(HybridSystem& ode, double t0, std::vector<double> y0, const IntegratorOptions& o,
                       const Sensitivity* sens)
    : impl_(std::make_unique<Impl>()), ode_(ode), t_(t0), y_(std::move(y0)) {
  const int N = ode.size();
  if (static_cast<int>(y_.size()) != N) throw Error("simulation: initial state has the wrong size");
  check(SUNContext_Create(nullptr, &impl_->ctx), "SUNContext_Create");
  if (o.modes_from_state) ode_.reset_modes();
  ode_.update_modes(t_, y_.data(), nullptr);
  impl_->y = N_VNew_Serial(N, impl_->ctx);
  N_VEnableFusedOps_Serial(impl_->y, SUNTRUE);  // one pass for the sensitivities' linear combinations
  for (int i = 0; i < N; ++i) N_VGetArrayPointer(impl_->y)[i] = y_[static_cast<std::size_t>(i)];
  impl_->mem = CVodeCreate(o.adams ? CV_ADAMS : CV_BDF, impl_->ctx);
  if (!impl_->mem) throw Error("CVODES: CVodeCreate failed");
  impl_->data = {&ode_, sens && sens->parameter_column};
  check(CVodeInit(impl_->mem, rhs_cb, t0, impl_->y), "CVodeInit");
  check(CVodeSetUserData(impl_->mem, &impl_->data), "CVodeSetUserData");
  check(CVodeSetErrHandlerFn(impl_->mem, quiet_cb, nullptr), "CVodeSetErrHandlerFn");
  check(CVodeSStolerances(impl_->mem, o.rtol, o.atol), "CVodeSStolerances");
  check(CVodeSetMaxNumSteps(impl_->mem, o.max_steps), "CVodeSetMaxNumSteps");
  if (o.stability_limit_detection && !o.adams) check(CVodeSetStabLimDet(impl_->mem, SUNTRUE), "CVodeSetStabLimDet");
  impl_->A = SUNDenseMatrix(N, N, impl_->ctx);
  impl_->LS = SUNLinSol_Dense(impl_->y, impl_->A, impl_->ctx);
  check(CVodeSetLinearSolver(impl_->mem, impl_->LS, impl_->A), "CVodeSetLinearSolver");
  // A system with its own Jacobian serves the Newton matrix too.
  if (ode_.has_jacobian()) check(CVodeSetJacFn(impl_->mem, jac_cb), "CVodeSetJacFn");
  if (ode_.nroots() > 0) {
    check(CVodeRootInit(impl_->mem, ode_.nroots(), root_cb), "CVodeRootInit");
    // A slider put exactly on its yield surface at a turnaround starts with a zero root: expected.
    check(CVodeSetNoInactiveRootWarn(impl_->mem), "CVodeSetNoInactiveRootWarn");
  }
  if (!sens) return;
  if (sens->S0.rows() != N || sens->S0.cols() < 1)
    throw Error("simulation: initial sensitivities must have one row per state");
  S_ = sens->S0;
  sens_param_ = sens->parameter_column;
  impl_->Ns = static_cast<int>(S_.cols());
  impl_->yS = N_VCloneVectorArray(impl_->Ns, impl_->y);
  for (int k = 0; k < impl_->Ns; ++k)
    for (int i = 0; i < N; ++i) N_VGetArrayPointer(impl_->yS[k])[i] = S_(i, k);
  check(CVodeSensInit(impl_->mem, impl_->Ns, CV_STAGGERED, sens_cb, impl_->yS), "CVodeSensInit");
  check(CVodeSensEEtolerances(impl_->mem), "CVodeSensEEtolerances");
  check(CVodeSetSensErrCon(impl_->mem, o.sensitivity_error_control ? SUNTRUE : SUNFALSE), "CVodeSetSensErrCon");
}

Integrator::~Integrator() = default;

void Integrator::read_sensitivities() {
  sens_stale_ = false;
  if (!impl_->yS) return;
  realtype t = t_;
  check(CVodeGetSens(impl_->mem, &t, impl_->yS), "CVodeGetSens");
  const int N = ode_.size();
  for (int k = 0; k < impl_->Ns; ++k)
    for (int i = 0; i < N; ++i) S_(i, k) = N_VGetArrayPointer(impl_->yS[k])[i];
}

// Saltation at an event of switching function g (the first root flagged): with n = dg/dy,
// D = n.f- + dg/dt, every sensitivity column s becomes s + (f+ - f-)(n.s [+ dg/dp]) / D, the
// first-order effect of the event time moving with the perturbation (f-, f+: the vector field
// before and after the mode change). Mode changes with a continuous field leave S alone.
struct Integrator::Saltation {
  bool active = false;
  Eigen::VectorXd n, fminus;
  double gt = 0.0, gp = 0.0;
};

Integrator::Saltation Integrator::before_event(const std::vector<int>& found, const std::vector<double>& y_before) {
  Saltation sa;
  const int N = ode_.size(), nr = ode_.nroots();
  int i = 0;
  while (i < nr && found[static_cast<std::size_t>(i)] == 0) ++i;
  if (!impl_->yS || i == nr) return sa;
  std::vector<double> yy = y_before, gp(static_cast<std::size_t>(nr)), gm(static_cast<std::size_t>(nr));
  Eigen::VectorXd n(N), fminus(N), fplus(N);
  const double floor = state_floor(y_before.data(), N);
  for (int j = 0; j < N; ++j) {
    const double h = step_for(y_before[static_cast<std::size_t>(j)], floor);
    yy[static_cast<std::size_t>(j)] += h;
    ode_.roots(t_, yy.data(), gp.data());
    yy[static_cast<std::size_t>(j)] -= 2 * h;
    ode_.roots(t_, yy.data(), gm.data());
    yy[static_cast<std::size_t>(j)] = y_before[static_cast<std::size_t>(j)];
    n(j) = (gp[static_cast<std::size_t>(i)] - gm[static_cast<std::size_t>(i)]) / (2 * h);
  }
  const double ht = 1e-7 * std::max(1.0, std::fabs(t_));
  ode_.roots(t_ + ht, yy.data(), gp.data());
  ode_.roots(t_ - ht, yy.data(), gm.data());
  const double gt = (gp[static_cast<std::size_t>(i)] - gm[static_cast<std::size_t>(i)]) / (2 * ht);
  double gpar = 0.0;
  if (sens_param_) {
    const double p = ode_.continued(), h = step_for(p, 1e-6);
    ode_.set_continued(p + h);
    ode_.roots(t_, yy.data(), gp.data());
    ode_.set_continued(p - h);
    ode_.roots(t_, yy.data(), gm.data());
    ode_.set_continued(p);
    gpar = (gp[static_cast<std::size_t>(i)] - gm[static_cast<std::size_t>(i)]) / (2 * h);
  }
  ode_.rhs(t_, y_before.data(), fminus.data());
  return {true, n, fminus, gt, gpar};
}

void Integrator::after_event(const Saltation& sa) {
  if (!sa.active) return;
  const int N = ode_.size();
  Eigen::VectorXd fplus(N);
  ode_.rhs(t_, y_.data(), fplus.data());
  const double D = sa.n.dot(sa.fminus) + sa.gt;
  const Eigen::VectorXd jump = fplus - sa.fminus;
  if (jump.norm() == 0.0) return;
  if (!(std::fabs(D) > 1e-12 * sa.n.norm() * sa.fminus.norm())) {
    ++grazing_;
    return;
  }
  for (int k = 0; k < impl_->Ns; ++k) {
    const double tilt = sa.n.dot(S_.col(k)) + (sens_param_ && k == impl_->Ns - 1 ? sa.gp : 0.0);
    S_.col(k) += jump * (tilt / D);
  }
  for (int k = 0; k < impl_->Ns; ++k)
    for (int j = 0; j < N; ++j) N_VGetArrayPointer(impl_->yS[k])[j] = S_(j, k);
}

void Integrator::advance(double t_out, bool stop_exactly) {
  if (stop_exactly) stop_at(t_out);
  std::vector<int> found(static_cast<std::size_t>(std::max(ode_.nroots(), 1)));
  int cascade = 0;  // events without progress in time: a Zeno cascade would never end
  double last_event = t_ - 1.0;
  while (t_ < t_out) {
    realtype t = t_;
    const int flag = CVode(impl_->mem, t_out, impl_->y, &t, CV_NORMAL);
    t_ = t;
    for (int i = 0; i < ode_.size(); ++i) y_[static_cast<std::size_t>(i)] = N_VGetArrayPointer(impl_->y)[i];
    if (flag == CV_ROOT_RETURN) {
      read_sensitivities();  // the saltation acts on them
      CVodeGetRootInfo(impl_->mem, found.data());
      const Saltation sa = before_event(found, y_);
      ode_.update_modes(t_, y_.data(), found.data());
      impl_->data.last.valid = false;
      after_event(sa);
      for (int i = 0; i < ode_.size(); ++i) N_VGetArrayPointer(impl_->y)[i] = y_[static_cast<std::size_t>(i)];
      if (CVodeReInit(impl_->mem, t_, impl_->y) < 0) throw Error("CVODES: reinitialisation after an event failed");
      if (impl_->yS && CVodeSensReInit(impl_->mem, CV_STAGGERED, impl_->yS) < 0)
        throw Error("CVODES: sensitivity reinitialisation after an event failed");
      if (has_stop_ && stop_ > t_) stop_at(stop_);
      ++events_;
      cascade = t_ - last_event > 1e-12 * std::max(1.0, std::fabs(t_)) ? 0 : cascade + 1;
      last_event = t_;
      if (cascade > 1000)
        throw Error("simulation: more than 1000 switching events at t = " + fmt(t_) +
                    " without progress (stick-slip chattering); try a smaller rtol or the regularised mode");
      continue;
    }
    if (flag == CV_TSTOP_RETURN) break;
    if (flag < 0) {
      // SUNDIALS mallocs the name; the caller frees it (24 bytes leaked per failure before).
      char* name = CVodeGetReturnFlagName(flag);
      const std::string text = name ? name : "?";
      std::free(name);
      throw Error("CVODES failed at t = " + fmt(t_) + " (flag " + std::to_string(flag) + ": " + text + ")");
    }
  }
  sens_stale_ = impl_->yS != nullptr;
}
void Integrator::restart() {
  for (int i = 0; i < ode_.size(); ++i) N_VGetArrayPointer(impl_->y)[i] = y_[static_cast<std::size_t>(i)];
  if (CVodeReInit(impl_->mem, t_, impl_->y) < 0) throw Error("CVODES: reinitialisation failed");
  if (impl_->yS) {
    read_sensitivities();
    if (CVodeSensReInit(impl_->mem, CV_STAGGERED, impl_->yS) < 0) throw Error("CVODES: sensitivity reinitialisation failed");
  }
}

void Integrator::stop_at(double t) {
  if (CVodeSetStopTime(impl_->mem, t) < 0) throw Error("CVODES: CVodeSetStopTime failed");
  stop_ = t, has_stop_ = true;
}

long Integrator::steps() const {
  long n = 0;
  CVodeGetNumSteps(impl_->mem, &n);
  return n;
}

}  // namespace dfcont::simulation
