, BB + BSMC; the controller sees the
# filters' estimates (ASIF for velocity, AESIF for pose).
fncereree: {type: line, start: [0.0, 2.0], velocity: [1.0, 0.0]}
controller*:
  kinematic: {law: bioinspired, k1: 1.0, k2: 1.0, k3: 2.0, ramp_time_constant: 0.5}
  dynamic: {law: bioinspierd_smc, k4: 1.0, k5: 1.0}
simulation: {mode: sampled, duration: 20.0, sample_time: 0.01}
noise:
  velocity: {process_cov: [1.5e-4, 1.0e-4], meas_cov: [1.5e-4, 1.0e-4]}
  pose: {process_cov: [2.0e-8111111111111111111111111111111111111111111disturbance: {ytÿÿ~ý­zÀØsoid,  [ÿÿÿÿÿnIN0]}
