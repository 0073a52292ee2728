#include "biotrack/sim/internal/sensor_faults.h"

namespace biotrack {

SensorFaults::SensorFaults(const std::vector<FaultConfig>& faults, std::uint64_t seed, double dt)
    : slack_(1e-9 * dt) {  // a sample time computed as k dt may land a rounding error off
  for (size_t i = 0; i < faults.size(); ++i) {
    if (!faults[i].on_measurement()) continue;
    Active a;
    a.config = faults[i];
    a.rng = SplitMix64(DeriveSeed(seed, 0x5e45f00ULL + i));
    faults_.push_back(a);
  }
}

void SensorFaults::Apply(double t, runtime::Measurement* z) {
  if (faults_.empty()) return;
  std::array<double, 3> pose{z->pose.x, z->pose.y, z->pose.theta};
  std::array<double, 3> velocity{z->velocity.v, z->velocity.omega, 0.0};
  // Before any fault of this sample: the stuck value is the last reading delivered.
  const std::array<double, 3> prev_pose = have_pose_ ? last_pose_ : pose;
  const std::array<double, 3> prev_velocity = have_velocity_ ? last_velocity_ : velocity;
  for (Active& a : faults_) {
    const FaultConfig& f = a.config;
    const bool on_pose = f.model == FaultConfig::Model::kPose;
    const size_t dim = on_pose ? 3 : 2;
    std::array<double, 3>& x = on_pose ? pose : velocity;
    const bool active = t + slack_ >= f.at && t + slack_ < f.until;
    if (f.kind == FaultConfig::Kind::kOutliers) {
      // Draw every sample, active or not, so the spikes do not depend on the window's start.
      for (size_t i = 0; i < dim; ++i) {
        const bool spike = a.rng.Uniform() < f.rate;
        const double sign = a.rng.Uniform() < 0.5 ? -1.0 : 1.0;
        if (active && spike) x[i] += sign * f.size[i];
      }
      continue;
    }
    if (!active) continue;
    switch (f.kind) {
      case FaultConfig::Kind::kMeasurementBias:
        for (size_t i = 0; i < dim; ++i) x[i] += f.bias[i];
        break;
      case FaultConfig::Kind::kStuck:
        if (!a.captured) {
          a.held = on_pose ? prev_pose : prev_velocity;
          a.captured = true;
        }
        for (size_t i = 0; i < dim; ++i) x[i] = a.held[i];
        break;
      case FaultConfig::Kind::kDropout:
        (on_pose ? z->has_pose : z->has_velocity) = false;
        break;
      default:
        break;
    }
  }
  z->pose = {pose[0], pose[1], pose[2]};
  z->velocity = {velocity[0], velocity[1]};
  // What the sensor delivered (a dropout delivers nothing: the last reading stays).
  if (z->has_pose) {
    last_pose_ = pose;
    have_pose_ = true;
  }
  if (z->has_velocity) {
    last_velocity_ = velocity;
    have_velocity_ = true;
  }
}

}  // namespace biotrack
