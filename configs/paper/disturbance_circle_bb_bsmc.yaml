# Paper scenario S3 (Fig. 7): the circle of configs/paper/circle_bb_bsmc.yaml under a disturbance.
# The paper gives no form; this is the sinusoid (0.5 sin t, 0.5 cos t) at acceleration level
# (docs/theory.md 6.3). `biotrack verify --claims` runs C17-C18 over five forms (sinusoids at
# 0.5, 1.5 and 3, constants at 0.5 and 1.5) for CB+SMC, BB+SMC and BB+BSMC at A = 8 and 2;
# scripts/paper_figures.py draws disturbance.png from this pair.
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
simulation: {mode: continuous, duration: 20.0, sample_time: 0.01, rtol: 3.0e-11, atol: 1.0e-11}
disturbance: {type: sinusoid, amplitude: [0.5, 0.5], frequency: [1.0, 1.0], phase: [0.0, 1.5707963267948966]}
