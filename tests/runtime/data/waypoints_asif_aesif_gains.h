// biotrack deployment parameters, written by biotrack 0.1.0 (ae421d0f8571)
// from tests/runtime/data/waypoints_asif_aesif.yaml (regenerate with the same command:
// biotrack export THAT --format header --node rt_waypoints --out THIS)
// Check with: biotrack export --check FILE --disturbance-bound dv,dw
// node: rt_waypoints
#pragma once

#include <array>
#include <cstdint>
#include <limits>

namespace rt_waypoints {

struct Parameters {
  struct RobotGroup {
    double mass = 9.0;  // m [kg]
    double inertia = 0.31;  // I about the vertical axis [kg m^2]
    double half_track = 0.25;  // l, half the wheel track [m]
    double wheel_radius = 0.09;  // r [m]
    double torque_limit = 4.0;  // per-wheel saturation [N m]; inf = none
  } robot;
  struct ControllerGroup {
    struct KinematicGroup {
      const char* law = "bioinspired";  // bioinspired | backstepping
      double k1 = 1.4;  // gain on e1 (CB) or s1 (BB) [1/s]
      double k2 = 2.1;  // gain on e3 (CB) or s2 (BB) [1/s]
      double k3 = 2.9;  // gain on v_c e2 sinc(e3) [rad/m^2]
      struct Neuron1Group {
        double A = 3.5;  // neuron decay rate [1/s]
        double B = 1.2;  // neuron upper bound (of the input's units)
        double D = 0.9;  // neuron lower bound (of the input's units)
      } neuron1;
      struct Neuron2Group {
        double A = 4.5;  // neuron decay rate [1/s]
        double B = 1.1;  // neuron upper bound (of the input's units)
        double D = 2.2;  // neuron lower bound (of the input's units)
      } neuron2;
      const char* neuron2_input = "e3";  // e3 | e2
      double ramp_time_constant = 0.5;  // desired-speed ramp [s]; 0 = none
    } kinematic;
    struct DynamicGroup {
      const char* law = "bioinspired_smc";  // bioinspired_smc | smc
      double k4 = 2.0;  // BSMC gain on s4 [1/s]; k4 min(B4, D4) is the margin [m/s^2]
      double k5 = 2.5;  // BSMC gain on s5 [1/s]; k5 min(B5, D5) is the margin [rad/s^2]
      struct Neuron4Group {
        double A = 7.0;  // neuron decay rate [1/s]
        double B = 3.0;  // neuron upper bound (of the input's units)
        double D = 4.0;  // neuron lower bound (of the input's units)
      } neuron4;
      struct Neuron5Group {
        double A = 6.0;  // neuron decay rate [1/s]
        double B = 4.5;  // neuron upper bound (of the input's units)
        double D = 2.0;  // neuron lower bound (of the input's units)
      } neuron5;
      double C4 = 2.0;  // SMC switching gain [m/s^2]
      double C5 = 2.0;  // SMC switching gain [rad/s^2]
      double phi4 = 1.0;  // SMC boundary layer on e4 [m/s]
      double phi5 = 1.0;  // SMC boundary layer on e5 [rad/s]
    } dynamic;
  } controller;
  double sample_time = 0.01;  // control period [s]
  const char* reference_derivative = "analytic";
  struct ReferenceGroup {
    const char* type = "waypoints";
    std::array<double, 8> points{{0.0, 0.0, 1.5, 0.5, 3.0, -0.5, 4.0, 1.0}};
    double speed = 0.6;
  } reference;
  struct InitialStateGroup {
    double x = 0.1;
    double y = -0.1;
    double theta = 0.3;
    double v = 0.0;
    double omega = 0.0;
  } initial_state;
  struct EstimationGroup {
    struct VelocityFilterGroup {
      const char* type = "asif";
      std::array<double, 2> process_cov{{2.0e-04, 1.0e-04}};  // (v, omega) [m^2/s^2, rad^2/s^2]; diagonal, or row-major 2x2
      std::array<double, 2> meas_cov{{3.0e-04, 2.0e-04}};  // (v, omega) [m^2/s^2, rad^2/s^2]; diagonal, or row-major 2x2
      double initial_cov_scale = 10.0;
      double switch_c = 3.09;
    } velocity_filter;
    struct PoseFilterGroup {
      const char* type = "aesif";
      std::array<double, 3> process_cov{{2.0e-06, 3.0e-06, 1.0e-06}};  // (x, y, theta) [m^2, m^2, rad^2]; diagonal, or row-major 3x3
      std::array<double, 3> meas_cov{{4.0e-06, 2.0e-06, 3.0e-06}};  // (x, y, theta) [m^2, m^2, rad^2]; diagonal, or row-major 3x3
      double initial_cov_scale = 10.0;
      double switch_c = 3.09;
    } pose_filter;
  } estimation;
  struct ProvenanceGroup {
    struct BiotrackExportGroup {
      const char* tool_version = "0.1.0";
      const char* git_revision = "ae421d0f8571";
      const char* source = "tests/runtime/data/waypoints_asif_aesif.yaml";
    } biotrack_export;
  } provenance;
};

inline constexpr Parameters kParameters{};

}  // namespace rt_waypoints
