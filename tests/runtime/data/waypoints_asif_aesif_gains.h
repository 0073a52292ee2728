// biotrack deployment parameters, written by biotrack 0.1.0 (fdbd2c4be0c2)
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
    double mass = 9.0;  // robot mass [kg]
    double inertia = 0.31;  // moment of inertia about the vertical axis [kg m^2]
    double half_track = 0.25;  // half the distance between the wheels [m]
    double wheel_radius = 0.09;  // wheel radius [m]
    double torque_limit = 4.0;  // per-wheel torque saturation (.inf = none) [N m]
    std::array<double, 2> viscous_friction{{0.0, 0.0}};  // viscous friction of the forward speed and the turn rate the controller compensates (v' = ... - b_v v); the velocity filter's model has it [1/s]
    std::array<double, 2> accel_bias{{0.0, 0.0}};  // known constant acceleration bias the controller compensates (v' = ... + d_v: a slope, a pulling cable); the velocity filter's model has it [m/s^2, rad/s^2]
  } robot;
  struct ControllerGroup {
    struct KinematicGroup {
      const char* law = "bioinspired";  // bioinspired | backstepping
      double k1 = 1.4;  // gain on e1 (CB) or s1 (BB) in v_r [1/s]
      double k2 = 2.1;  // gain on e3 (CB) or s2 (BB) in w_r [1/s]
      double k3 = 2.9;  // gain on v_c e2 sinc(e3) in w_r [rad/m^2]
      struct Neuron1Group {
        double A = 3.5;  // shunting neuron 1 (on e1): passive decay rate [1/s]
        double B = 1.2;  // shunting neuron 1 (on e1): upper bound (the output stays in (-D, B)) [m]
        double D = 0.9;  // shunting neuron 1 (on e1): lower bound (the output stays in (-D, B)) [m]
      } neuron1;
      struct Neuron2Group {
        double A = 4.5;  // shunting neuron 2 (on e3, or e2 with neuron2_input: e2): passive decay rate [1/s]
        double B = 1.1;  // shunting neuron 2 (on e3, or e2 with neuron2_input: e2): upper bound (the output stays in (-D, B)) [rad (m on e2)]
        double D = 2.2;  // shunting neuron 2 (on e3, or e2 with neuron2_input: e2): lower bound (the output stays in (-D, B)) [rad (m on e2)]
      } neuron2;
      const char* neuron2_input = "e3";  // e3 | e2
      double ramp_time_constant = 0.5;  // time constant of the initial ramp of the desired speed (0 = none); default 0.5 for bioinspired, 0 for backstepping [s]
    } kinematic;
    struct DynamicGroup {
      const char* law = "bioinspired_smc";  // bioinspired_smc | smc
      double k4 = 2.0;  // BSMC gain on s4; k4 min(B4, D4) is the velocity margin [m/s^2] [1/s]
      double k5 = 2.5;  // BSMC gain on s5; k5 min(B5, D5) is the angular margin [rad/s^2] [1/s]
      struct Neuron4Group {
        double A = 7.0;  // shunting neuron 4 (on e4): passive decay rate [1/s]
        double B = 3.0;  // shunting neuron 4 (on e4): upper bound (the output stays in (-D, B)) [m/s]
        double D = 4.0;  // shunting neuron 4 (on e4): lower bound (the output stays in (-D, B)) [m/s]
      } neuron4;
      struct Neuron5Group {
        double A = 6.0;  // shunting neuron 5 (on e5): passive decay rate [1/s]
        double B = 4.5;  // shunting neuron 5 (on e5): upper bound (the output stays in (-D, B)) [rad/s]
        double D = 2.0;  // shunting neuron 5 (on e5): lower bound (the output stays in (-D, B)) [rad/s]
      } neuron5;
      double C4 = 2.0;  // SMC switching gain, linear channel [m/s^2]
      double C5 = 2.0;  // SMC switching gain, angular channel [rad/s^2]
      double phi4 = 1.0;  // SMC boundary-layer width on e4 [m/s]
      double phi5 = 1.0;  // SMC boundary-layer width on e5 [rad/s]
    } dynamic;
  } controller;
  double sample_time = 0.01;  // control period [s]
  const char* reference_derivative = "analytic";
  struct ReferenceGroup {
    const char* type = "waypoints";
    std::array<double, 8> points{{0.0, 0.0, 1.5, 0.5, 3.0, -0.5, 4.0, 1.0}};
    double speed = 0.6;
    const char* end = "stop";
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
      double switch_c = 4.0;
      double post_switch_c = 4.0;
    } velocity_filter;
    struct PoseFilterGroup {
      const char* type = "aesif";
      std::array<double, 3> process_cov{{2.0e-06, 3.0e-06, 1.0e-06}};  // (x, y, theta) [m^2, m^2, rad^2]; diagonal, or row-major 3x3
      std::array<double, 3> meas_cov{{4.0e-06, 2.0e-06, 3.0e-06}};  // (x, y, theta) [m^2, m^2, rad^2]; diagonal, or row-major 3x3
      double initial_cov_scale = 10.0;
      double switch_c = 4.0;
      double post_switch_c = 4.0;
      const char* input_uncertainty = "velocity_filter";
    } pose_filter;
  } estimation;
  struct ProvenanceGroup {
    struct BiotrackExportGroup {
      const char* tool_version = "0.1.0";
      const char* git_revision = "08823d4043e5";
      const char* source = "tests/runtime/data/waypoints_asif_aesif.yaml";
    } biotrack_export;
  } provenance;
};

inline constexpr Parameters kParameters{};

}  // namespace rt_waypoints
