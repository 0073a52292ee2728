#include "biotrack/sim/output.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <new>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace biotrack {

const std::array<const char*, kNumColumns>& ColumnNames() {
  static const std::array<const char*, kNumColumns> names = {"t",
                                                             "x",
                                                             "y",
                                                             "theta",
                                                             "v",
                                                             "omega",
                                                             "xd",
                                                             "yd",
                                                             "thetad",
                                                             "e1",
                                                             "e2",
                                                             "e3",
                                                             "e4",
                                                             "e5",
                                                             "vr",
                                                             "wr",
                                                             "tau_l",
                                                             "tau_r",
                                                             "s1",
                                                             "s2",
                                                             "s4",
                                                             "s5",
                                                             "tau_l_cmd",
                                                             "tau_r_cmd",
                                                             "saturated",
                                                             "v_hat",
                                                             "omega_hat",
                                                             "x_hat",
                                                             "y_hat",
                                                             "theta_hat",
                                                             "v_meas",
                                                             "omega_meas",
                                                             "x_meas",
                                                             "y_meas",
                                                             "theta_meas",
                                                             "e1_hat",
                                                             "e2_hat",
                                                             "e3_hat",
                                                             "e4_hat",
                                                             "e5_hat",
                                                             "var_v_hat",
                                                             "var_omega_hat",
                                                             "cov_v_omega_hat"};
  return names;
}

namespace {
constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr std::size_t kHugeTableBytes = std::size_t{256} << 10;
}  // namespace

void* AllocateTable(std::size_t bytes) {
  if (bytes < kHugeTableBytes) return ::operator new(bytes);
  const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, rounded);
  if (!p) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  madvise(p, rounded, MADV_HUGEPAGE);  // advice only: ordinary pages where refused
#endif
  return p;
}

void FreeTable(void* p, std::size_t bytes) {
  if (bytes < kHugeTableBytes)
    ::operator delete(p);
  else
    std::free(p);
}

std::vector<int> Trajectory::Columns() const {
  std::vector<int> cols;
  for (int c = kColT; c <= kColTauR; ++c) cols.push_back(c);
  if (bioinspired_kinematic) {
    cols.push_back(kColS1);
    cols.push_back(kColS2);
  }
  if (bioinspired_dynamic) {
    cols.push_back(kColS4);
    cols.push_back(kColS5);
  }
  if (saturating)
    for (int c : {kColTauLCmd, kColTauRCmd, kColSaturated}) cols.push_back(c);
  if (estimation)
    for (int c = kColVHat; c < kNumColumns; ++c) cols.push_back(c);
  return cols;
}

void ErrorAccumulator::Add(const OutputRow& r) {
  const double e[3] = {r[c_], r[c_ + 1], r[c_ + 2]};
  if (has_prev_) {
    const double h = r[kColT] - t_prev_;
    auto trap = [h](double a, double b) { return 0.5 * h * (a + b); };
    double* ise[3] = {&m_.ise.e1, &m_.ise.e2, &m_.ise.e3};
    double* iae[3] = {&m_.iae.e1, &m_.iae.e2, &m_.iae.e3};
    for (int i = 0; i < 3; ++i) {
      *ise[i] += trap(e_prev_[i] * e_prev_[i], e[i] * e[i]);
      *iae[i] += trap(std::abs(e_prev_[i]), std::abs(e[i]));
    }
  }
  m_.final_error = {e[0], e[1], e[2]};
  t_prev_ = r[kColT];
  for (int i = 0; i < 3; ++i) e_prev_[i] = e[i];
  has_prev_ = true;
}

void MetricsAccumulator::Add(const OutputRow& r) {
  auto upd = [](double& m, double x) { m = std::max(m, std::abs(x)); };
  upd(m_.max_abs.vr, r[kColVr]);
  upd(m_.max_abs.wr, r[kColWr]);
  upd(m_.max_abs.v, r[kColV]);
  upd(m_.max_abs.omega, r[kColOmega]);
  upd(m_.max_abs.tau_l, r[kColTauL]);
  upd(m_.max_abs.tau_r, r[kColTauR]);
  upd(m_.max_torque_demand, r[kColTauLCmd]);
  upd(m_.max_torque_demand, r[kColTauRCmd]);
  if (r[kColSaturated] > 0) ++saturated_;
  errors_.Add(r);
  static_cast<ErrorMetrics&>(m_) = errors_.metrics();
  if (has_prev_) {
    const OutputRow& p = prev_;
    const double h = r[kColT] - p[kColT];
    auto trap = [h](double a, double b) { return 0.5 * h * (a + b); };
    m_.control_energy += trap(p[kColTauL] * p[kColTauL] + p[kColTauR] * p[kColTauR],
                              r[kColTauL] * r[kColTauL] + r[kColTauR] * r[kColTauR]);
    upd(m_.max_step.vr, r[kColVr] - p[kColVr]);
    upd(m_.max_step.wr, r[kColWr] - p[kColWr]);
    upd(m_.max_step.tau_l, r[kColTauL] - p[kColTauL]);
    upd(m_.max_step.tau_r, r[kColTauR] - p[kColTauR]);
    m_.torque_total_variation +=
        std::abs(r[kColTauL] - p[kColTauL]) + std::abs(r[kColTauR] - p[kColTauR]);
  }
  ++m_.samples;
  m_.saturation_fraction = static_cast<double>(saturated_) / static_cast<double>(m_.samples);
  prev_ = r;
  has_prev_ = true;
}

}  // namespace biotrack
