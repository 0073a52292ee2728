# The "real" robot of the README's identification chain (biotrack fit-model). The controller
# believes the paper's robot (robot: m 5 kg, I 0.1 kg m^2); the robot it drives is heavier, has
# viscous friction and a constant acceleration bias (plant:), which the user does not know. A minute of the figure eight, sampled every 10 ms with the paper's noise and
# filters, writes velocity_log.csv for fit-model.
# `biotrack simulate configs/model/real_robot.yaml --out runs/chain/real`.
robot: {mass: 5.0, inertia: 0.1, half_track: 1.0, wheel_radius: 0.5}
plant: {mass: 6.0, inertia: 0.13, viscous_friction: [0.3, 0.5], accel_bias: [0.2, -0.1]}
reference: {type: figure_eight, center: [0.0, 0.0], size: [3.0, 2.0], angular_rate: 0.4, phase: 0.0}
initial_state: {x: 0.0, y: 0.0, theta: 0.0, v: 0.0, omega: 0.0}
controller:
  kinematic: {law: bioinspired, k1: 1.0, k2: 1.0, k3: 2.0, ramp_time_constant: 0.5}
  dynamic: {law: bioinspired_smc, k4: 1.0, k5: 1.0}
simulation: {mode: sampled, duration: 60.0, sample_time: 0.01}
noise:
  velocity: {process_cov: [1.5e-4, 1.0e-4], meas_cov: [1.5e-4, 1.0e-4]}
  pose: {process_cov: [2.0e-8, 2.0e-8, 1.0e-8], meas_cov: [2.0e-8, 2.0e-8, 1.0e-8]}
estimation:
  velocity_filter: {type: asif}
  pose_filter: {type: aesif}
seed: 1
