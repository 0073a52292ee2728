# The README's identification chain: the task of configs/model/believed.yaml with what
# `biotrack fit-model` identified from a minute of the "real" robot's log
# (runs/chain/model/model.yaml of configs/model/real_robot.yaml, rounded to 3-4 digits): the
# controller's model (robot:, with the friction and bias it compensates; the plant falls back to
# it). configs/tune/chain_identified.yaml tunes gains on it, over the identified spread.
robot: {mass: 5.929, inertia: 0.1287, half_track: 1.0, wheel_radius: 0.5,
        viscous_friction: [0.362, 0.472], accel_bias: [0.269, -0.0911]}
reference: {type: figure_eight, center: [0.0, 0.0], size: [3.0, 2.0], angular_rate: 0.4, phase: 0.0}
initial_state: {x: 0.0, y: 0.0, theta: 0.0, v: 0.0, omega: 0.0}
controller:
  kinematic: {law: bioinspired, k1: 1.0, k2: 1.0, k3: 2.0, ramp_time_constant: 0.5}
  dynamic: {law: bioinspired_smc, k4: 1.0, k5: 1.0}
simulation: {mode: continuous, duration: 20.0, sample_time: 0.01}
