# Paper scenario S4 with the conventional pair: backstepping + SMC (boundary layer phi = 1)
# under the same noise and filters, to compare torque smoothness with BSMC (claim C8).
reference: {type: line, start: [0.0, 2.0], velocity: [1.0, 0.0]}
controller:
  kinematic: {law: backstepping, k1: 2.0, k2: 2.0, k3: 2.0, ramp_time_constant: 0.0}
  dynamic: {law: smc, C4: 2.0, C5: 2.0, phi4: 1.0, phi5: 1.0}
simulation: {mode: sampled, duration: 20.0, sample_time: 0.01}
noise:
  velocity: {process_cov: [1.5e-4, 1.0e-4], meas_cov: [1.5e-4, 1.0e-4]}
  pose: {process_cov: [2.0e-8, 2.0e-8, 1.0e-8], meas_cov: [2.0e-8, 2.0e-8, 1.0e-8]}
estimation:
  # The paper's filters: switch at 3.09 sigma, the switch's boundary after it, the pose filter's
  # input taken as exact (biotrack's defaults differ, docs/theory.md 5.3 and 5.6).
  velocity_filter: {type: asif, switch_c: 3.09, post_switch_c: 0}
  pose_filter: {type: aesif, switch_c: 3.09, post_switch_c: 0, input_uncertainty: none}
seed: 1
