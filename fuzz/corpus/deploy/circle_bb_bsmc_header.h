// biotrack deployment parameters (the README), written by biotrack 0.1.0 (c10048c41844)
// from configs/paper/circle_bb_bsmc.yaml
// Check with: biotrack export --check FILE --disturbance-bound dv,dw
// node: biotrack_controller
#pragma once

#include <array>
#include <cstdint>
#include <limits>

namespace biotrack_controller {

struct Parameters {
  struct RobotGroup {
    double mass = 5.0;  // m [kg]
    double inertia = 0.1;  // I about the vertical axis [kg m^2]
    double half_track = 1.0;  // l, half the wheel track [m]
    double wheel_radius = 0.5;  // r [m]
    double torque_limit = std::numeric_limits<double>::infinity();  // per-wheel saturation [N m]; inf = none
  } robot;
  struct ControllerGroup {
    struct KinematicGroup {
      const char* law = "bioinspired";  // bioinspired | backstepping
      double k1 = 1.0;  // gain on e1 (CB) or s1 (BB) [1/s]
      double k2 = 1.0;  // gain on e3 (CB) or s2 (BB) [1/s]
      double k3 = 2.0;  // gain on v_c e2 sinc(e3) [rad/m^2]
      struct Neuron1Group {
        double A = 4.0;  // neuron decay rate [1/s]
        double B = 2.0;  // neuron upper bound (of the input's units)
        double D = 2.0;  // neuron lower bound (of the input's units)
      } neuron1;
      struct Neuron2Group {
        double A = 4.0;  // neuron decay rate [1/s]
        double B = 2.0;  // neuron upper bound (of the input's units)
        double D = 2.0;  // neuron lower bound (of the input's units)
      } neuron2;
      const char* neuron2_input = "e3";  // e3 | e2
      double ramp_time_constant = 0.5;  // desired-speed ramp [s]; 0 = none
    } kinematic;
    struct DynamicGroup {
      const char* law = "bioinspired_smc";  // bioinspired_smc | smc
      double k4 = 1.0;  // BSMC gain on s4 [1/s]; k4 min(B4, D4) is the margin [m/s^2]
      double k5 = 1.0;  // BSMC gain on s5 [1/s]; k5 min(B5, D5) is the margin [rad/s^2]
      struct Neuron4Group {
        double A = 8.0;  // neuron decay rate [1/s]
        double B = 4.0;  // neuron upper bound (of the input's units)
        double D = 4.0;  // neuron lower bound (of the input's units)
      } neuron4;
      struct Neuron5Group {
        double A = 8.0;  // neuron decay rate [1/s]
        double B = 4.0;  // neuron upper bound (of the input's units)
        double D = 4.0;  // neuron lower bound (of the input's units)
      } neuron5;
      double C4 = 2.0;  // SMC switching gain [m/s^2]
      double C5 = 2.0;  // SMC switching gain [rad/s^2]
      double phi4 = 1.0;  // SMC boundary layer on e4 [m/s]
      double phi5 = 1.0;  // SMC boundary layer on e5 [rad/s]
    } dynamic;
  } controller;
  double sample_time = 0.01;  // control period [s]
  struct ProvenanceGroup {
    struct BiotrackExportGroup {
      const char* tool_version = "0.1.0";
      const char* git_revision = "c10048c41844";
      const char* source = "configs/paper/circle_bb_bsmc.yaml";
    } biotrack_export;
  } provenance;
};

inline constexpr Parameters kParameters{};

}  // namespace biotrack_controller
