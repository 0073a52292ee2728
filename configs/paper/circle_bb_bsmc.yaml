# Paper scenario S2 (Fig. 5-6): the circle x = 3 + 3 sin t, y = 3 - 3 cos t from (0, 0, 0),
# bioinspired backstepping + bioinspired sliding-mode torque law (docs/theory.md 6.2, 3.3, 3.6).
# BB's k2, k3, A2, B2, D2 are not in the paper: the project defaults of docs/theory.md 3.9.
robot: {mass: 5.0, inertia: 0.1, half_track: 1.0, wheel_radius: 0.5, torque_limit: .inf}
reference:
  type: circle
  center: [3.0, 3.0]
  radius: 3.0
  angular_rate: 1.0
  phase: -1.5707963267948966
initial_state: {x: 0.0, y: 0.0, theta: 0.0, v: 0.0, omega: 0.0}
controller:
  kinematic:
    law: bioinspired
    k1: 1.0
    k2: 1.0
    k3: 2.0
    neuron1: {A: 4.0, B: 2.0, D: 2.0}
    neuron2: {A: 4.0, B: 2.0, D: 2.0}
    neuron2_input: e3
    ramp_time_constant: 0.5
  dynamic:
    law: bioinspired_smc
    k4: 1.0
    k5: 1.0
    neuron4: {A: 8.0, B: 4.0, D: 4.0}
    neuron5: {A: 8.0, B: 4.0, D: 4.0}
# rtol 3e-11, atol 1e-11 (the defaults are 1e-8, 1e-10): the final state within 3e-11 of an
# independent Runge-Kutta-Fehlberg 7(8) reference, at about the cost of the defaults on this
# circle (bash bench/throughput.sh; README, "How the loop is simulated, and what it costs").
simulation: {mode: continuous, duration: 20.0, sample_time: 0.01, rtol: 3.0e-11, atol: 1.0e-11}
