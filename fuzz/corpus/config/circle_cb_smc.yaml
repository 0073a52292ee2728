# Paper scenario S2 with the conventional pair: backstepping (k1 = k2 = k3 = 2) + SMC
# (C4 = C5 = 2, boundary layer phi = 1), no ramp: v_r(0) = k1 e1 + v_d = 9 m/s (claim C6).
robot: {mass: 5.0, inertia: 0.1, half_track: 1.0, wheel_radius: 0.5, torque_limit: .inf}
reference:
  type: circle
  center: [3.0, 3.0]
  radius: 3.0
  angular_rate: 1.0
  phase: -1.5707963267948966
initial_state: {x: 0.0, y: 0.0, theta: 0.0, v: 0.0, omega: 0.0}
controller:
  kinematic: {law: backstepping, k1: 2.0, k2: 2.0, k3: 2.0, ramp_time_constant: 0.0}
  dynamic: {law: smc, C4: 2.0, C5: 2.0, phi4: 1.0, phi5: 1.0}
simulation: {mode: continuous, duration: 20.0, sample_time: 0.01, rtol: 1.0e-8, atol: 1.0e-10}
