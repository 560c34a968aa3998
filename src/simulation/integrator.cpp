#include "dfcont/simulation/integrator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "dfcont/error.hpp"

namespace dfcont::simulation {

namespace {
int rhs_cb(realtype t, N_Vector y, N_Vector dy, void* data) {
  auto* ode = static_cast<HybridOde*>(data);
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
  auto* ode = static_cast<HybridOde*>(data);
  try {
    ode->roots(t, N_VGetArrayPointer(y), g);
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
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  ~Impl() {
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (mem) CVodeFree(&mem);
    if (ctx) SUNContext_Free(&ctx);
  }
};

Integrator::Integrator(HybridOde& ode, double t0, std::vector<double> y0, const IntegratorOptions& o)
    : impl_(std::make_unique<Impl>()), ode_(ode), t_(t0), y_(std::move(y0)) {
  const int N = ode.size();
  if (static_cast<int>(y_.size()) != N) throw Error("simulation: initial state has the wrong size");
  auto check = [](int flag, const char* what) {
    if (flag < 0) throw Error(std::string("CVODE: ") + what + " failed (flag " + std::to_string(flag) + ")");
  };
  check(SUNContext_Create(nullptr, &impl_->ctx), "SUNContext_Create");
  ode_.update_modes(t_, y_.data(), nullptr);
  impl_->y = N_VNew_Serial(N, impl_->ctx);
  for (int i = 0; i < N; ++i) N_VGetArrayPointer(impl_->y)[i] = y_[static_cast<std::size_t>(i)];
  impl_->mem = CVodeCreate(o.adams ? CV_ADAMS : CV_BDF, impl_->ctx);
  if (!impl_->mem) throw Error("CVODE: CVodeCreate failed");
  check(CVodeInit(impl_->mem, rhs_cb, t0, impl_->y), "CVodeInit");
  check(CVodeSetUserData(impl_->mem, &ode_), "CVodeSetUserData");
  check(CVodeSStolerances(impl_->mem, o.rtol, o.atol), "CVodeSStolerances");
  check(CVodeSetMaxNumSteps(impl_->mem, o.max_steps), "CVodeSetMaxNumSteps");
  impl_->A = SUNDenseMatrix(N, N, impl_->ctx);
  impl_->LS = SUNLinSol_Dense(impl_->y, impl_->A, impl_->ctx);
  check(CVodeSetLinearSolver(impl_->mem, impl_->LS, impl_->A), "CVodeSetLinearSolver");
  if (ode_.nroots() > 0) {
    check(CVodeRootInit(impl_->mem, ode_.nroots(), root_cb), "CVodeRootInit");
    // A slider put exactly on its yield surface at a turnaround starts with a zero root: expected.
    check(CVodeSetNoInactiveRootWarn(impl_->mem), "CVodeSetNoInactiveRootWarn");
  }
}

Integrator::~Integrator() = default;

void Integrator::advance(double t_out, bool stop_exactly) {
  if (stop_exactly && CVodeSetStopTime(impl_->mem, t_out) < 0) throw Error("CVODE: CVodeSetStopTime failed");
  std::vector<int> found(static_cast<std::size_t>(std::max(ode_.nroots(), 1)));
  int cascade = 0;  // events without progress in time: a Zeno cascade would never end
  double last_event = t_ - 1.0;
  while (t_ < t_out) {
    realtype t = t_;
    const int flag = CVode(impl_->mem, t_out, impl_->y, &t, CV_NORMAL);
    t_ = t;
    for (int i = 0; i < ode_.size(); ++i) y_[static_cast<std::size_t>(i)] = N_VGetArrayPointer(impl_->y)[i];
    if (flag == CV_ROOT_RETURN) {
      CVodeGetRootInfo(impl_->mem, found.data());
      ode_.update_modes(t_, y_.data(), found.data());
      for (int i = 0; i < ode_.size(); ++i) N_VGetArrayPointer(impl_->y)[i] = y_[static_cast<std::size_t>(i)];
      if (CVodeReInit(impl_->mem, t_, impl_->y) < 0) throw Error("CVODE: reinitialisation after an event failed");
      ++events_;
      cascade = t_ - last_event > 1e-12 * std::max(1.0, std::fabs(t_)) ? 0 : cascade + 1;
      last_event = t_;
      if (std::getenv("DFCONT_EVENT_TRACE") && cascade > 990) {
        std::fprintf(stderr, "event at t=%.17g roots:", t_);
        for (int v : found) std::fprintf(stderr, " %d", v);
        std::fprintf(stderr, " y:");
        for (double v : y_) std::fprintf(stderr, " %.6g", v);
        std::fprintf(stderr, "\n");
      }
      if (cascade > 1000)
        throw Error("simulation: more than 1000 switching events at t = " + fmt(t_) +
                    " without progress (stick-slip chattering); try a smaller rtol or the regularised mode");
      continue;
    }
    if (flag == CV_TSTOP_RETURN) break;
    if (flag < 0)
      throw Error("CVODE failed at t = " + fmt(t_) + " (flag " + std::to_string(flag) + ": " +
                  CVodeGetReturnFlagName(flag) + ")");
  }
}

long Integrator::steps() const {
  long n = 0;
  CVodeGetNumSteps(impl_->mem, &n);
  return n;
}

}  // namespace dfcont::simulation
