# The README's identification chain: the task (20 s of the figure eight) with the robot the
# user believes they have, the paper's (m 5 kg, I 0.1 kg m^2, no friction, no bias), as the
# controller's model and as the plant. configs/tune/chain_believed.yaml tunes gains on it.
robot: {mass: 5.0, inertia: 0.1, half_track: 1.0, wheel_radius: 0.5}
reference: {type: figure_eight, center: [0.0, 0.0], size: [3.0, 2.0], angular_rate: 0.4, phase: 0.0}
initial_state: {x: 0.0, y: 0.0, theta: 0.0, v: 0.0, omega: 0.0}
controller:
  kinematic: {law: bioinspired, k1: 1.0, k2: 1.0, k3: 2.0, ramp_time_constant: 0.5}
  dynamic: {law: bioinspired_smc, k4: 1.0, k5: 1.0}
simulation: {mode: continuous, duration: 20.0, sample_time: 0.01}
