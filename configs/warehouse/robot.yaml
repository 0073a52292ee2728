# A warehouse robot whose controller and filters assume its datasheet (28 kg, 1.4 kg m^2, no
# friction) while the robot on the floor is 10 % heavier with viscous friction (`plant:`): the
# velocity filter predicts with the datasheet, so it trusts a model that is wrong. 40 s of a
# figure eight at 0.6 m/s peak, sampled at 100 Hz, KF + EKF on noisy wheel odometry and pose.
# configs/tune/warehouse_gains.yaml tunes its gains alone, warehouse_joint.yaml its gains and
# filters together.
robot: {mass: 28.0, inertia: 1.4, half_track: 0.25, wheel_radius: 0.1, torque_limit: 20.0}
plant: {mass: 30.8, inertia: 1.54, viscous_friction: [0.4, 0.4]}
reference: {type: figure_eight, center: [0.0, 0.0], size: [3.0, 2.0], angular_rate: 0.2, phase: 0.0}
initial_state: {x: 0.0, y: 0.0, theta: 0.0, v: 0.0, omega: 0.0}
controller:
  kinematic: {law: bioinspired, k1: 1.0, k2: 1.0, k3: 2.0, ramp_time_constant: 0.5}
  dynamic: {law: bioinspired_smc, k4: 1.0, k5: 1.0}
simulation: {mode: sampled, duration: 40.0, sample_time: 0.01}
noise:
  velocity: {process_cov: [1.0e-6, 1.0e-6], meas_cov: [4.0e-4, 4.0e-4]}
  pose: {process_cov: [2.0e-8, 2.0e-8, 1.0e-8], meas_cov: [1.0e-4, 1.0e-4, 4.0e-4]}
estimation:
  velocity_filter: {type: kf}
  pose_filter: {type: ekf}
verification: {tracking_tolerance: 0.2}
seed: 1
