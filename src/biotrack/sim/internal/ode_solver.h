#pragma once
// A small RAII wrapper over CVODES for the project's ODEs (internal: SUNDIALS stays out of the
// public headers). The solver memory is created once and re-initialised with CVodeReInit for
// every run and every restart at a breakpoint. No exception crosses the C callback: the
// trampoline stores it and Advance rethrows after CVode returns.

#include <exception>
#include <memory>
#include <string>

namespace biotrack {

/// What limited a CVODES memory's last steps, in words, for a run stopped by its step budget:
/// the last step's length and order, the share of steps the error test rejected, and the state
/// among the first `num_names` (named by `names`) whose estimated local error was the largest
/// against its tolerance, when a step was taken since the last restart. `cvode_mem` is a CVODES
/// memory (void*: SUNDIALS stays out of headers).
std::string DescribeLastSteps(void* cvode_mem, const char* const* names, int num_names);

class OdeSolver {
 public:
  /// Returns 0 on success, > 0 for a recoverable failure, < 0 to stop the integration.
  using RhsFn = int (*)(double t, const double* y, double* ydot, void* user);
  struct Options {
    double rtol = 1e-8;
    double atol = 1e-10;
    bool bdf = false;          ///< BDF + dense Newton; else Adams + fixed-point iteration
    long max_steps = 1000000;  ///< per Advance call
  };
  enum class Status { kOk, kStoppedByRhs, kFailed };

  OdeSolver(int n, RhsFn f, void* user, const Options& options);
  ~OdeSolver();
  OdeSolver(const OdeSolver&) = delete;
  OdeSolver& operator=(const OdeSolver&) = delete;

  /// (Re)starts at (t0, y0) with fresh history; clears any stop time.
  void Start(double t0, const double* y0);
  /// The integrator does not step past t_stop.
  void SetStopTime(double t_stop);
  /// Later Advance calls take at most n steps each (kFailed beyond; Options::max_steps until set).
  void SetMaxSteps(long n);
  /// Integrates to t_out (dense output between steps) and writes y(t_out).
  Status Advance(double t_out, double* y);
  /// Current solver time.
  double time() const;
  long steps() const;
  long rhs_evaluations() const;
  /// Steps and RHS evaluations since construction (across restarts).
  long total_steps() const { return total_steps_ + steps(); }
  long total_rhs_evaluations() const { return total_rhs_ + rhs_evaluations(); }
  void ResetCounters();
  /// DescribeLastSteps of this solver.
  std::string DescribeLastSteps(const char* const* names, int num_names) const;
  /// CVODE's message for the last failure.
  const std::string& last_error() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long total_steps_ = 0, total_rhs_ = 0;
};

}  // namespace biotrack
