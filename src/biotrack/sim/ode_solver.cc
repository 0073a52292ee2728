#include "biotrack/sim/internal/ode_solver.h"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <sundials/sundials_context.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "biotrack/core/error.h"
#include "biotrack/sim/internal/fast_nvector.h"

namespace biotrack {

struct OdeSolver::Impl {
  // Declared first so it is destroyed last: every SUNDIALS object below refers to it.
  sundials::Context context;
  int n = 0;
  RhsFn f = nullptr;
  void* user = nullptr;
  Options options;
  N_Vector y = nullptr;
  void* cvode = nullptr;
  SUNNonlinearSolver nls = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver ls = nullptr;
  bool initialised = false;
  std::exception_ptr pending;
  std::string error;

  static int Rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
    auto* self = static_cast<Impl*>(data);
    try {
      return self->f(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), self->user);
    } catch (...) {
      self->pending = std::current_exception();
      return -1;
    }
  }
  static void ErrorHandler(int, const char*, const char* function, char* msg, void* data) {
    static_cast<Impl*>(data)->error = std::string(function) + ": " + msg;
  }
  ~Impl() {
    if (cvode) CVodeFree(&cvode);
    if (nls) SUNNonlinSolFree(nls);
    if (ls) SUNLinSolFree(ls);
    if (matrix) SUNMatDestroy(matrix);
    if (y) N_VDestroy(y);
  }
};

namespace {
void Require(int flag, const char* what) {
  if (flag < 0)
    throw NumericalError(std::string("CVODES: ") + what + " failed (flag " + std::to_string(flag) +
                         ")");
}
}  // namespace

OdeSolver::OdeSolver(int n, RhsFn f, void* user, const Options& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.n = n;
  s.f = f;
  s.user = user;
  s.options = options;
  s.y = N_VNew_Serial(n, s.context);
  if (!s.y) throw NumericalError("CVODES: cannot allocate a vector");
  N_VConst(0.0, s.y);
  // Fused vector operations cut the per-step cost of the short vectors this project uses.
  N_VEnableFusedOps_Serial(s.y, SUNTRUE);
  InstallFastVectorOps(s.y);
  s.cvode = CVodeCreate(options.bdf ? CV_BDF : CV_ADAMS, s.context);
  if (!s.cvode) throw NumericalError("CVODES: CVodeCreate failed");
}

OdeSolver::~OdeSolver() = default;

void OdeSolver::Start(double t0, const double* y0) {
  Impl& s = *impl_;
  double* yd = N_VGetArrayPointer(s.y);
  for (int i = 0; i < s.n; ++i) yd[i] = y0[i];
  if (s.initialised) {
    total_steps_ += steps();
    total_rhs_ += rhs_evaluations();
    Require(CVodeReInit(s.cvode, t0, s.y), "CVodeReInit");
    // SUNDIALS 6.4 keeps a stop time across CVodeReInit (and has no CVodeClearStopTime):
    // move it out of reach so that Start really starts without one.
    Require(CVodeSetStopTime(s.cvode, t0 + 1e300), "CVodeSetStopTime");
    return;
  }
  Require(CVodeInit(s.cvode, &Impl::Rhs, t0, s.y), "CVodeInit");
  Require(CVodeSetUserData(s.cvode, &s), "CVodeSetUserData");
  Require(CVodeSetErrHandlerFn(s.cvode, &Impl::ErrorHandler, &s), "CVodeSetErrHandlerFn");
  Require(CVodeSStolerances(s.cvode, s.options.rtol, s.options.atol), "CVodeSStolerances");
  Require(CVodeSetMaxNumSteps(s.cvode, s.options.max_steps), "CVodeSetMaxNumSteps");
  if (s.options.bdf) {
    s.matrix = SUNDenseMatrix(s.n, s.n, s.context);
    s.ls = SUNLinSol_Dense(s.y, s.matrix, s.context);
    Require(CVodeSetLinearSolver(s.cvode, s.ls, s.matrix), "CVodeSetLinearSolver");
  } else {
    s.nls = SUNNonlinSol_FixedPoint(s.y, 0, s.context);
    Require(CVodeSetNonlinearSolver(s.cvode, s.nls), "CVodeSetNonlinearSolver");
  }
  s.initialised = true;
}

void OdeSolver::SetStopTime(double t_stop) {
  Require(CVodeSetStopTime(impl_->cvode, t_stop), "CVodeSetStopTime");
}

void OdeSolver::SetMaxSteps(long n) {
  Require(CVodeSetMaxNumSteps(impl_->cvode, n), "CVodeSetMaxNumSteps");
}

OdeSolver::Status OdeSolver::Advance(double t_out, double* y) {
  Impl& s = *impl_;
  sunrealtype t_reached = 0;
  s.error.clear();
  const int flag = CVode(s.cvode, t_out, s.y, &t_reached, CV_NORMAL);
  if (s.pending) {
    std::exception_ptr e = s.pending;
    s.pending = nullptr;
    std::rethrow_exception(e);
  }
  const double* yd = N_VGetArrayPointer(s.y);
  for (int i = 0; i < s.n; ++i) y[i] = yd[i];
  if (flag >= 0) return Status::kOk;
  if (flag == CV_RHSFUNC_FAIL || flag == CV_FIRST_RHSFUNC_ERR || flag == CV_UNREC_RHSFUNC_ERR)
    return Status::kStoppedByRhs;
  if (s.error.empty()) s.error = "CVode failed with flag " + std::to_string(flag);
  return Status::kFailed;
}

double OdeSolver::time() const {
  sunrealtype t = 0;
  CVodeGetCurrentTime(impl_->cvode, &t);
  return t;
}

long OdeSolver::steps() const {
  long v = 0;
  if (impl_->initialised) CVodeGetNumSteps(impl_->cvode, &v);
  return v;
}

long OdeSolver::rhs_evaluations() const {
  long v = 0;
  if (impl_->initialised) CVodeGetNumRhsEvals(impl_->cvode, &v);
  return v;
}

void OdeSolver::ResetCounters() {
  total_steps_ = -steps();
  total_rhs_ = -rhs_evaluations();
}

const std::string& OdeSolver::last_error() const { return impl_->error; }

std::string OdeSolver::DescribeLastSteps(const char* const* names, int num_names) const {
  return impl_->initialised ? biotrack::DescribeLastSteps(impl_->cvode, names, num_names)
                            : std::string();
}

std::string DescribeLastSteps(void* cvode_mem, const char* const* names, int num_names) {
  sunrealtype h = 0;
  int order = 0;
  long steps = 0, rejected = 0;
  N_Vector y = nullptr;
  if (CVodeGetLastStep(cvode_mem, &h) < 0 || CVodeGetLastOrder(cvode_mem, &order) < 0 ||
      CVodeGetNumSteps(cvode_mem, &steps) < 0 ||
      CVodeGetNumErrTestFails(cvode_mem, &rejected) < 0 ||
      CVodeGetCurrentState(cvode_mem, &y) < 0 || !y)
    return "";
  // The state whose local error estimate, weighted as CVODES weighs it, is the largest.
  N_Vector w = N_VClone(y), e = N_VClone(y);
  int limiting = -1;
  if (w && e && CVodeGetErrWeights(cvode_mem, w) >= 0 &&
      CVodeGetEstLocalErrors(cvode_mem, e) >= 0) {
    const double* wd = N_VGetArrayPointer(w);
    const double* ed = N_VGetArrayPointer(e);
    double worst = -1;
    // The first num_names entries only: a sensitivity run's vector holds its sensitivities
    // after the states (with weights of 0). No step since the restart: no estimate to read.
    const sunindextype n = std::min<sunindextype>(N_VGetLength(y), num_names);
    for (sunindextype i = 0; i < n && steps > 0; ++i)
      if (std::abs(ed[i] * wd[i]) > worst) {
        worst = std::abs(ed[i] * wd[i]);
        limiting = static_cast<int>(i);
      }
  }
  if (w) N_VDestroy(w);
  if (e) N_VDestroy(e);
  char text[160];
  std::snprintf(text, sizeof text,
                "the last step was %.3g s at order %d, %ld of %ld steps since the last restart "
                "rejected by the error test",
                h, order, rejected, rejected + steps);
  std::string out = text;
  if (limiting >= 0) out += std::string(", the largest error in state ") + names[limiting];
  return out;
}

}  // namespace biotrack
