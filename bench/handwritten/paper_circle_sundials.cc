// The same hand-written right-hand side as paper_circle_odeint.cc (paper_circle_rhs.h: the paper
// circle, BB + BSMC, nine states, nothing of biotrack) on SUNDIALS's own steppers, as a user of
// SUNDIALS writes it: a serial N_Vector, no fast vector operations, integrating 0 to 20 s. It
// measures issue 29's first lever, ARKODE's explicit Runge-Kutta (ERKStep, Dormand-Prince 5(4),
// the peer's method) against CVODES Adams on the same vectors (bench/throughput.md).
//
//   paper_circle_sundials --method erk|adams [--rtol R] [--atol A] [--outputs N] [--repeat N]
//
// Written for the SUNDIALS 6 of Debian 12 (SUNContext_Create's first argument, ERKStep's API).
// prints one JSON line like paper_circle_odeint's: the final state, the first integration's wall
// time (`seconds`), the least over --repeat (`seconds_min`), the steps and right-hand sides.
// --outputs N stops at N equally spaced output times (the simulator's grid: 2000), else 1.

#include <arkode/arkode_erkstep.h>
#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "paper_circle_rhs.h"

namespace {

long g_calls = 0;

int Rhs(sunrealtype t, N_Vector y, N_Vector ydot, void*) {
  handwritten::State q, dq;
  const double* a = N_VGetArrayPointer(y);
  for (int i = 0; i < 9; ++i) q[i] = a[i];
  handwritten::Rhs{&g_calls}(q, dq, t);
  double* b = N_VGetArrayPointer(ydot);
  for (int i = 0; i < 9; ++i) b[i] = dq[i];
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string method;
  double rtol = 1e-10, atol = 1e-10;
  long outputs = 1, repeat = 1;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--method") && i + 1 < argc) {
      method = argv[++i];
    } else if (!std::strcmp(argv[i], "--rtol") && i + 1 < argc) {
      rtol = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--atol") && i + 1 < argc) {
      atol = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--outputs") && i + 1 < argc) {
      outputs = std::atol(argv[++i]);
    } else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) {
      repeat = std::atol(argv[++i]);
    } else {
      method.clear();
      break;
    }
  }
  if ((method != "erk" && method != "adams") || outputs < 1 || repeat < 1) {
    std::fprintf(stderr,
                 "usage: %s --method erk|adams [--rtol R] [--atol A] [--outputs N] [--repeat N]\n",
                 argv[0]);
    return 2;
  }
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0) return 1;
  N_Vector y = N_VNew_Serial(9, ctx);
  double first = 0, best = 1e300;
  long steps = 0, calls = 0;
  for (long r = 0; r < repeat; ++r) {
    N_VConst(0.0, y);
    g_calls = 0;
    const auto start = std::chrono::steady_clock::now();
    sunrealtype t = 0;
    if (method == "erk") {
      void* mem = ERKStepCreate(Rhs, 0.0, y, ctx);
      ERKStepSStolerances(mem, rtol, atol);
      ERKStepSetTableNum(mem, ARKODE_DORMAND_PRINCE_7_4_5);
      ERKStepSetMaxNumSteps(mem, 10000000);
      for (long k = 1; k <= outputs; ++k)
        if (ERKStepEvolve(mem, 20.0 * k / outputs, y, &t, ARK_NORMAL) < 0) {
          std::fprintf(stderr, "ERKStepEvolve failed at t = %g\n", t);
          return 1;
        }
      ERKStepGetNumSteps(mem, &steps);
      ERKStepFree(&mem);
    } else {
      void* mem = CVodeCreate(CV_ADAMS, ctx);
      CVodeInit(mem, Rhs, 0.0, y);
      CVodeSStolerances(mem, rtol, atol);
      SUNNonlinearSolver nls = SUNNonlinSol_FixedPoint(y, 0, ctx);
      CVodeSetNonlinearSolver(mem, nls);
      CVodeSetMaxNumSteps(mem, 10000000);
      for (long k = 1; k <= outputs; ++k)
        if (CVode(mem, 20.0 * k / outputs, y, &t, CV_NORMAL) < 0) {
          std::fprintf(stderr, "CVode failed at t = %g\n", t);
          return 1;
        }
      CVodeGetNumSteps(mem, &steps);
      CVodeFree(&mem);
      SUNNonlinSolFree(nls);
    }
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (r == 0) first = s;
    if (s < best) best = s;
    calls = g_calls;
  }
  std::printf(
      "{\"method\": \"%s\", \"rtol\": %g, \"atol\": %g, \"outputs\": %ld, \"seconds\": %.9g, "
      "\"seconds_min\": %.9g, \"repeat\": %ld, \"steps\": %ld, \"rhs\": %ld, \"state\": [",
      method.c_str(), rtol, atol, outputs, first, best, repeat, steps, calls);
  const double* a = N_VGetArrayPointer(y);
  for (int i = 0; i < 9; ++i) std::printf("%s%.17g", i ? ", " : "", a[i]);
  std::printf("]}\n");
  N_VDestroy(y);
  SUNContext_Free(&ctx);
  return 0;
}
