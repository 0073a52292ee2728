#pragma once
// The per-sample output table (trajectory.csv, the README) and the metrics of
// summary.json, accumulated sample by sample so a search can skip keeping the table.

#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace biotrack {

enum Column : int {
  kColT,
  kColX,
  kColY,
  kColTheta,
  kColV,
  kColOmega,
  kColXd,
  kColYd,
  kColThetad,
  kColE1,
  kColE2,
  kColE3,
  kColE4,
  kColE5,
  kColVr,
  kColWr,
  kColTauL,
  kColTauR,
  kColS1,
  kColS2,
  kColS4,
  kColS5,
  kColTauLCmd,  ///< the torque law's demand before saturation (written with a finite limit)
  kColTauRCmd,
  kColSaturated,  ///< 1 where a wheel's demand reaches the applied torque limit, else 0
  kColVHat,
  kColOmegaHat,
  kColXHat,
  kColYHat,
  kColThetaHat,
  kColVMeas,
  kColOmegaMeas,
  kColXMeas,
  kColYMeas,
  kColThetaMeas,
  /// With estimation, e1..e5 are the true errors (from the plant's state) and these the ones the
  /// controller acted on (from its filters' estimates x_hat .. omega_hat).
  kColE1Hat,
  kColE2Hat,
  kColE3Hat,
  kColE4Hat,
  kColE5Hat,
  /// With estimation: the velocity filter's covariance after the sample (zero without one),
  /// var(v_hat), var(omega_hat), cov(v_hat, omega_hat): the uncertainty the pose filter's next
  /// prediction takes with its input when its input_uncertainty is velocity_filter.
  kColVVarHat,
  kColOmegaVarHat,
  kColVOmegaCovHat,
  kNumColumns
};
using OutputRow = std::array<double, kNumColumns>;

/// Sets kColSaturated: 1 where a wheel's demand (kColTauLCmd, kColTauRCmd) reaches `limit`, the
/// torque limit the plant applies, else 0. Every loop that writes rows marks them with this.
inline void MarkSaturation(double limit, OutputRow* row) {
  OutputRow& r = *row;
  r[kColSaturated] = std::abs(r[kColTauLCmd]) >= limit || std::abs(r[kColTauRCmd]) >= limit;
}

/// The output table's memory. A table of 256 KiB or more (a 20 s run at 10 ms is 560 KiB) is
/// placed in 2 MiB-aligned memory that the kernel is asked to back with transparent huge pages
/// (madvise; where the kernel does not, it is ordinary memory): writing the table then takes one
/// page fault per 2 MiB instead of one per 4 KiB, which on a virtual machine costs more than the
/// integration itself (bench/throughput.md). Smaller tables use operator new.
void* AllocateTable(std::size_t bytes);
void FreeTable(void* p, std::size_t bytes);
template <typename T>
struct TableAllocator {
  using value_type = T;
  TableAllocator() = default;
  template <typename U>
  TableAllocator(const TableAllocator<U>&) {}  // NOLINT(google-explicit-constructor)
  T* allocate(std::size_t n) { return static_cast<T*>(AllocateTable(n * sizeof(T))); }
  void deallocate(T* p, std::size_t n) { FreeTable(p, n * sizeof(T)); }
  friend bool operator==(const TableAllocator&, const TableAllocator&) { return true; }
  friend bool operator!=(const TableAllocator&, const TableAllocator&) { return false; }
};
using OutputRows = std::vector<OutputRow, TableAllocator<OutputRow>>;

/// The CSV header names, in Column order.
const std::array<const char*, kNumColumns>& ColumnNames();

struct Trajectory {
  bool bioinspired_kinematic = true;  ///< writes s1, s2
  bool bioinspired_dynamic = true;    ///< writes s4, s5
  bool estimation = false;            ///< writes estimates and measurements
  bool saturating = false;            ///< a torque limit is finite: writes the demand columns
  OutputRows rows;
  /// The columns this run writes, in order.
  std::vector<int> Columns() const;
};

struct ErrorTriple {
  double e1 = 0, e2 = 0, e3 = 0;
};

/// ISE, IAE and final value of e1..e3, or of the perceived e1_hat..e3_hat.
struct ErrorMetrics {
  ErrorTriple ise, iae, final_error;
};

/// Feeds rows in time order; integrals by the trapezoid rule on the output grid, of the three
/// columns from `e1_column` (kColE1: the true errors; kColE1Hat: the perceived ones).
class ErrorAccumulator {
 public:
  explicit ErrorAccumulator(int e1_column = kColE1) : c_(e1_column) {}
  void Add(const OutputRow& row);
  const ErrorMetrics& metrics() const { return m_; }

 private:
  int c_;
  ErrorMetrics m_;
  double t_prev_ = 0, e_prev_[3] = {0, 0, 0};
  bool has_prev_ = false;
};

/// ise, iae, final_error (ErrorMetrics) are of e1..e3: with estimation the true errors.
struct Metrics : ErrorMetrics {
  struct {
    double vr = 0, wr = 0, v = 0, omega = 0, tau_l = 0, tau_r = 0;
  } max_abs;
  struct {
    double vr = 0, wr = 0, tau_l = 0, tau_r = 0;
  } max_step;
  double torque_total_variation = 0;  ///< sum |tau_l[k+1]-tau_l[k]| + |tau_r[k+1]-tau_r[k]| [N m]
  double control_energy = 0;          ///< integral of tau_l^2 + tau_r^2 [N^2 m^2 s]
  /// max |demanded torque| before saturation (the tuner's max_torque) [N m]
  double max_torque_demand = 0;
  /// share of the samples with a wheel's demand at or beyond the applied torque limit
  double saturation_fraction = 0;
  long samples = 0;
};

/// Feeds rows in time order; integrals by the trapezoid rule on the output grid.
class MetricsAccumulator {
 public:
  void Add(const OutputRow& row);
  const Metrics& metrics() const { return m_; }

 private:
  Metrics m_;
  ErrorAccumulator errors_;
  long saturated_ = 0;
  OutputRow prev_{};
  bool has_prev_ = false;
};

/// RMSE per estimated state (spec eq. 78), from the estimate and truth columns.
struct EstimationRmse {
  double v = 0, omega = 0, x = 0, y = 0, theta = 0;
  long samples = 0;
};

}  // namespace biotrack
