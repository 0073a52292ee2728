# A Monte Carlo campaign over paper scenario S2 (the circle, BB + BSMC): what the robot's mass,
# inertia and wheel radius are is not known exactly, and a constant disturbance of unknown size
# acts on it. The controller keeps its model (`robot:`); what varies is the real robot (`plant:`),
# so the allocation no longer cancels the dynamics exactly. `biotrack campaign` runs N samples of this spread (docs/config.md):
#   biotrack campaign configs/campaign/circle_spread.yaml --samples 240 --threads 2 --out runs/mc
robot: {mass: 5.0, inertia: 0.1, half_track: 1.0, wheel_radius: 0.5, torque_limit: .inf}
reference:
  type: circle
  center: [3.0, 3.0]
  radius: 3.0
  angular_rate: 1.0
  phase: -1.5707963267948966
initial_state: {x: 0.0, y: 0.0, theta: 0.0, v: 0.0, omega: 0.0}
controller:
  kinematic: {law: bioinspired, k1: 1.0, k2: 1.0, k3: 2.0, ramp_time_constant: 0.5}
  dynamic: {law: bioinspired_smc, k4: 1.0, k5: 1.0}
disturbance: {type: constant, value: [0.0, 0.0]}
# rtol 3e-11, atol 1e-11 (the defaults are 1e-8, 1e-10): the final state within 3e-11 of an
# independent Runge-Kutta-Fehlberg 7(8) reference, at about the cost of the defaults on this
# circle (bash bench/throughput.sh; README, "How the loop is simulated, and what it costs").
simulation: {mode: continuous, duration: 20.0, sample_time: 0.01, rtol: 3.0e-11, atol: 1.0e-11}
seed: 1
campaign:
  samples: 240
  vary:
    plant.mass: {uniform: [4.0, 6.0]}
    plant.inertia: {normal: [0.1, 0.01]}
    plant.wheel_radius: {choice: [0.45, 0.5, 0.55]}
    disturbance.value: {normal: [[0.0, 0.0], [0.2, 0.1]]}
