#pragma once
// A ceres::FirstOrderFunction for the noise fits' likelihood (internal): the gradient by
// forward-mode jets in two halves on two threads.

#include <ceres/first_order_function.h>
#include <ceres/jet.h>

#include <exception>
#include <system_error>
#include <thread>

namespace biotrack::noise_internal {

/// Runs a() on a second thread and b() on this one where the machine has two cores; a() then b()
/// on one core or when no thread can be started (then b() does not run if a() throws). Rethrows
/// what either threw, a()'s first, once both have ended.
template <typename A, typename B>
void OnTwoThreads(A&& a, B&& b) {
  static const bool two_cores = std::thread::hardware_concurrency() >= 2;
  std::exception_ptr failure;
  bool threaded = false;
  if (two_cores) {
    try {
      std::thread other([&] {
        try {
          a();
        } catch (...) {
          failure = std::current_exception();
        }
      });
      threaded = true;
      try {
        b();
      } catch (...) {
        other.join();  // never destroy a joinable thread
        if (failure) std::rethrow_exception(failure);
        throw;
      }
      other.join();
    } catch (const std::system_error&) {
      if (threaded) throw;  // from b(), not from starting the thread
    }
  }
  if (!threaded) {  // one core, or no thread could be started: in turn
    a();
    b();
  }
  if (failure) std::rethrow_exception(failure);
}

/// The gradient of f (a functor `bool f(const T* x, T* cost)` for T = double and Jets) by
/// forward-mode jets with its kP directions split in two halves, each a Jet pass of half the
/// directions padded to an even width (Jet<double, 4> for 3: Eigen's two-double packets; the
/// whole fit of an hour's pose log took 0.67 of its unpadded time; the extra direction is zero
/// and changes no bit), on two threads where the machine has two cores. Jet arithmetic is per
/// direction (the value part the same double operations in both halves, each derivative the same
/// operations as in one Jet<double, kP> pass), so the cost and gradient are
/// ceres::AutoDiffFirstOrderFunction's bit for bit (tests/tuning/split_jet_test.cc; this holds
/// without floating-point contraction, as this project builds: no -march, so no FMA). With the BFGS
/// path on an hour's pose log the split took the whole fit-noise command to 0.41 of the single
/// pass's wall time and 0.71 of its CPU, when the halves were unpadded Jet<double, 3>s. Padded
/// and inlined (noise_filter.h), a whole jet now does less work than the two halves with their
/// two value parts: the split wins wall time for one gradient while a core is free, and
/// EvaluateOnThisThread serves callers that keep both cores busy with gradients of their own
/// (the observed information's columns). Without a gradient: one double pass.
template <typename F, int kP>
class SplitJetGradient final : public ceres::FirstOrderFunction {
 public:
  explicit SplitJetGradient(const F& f) : f_(f) {}
  int NumParameters() const override { return kP; }
  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    if (!gradient) return f_(x, cost);
    constexpr int kFirst = kP / 2, kSecond = kP - kFirst;
    double cost_first = 0, cost_second = 0;
    bool ok_first = false, ok_second = false;
    OnTwoThreads([&] { ok_first = Half<0, kFirst>(x, &cost_first, gradient); },
                 [&] { ok_second = Half<kFirst, kSecond>(x, &cost_second, gradient + kFirst); });
    *cost = cost_first;
    return ok_first && ok_second;
  }
  /// The same cost and gradient (to the bit) in one pass of all kP directions on this thread,
  /// for callers that keep both cores busy with passes of their own.
  bool EvaluateOnThisThread(const double* x, double* cost, double* gradient) const {
    if (!gradient) return f_(x, cost);
    return Half<0, kP>(x, cost, gradient);
  }

 private:
  // Directions [kOffset, kOffset + kN) of the gradient into g[0, kN), on a jet of kN directions
  // rounded up to even (the last one then stays zero).
  template <int kOffset, int kN>
  bool Half(const double* x, double* cost, double* g) const {
    using J = ceres::Jet<double, (kN + 1) / 2 * 2>;
    J xj[kP];
    for (int i = 0; i < kP; ++i) {
      xj[i] = J(x[i]);
      if (i >= kOffset && i < kOffset + kN) xj[i].v[i - kOffset] = 1.0;
    }
    J c;
    if (!f_(xj, &c)) return false;
    *cost = c.a;
    for (int k = 0; k < kN; ++k) g[k] = c.v[k];
    return true;
  }
  F f_;
};

}  // namespace biotrack::noise_internal
