robot: {mass: 9.0, inertia: 0.31, half_track: 0.25, wheel_radius: 0.09, torque_limit: 4.0}
reference: {type: waypoints, points: [[0.0, 0.0], [1.5, 0.5], [3.0, -0.5], [4.0, 1.0]], speed: 0.6}
initial_state: {x: 0.1, y: -0.1, theta: 0.3, v: 0.0, omega: 0.0}
controller:
  kinematic: {law: bioinspired, k1: 1.4, k2: 2.1, k3: 2.9, neuron1: {A: 3.5, B: 1.2, D: 0.9}, neuron2: {A: 4.5, B: 1.1, D: 2.2}}
  dynamic: {law: bioinspired_smc, k4: 2.0, k5: 2.5, neuron4: {A: 7.0, B: 3.0, D: 4.0}, neuron5: {A: 6.0, B: 4.5, D: 2.0}}
simulation: {mode: sampled, duration: 3.0, sample_time: 0.01}
noise:
  velocity: {process_cov: [2.0e-4, 1.0e-4], meas_cov: [3.0e-4, 2.0e-4]}
  pose: {process_cov: [2.0e-6, 3.0e-6, 1.0e-6], meas_cov: [4.0e-6, 2.0e-6, 3.0e-6]}
estimation:
  velocity_filter: {type: asif}
  pose_filter: {type: aesif}
seed: 5
