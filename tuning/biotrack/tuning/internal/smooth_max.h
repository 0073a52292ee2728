#pragma once
// A smooth upper bound of a maximum, for constraints on peaks (docs/config.md: max |v_r|,
// |w_r|, |tau| ...), with its gradient:
//
//   M_rho = log(sum_k exp(rho z_k)) / rho,     max_k z_k <= M_rho <= max_k z_k + log(K) / rho
//
// for K samples. Holding M_rho <= limit therefore guarantees the exact maximum holds too; the
// price (the safety margin) is at most log(K)/rho, in practice (1/rho) log(the number of samples
// near the peak). Accumulated by streaming, rescaled at every new peak so nothing overflows.

#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace biotrack::tuning {

class SmoothMax {
 public:
  /// rho > 0 [1/unit of z]; n = number of parameters the gradient is taken over.
  void Reset(double rho, int n) {
    rho_ = rho;
    peak_ = -std::numeric_limits<double>::infinity();
    sum_ = 0;
    count_ = 0;
    grad_.assign(static_cast<size_t>(n), 0.0);
  }
  /// Adds a sample z with gradient dz (n entries, or nullptr for none).
  void Add(double z, const double* dz) {
    Rescale(z);
    const double w = std::exp(rho_ * (z - peak_));
    sum_ += w;
    ++count_;
    if (dz)
      for (size_t j = 0; j < grad_.size(); ++j) grad_[j] += w * dz[j];
  }
  /// Adds every sample of another accumulator with the same rho and size.
  void Merge(const SmoothMax& o) {
    if (o.count_ == 0) return;
    Rescale(o.peak_);
    const double w = std::exp(rho_ * (o.peak_ - peak_));
    sum_ += w * o.sum_;
    count_ += o.count_;
    for (size_t j = 0; j < grad_.size() && j < o.grad_.size(); ++j) grad_[j] += w * o.grad_[j];
  }
  bool empty() const { return count_ == 0; }
  double rho() const { return rho_; }
  /// The exact maximum of the samples.
  double peak() const { return peak_; }
  /// M_rho (>= peak()).
  double Value() const { return count_ == 0 ? 0.0 : peak_ + std::log(sum_) / rho_; }
  /// Its whole state, to rebuild it elsewhere (Evaluator::Runs carries a run's to another
  /// process): FromState(state()) accumulates on exactly as this one would.
  struct State {
    double rho = 1.0, peak = 0, sum = 0;
    long count = 0;
    std::vector<double> grad;
  };
  State state() const { return {rho_, peak_, sum_, count_, grad_}; }
  static SmoothMax FromState(State s) {
    SmoothMax m;
    m.rho_ = s.rho;
    m.peak_ = s.peak;
    m.sum_ = s.sum;
    m.count_ = s.count;
    m.grad_ = std::move(s.grad);
    return m;
  }
  std::vector<double> Gradient() const {
    std::vector<double> g(grad_.size(), 0.0);
    if (count_ > 0)
      for (size_t j = 0; j < g.size(); ++j) g[j] = grad_[j] / sum_;
    return g;
  }

 private:
  void Rescale(double z) {
    if (!(z > peak_)) return;
    const double scale = count_ == 0 ? 0.0 : std::exp(rho_ * (peak_ - z));
    sum_ *= scale;
    for (double& g : grad_) g *= scale;
    peak_ = z;
  }
  double rho_ = 1.0;
  double peak_ = -std::numeric_limits<double>::infinity();
  double sum_ = 0;
  long count_ = 0;
  std::vector<double> grad_;
};

}  // namespace biotrack::tuning
