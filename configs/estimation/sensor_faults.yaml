# Sensor faults with an end (faults[].kind: measurement_bias, dropout, stuck, outliers) on the
# line of configs/paper/estimation_normal_asif_aesif.yaml: the odometry reads v 0.1 m/s high from
# 4 s to 7 s, the pose sensor delivers nothing from 9 s to 10 s and is stuck from 12 s to 12.5 s,
# and the odometry spikes by +-0.3 m/s, +-0.3 rad/s on 2 % of its samples from 15 s to 19 s.
# trajectory.csv records what the sensors reported (v_meas .. theta_meas; nan where they
# delivered nothing) beside the true state. The README's table runs it with ASIF+AESIF and
# KF+UKF.
reference: {type: line, start: [0.0, 2.0], velocity: [1.0, 0.0]}
initial_state: {x: 0.0, y: 0.0, theta: 0.0, v: 0.0, omega: 0.0}
controller:
  kinematic: {law: bioinspired, k1: 1.0, k2: 1.0, k3: 2.0, ramp_time_constant: 0.5}
  dynamic: {law: bioinspired_smc, k4: 1.0, k5: 1.0}
simulation: {mode: sampled, duration: 20.0, sample_time: 0.01}
noise:
  velocity: {process_cov: [1.5e-4, 1.0e-4], meas_cov: [1.5e-4, 1.0e-4]}
  pose: {process_cov: [2.0e-8, 2.0e-8, 1.0e-8], meas_cov: [2.0e-8, 2.0e-8, 1.0e-8]}
estimation:
  velocity_filter: {type: asif}
  pose_filter: {type: aesif}
faults:
  - {at: 4.0, until: 7.0, model: velocity, kind: measurement_bias, bias: [0.1, 0.0]}
  - {at: 9.0, until: 10.0, model: pose, kind: dropout}
  - {at: 12.0, until: 12.5, model: pose, kind: stuck}
  - {at: 15.0, until: 19.0, model: velocity, kind: outliers, size: [0.3, 0.3], rate: 0.02}
seed: 1
