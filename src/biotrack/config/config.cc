#include "biotrack/config/config.h"

namespace biotrack {

NoiseConfig::NoiseConfig() {
  // docs/theory.md 5.8: W = N, velocity diag[1.5e-4, 1e-4], pose diag[2e-8, 2e-8, 1e-8].
  velocity.process_cov = Eigen::Vector2d(1.5e-4, 1e-4).asDiagonal();
  velocity.meas_cov = velocity.process_cov;
  pose.process_cov = Eigen::Vector3d(2e-8, 2e-8, 1e-8).asDiagonal();
  pose.meas_cov = pose.process_cov;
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
