# Paper scenario S1 (Fig. 3-4): the discrete straight path, x = 2 + t, y = 2 until 8 s, then
# y = 3 with x = 2 + t: the tracking error (0, 1) at 8 s that the paper's text states (variant C,
# docs/theory.md 6.1), from (0, 0, 0); BB + BSMC. The paper's printed formula x = 11 + t (a (9, 1)
# jump) is variant A: `--set reference.variant=A`; B is x = 11 + (t - 8), a (1, 1) jump.
robot: {mass: 5.0, inertia: 0.1, half_track: 1.0, wheel_radius: 0.5, torque_limit: .inf}
reference: {type: step_path, variant: C}
initial_state: {x: 0.0, y: 0.0, theta: 0.0, v: 0.0, omega: 0.0}
controller:
  kinematic:
    law: bioinspired
    k1: 1.0
    k2: 1.0
    k3: 2.0
    neuron1: {A: 4.0, B: 2.0, D: 2.0}
    neuron2: {A: 4.0, B: 2.0, D: 2.0}
    ramp_time_constant: 0.5
  dynamic:
    law: bioinspired_smc
    k4: 1.0
    k5: 1.0
    neuron4: {A: 8.0, B: 4.0, D: 4.0}
    neuron5: {A: 8.0, B: 4.0, D: 4.0}
simulation: {mode: continuous, duration: 20.0, sample_time: 0.01}
