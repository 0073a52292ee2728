# Paper scenario S5 (Tables 1-2, docs/theory.md 6.5), normal case, ASIF (velocity) + AESIF (pose): the line x = t, y = 2
# from (0, 0, 0) (docs/theory.md 6.4), sampled every 10 ms, BB + BSMC, the noise of docs/theory.md 5.8 (the
# filters assume the same covariances), the filters in the loop.
# biotrack paper-tables runs this file over many seeds.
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
  # The paper's filters: switch at 3.09 sigma, the switch's boundary after it, the pose filter's
  # input taken as exact (biotrack's defaults differ, docs/theory.md 5.3 and 5.6).
  velocity_filter: {type: asif, switch_c: 3.09, post_switch_c: 0}
  pose_filter: {type: aesif, switch_c: 3.09, post_switch_c: 0, input_uncertainty: none}
faults: []
seed: 1
