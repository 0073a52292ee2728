# Paper scenario S1 with the conventional pair as configs/paper/step_path_cb_smc.yaml, but with a
# boundary layer thin enough to chatter, as a figure of chattering SMC torques needs: with the
# torque held over a sample of h = 10 ms, the SMC's term C sat(e4 / phi) has the discrete
# multiplier 1 - C h / phi on e4 inside the layer, which leaves (-1, 1) for phi < C h / 2 = 0.01:
# below that the torque flips at every sample (phi = 1e-3: the increment changes sign at 999 of
# 999 samples over 10-20 s, phi = 0.0095 at all; phi = 0.0105 and the paper's printed sat(e4),
# phi = 1, at 5, where the smooth torque turns; between C h / 2 and C h it rings and decays).
#   biotrack simulate configs/paper/step_path_cb_smc_chattering.yaml --out runs/chattering
robot: {mass: 5.0, inertia: 0.1, half_track: 1.0, wheel_radius: 0.5, torque_limit: .inf}
reference: {type: step_path, variant: C}
initial_state: {x: 0.0, y: 0.0, theta: 0.0, v: 0.0, omega: 0.0}
controller:
  kinematic: {law: backstepping, k1: 2.0, k2: 2.0, k3: 2.0, ramp_time_constant: 0.0}
  dynamic: {law: smc, C4: 2.0, C5: 2.0, phi4: 1.0e-3, phi5: 1.0e-3}
simulation:
  mode: sampled
  duration: 20.0
  sample_time: 0.01
  reference_derivative: backward_difference
