# The velocity filter's boundary after a switch (estimation.velocity_filter.post_switch_c): the
# line of configs/paper/estimation_normal_asif_aesif.yaml with process noise a hundredth of the
# measurement noise (W = N / 100) and a fault in the velocity filter's model, x_k = 1.5 x_(k-1)
# + ..., from 8 s to 14 s (faults[].until). The README's table runs it with the defaults
# (switch_c 4, post_switch_c 4), with the paper's ASIF (3.09, 0), and with a KF that does not
# know the fault.
reference: {type: line, start: [0.0, 2.0], velocity: [1.0, 0.0]}
initial_state: {x: 0.0, y: 0.0, theta: 0.0, v: 0.0, omega: 0.0}
controller:
  kinematic: {law: bioinspired, k1: 1.0, k2: 1.0, k3: 2.0, ramp_time_constant: 0.5}
  dynamic: {law: bioinspired_smc, k4: 1.0, k5: 1.0}
simulation: {mode: sampled, duration: 20.0, sample_time: 0.01}
noise:
  velocity: {process_cov: [1.5e-6, 1.0e-6], meas_cov: [1.5e-4, 1.0e-4]}
  pose: {process_cov: [2.0e-8, 2.0e-8, 1.0e-8], meas_cov: [2.0e-8, 2.0e-8, 1.0e-8]}
estimation:
  velocity_filter: {type: asif}
  pose_filter: {type: aesif}
faults:
  - {at: 8.0, until: 14.0, model: velocity, kind: state_scale, factors: [1.5, 1.5]}
seed: 1
