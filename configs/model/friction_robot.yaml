# A heavy robot with viscous friction, for the friction and bias of the controller's model:
# 28 kg, friction (0.8, 0.3) 1/s, a 2 m circle at 0.5 m/s sampled every 10 ms with the paper's noise,
# ASIF + AESIF filters in the loop, k4 = k5 = 10. As written, the controller's model (robot:) has the
# friction: its dynamic law compensates it and its velocity filter predicts with it. `--set
# robot.viscous_friction=[0,0]` gives the model without friction (the plant keeps it) for
# comparison: README, "Friction and bias in the controller's model".
robot: {mass: 28.0, inertia: 1.2, half_track: 0.3, wheel_radius: 0.1, viscous_friction: [0.8, 0.3]}
plant: {viscous_friction: [0.8, 0.3]}
reference: {type: circle, center: [0.0, 0.0], radius: 2.0, angular_rate: 0.25, phase: 0.0}
initial_state: {x: 2.0, y: 0.0, theta: 1.5707963267948966, v: 0.0, omega: 0.0}
controller:
  kinematic: {law: bioinspired, k1: 1.0, k2: 1.0, k3: 2.0, ramp_time_constant: 0.5}
  dynamic: {law: bioinspired_smc, k4: 10.0, k5: 10.0}
simulation: {mode: sampled, duration: 40.0, sample_time: 0.01}
noise:
  velocity: {process_cov: [1.5e-4, 1.0e-4], meas_cov: [1.5e-4, 1.0e-4]}
  pose: {process_cov: [2.0e-8, 2.0e-8, 1.0e-8], meas_cov: [2.0e-8, 2.0e-8, 1.0e-8]}
estimation:
  velocity_filter: {type: asif}
  pose_filter: {type: aesif}
seed: 1
