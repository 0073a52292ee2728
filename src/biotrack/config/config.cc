#include "biotrack/config/config.h"

#include <cmath>

namespace biotrack {

NoiseConfig::NoiseConfig() {
  // docs/theory.md 5.8: W = N, velocity diag[1.5e-4, 1e-4], pose diag[2e-8, 2e-8, 1e-8].
  velocity.process_cov = Eigen::Vector2d(1.5e-4, 1e-4).asDiagonal();
  velocity.meas_cov = velocity.process_cov;
  pose.process_cov = Eigen::Vector3d(2e-8, 2e-8, 1e-8).asDiagonal();
  pose.meas_cov = pose.process_cov;
}

PlantParams ResolvedPlant(const SimConfig& c) {
  auto pick = [](double plant, double robot) { return std::isnan(plant) ? robot : plant; };
  PlantParams p;
  p.body.mass = pick(c.plant.mass, c.robot.mass);
  p.body.inertia = pick(c.plant.inertia, c.robot.inertia);
  p.body.half_track = pick(c.plant.half_track, c.robot.half_track);
  p.body.wheel_radius = pick(c.plant.wheel_radius, c.robot.wheel_radius);
  p.body.torque_limit = pick(c.plant.torque_limit, c.robot.torque_limit);
  for (int i = 0; i < 2; ++i) {
    p.body.viscous_friction[i] = pick(c.plant.viscous_friction[i], c.robot.viscous_friction[i]);
    p.body.accel_bias[i] = pick(c.plant.accel_bias[i], c.robot.accel_bias[i]);
  }
  return p;
}

bool PlantDiffers(const SimConfig& c) {
  const RobotParams& p = ResolvedPlant(c).body;
  const RobotParams& r = c.robot;
  return p.mass != r.mass || p.inertia != r.inertia || p.half_track != r.half_track ||
         p.wheel_radius != r.wheel_radius || p.torque_limit != r.torque_limit ||
         p.viscous_friction != r.viscous_friction || p.accel_bias != r.accel_bias;
}

namespace {
bool Adaptive(FilterConfig::Type t) {
  return t == FilterConfig::Type::kAsif || t == FilterConfig::Type::kAesif;
}
}  // namespace

double ResolvedSwitchC(const FilterConfig& f) {
  if (!std::isnan(f.switch_c)) return f.switch_c;
  return Adaptive(f.type) ? 4.0 : 3.09;
}

double ResolvedPostSwitchC(const FilterConfig& f) {
  if (!std::isnan(f.post_switch_c)) return f.post_switch_c;
  return Adaptive(f.type) ? kDefaultPostSwitchC : 0.0;
}

double ResolvedRampTimeConstant(const KinematicConfig& k) {
  if (!std::isnan(k.ramp_time_constant)) return k.ramp_time_constant;
  return k.law == KinematicLawType::kBioinspired ? 0.5 : 0.0;
}

ControllerGains<double> GainsFromConfig(const ControllerConfig& c) {
  ControllerGains<double> g;
  const KinematicConfig& k = c.kinematic;
  const DynamicConfig& d = c.dynamic;
  g.kinematic = {k.k1,
                 k.k2,
                 k.k3,
                 {k.neuron1.A, k.neuron1.B, k.neuron1.D},
                 {k.neuron2.A, k.neuron2.B, k.neuron2.D}};
  g.dynamic = {d.k4,
               d.k5,
               {d.neuron4.A, d.neuron4.B, d.neuron4.D},
               {d.neuron5.A, d.neuron5.B, d.neuron5.D},
               d.C4,
               d.C5,
               d.phi4,
               d.phi5};
  return g;
}

ControllerStructure StructureFromConfig(const ControllerConfig& c) {
  return {c.kinematic.law, c.kinematic.neuron2_input, c.dynamic.law,
          ResolvedRampTimeConstant(c.kinematic)};
}

}  // namespace biotrack
