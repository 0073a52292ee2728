# Paper scenario S1 with the conventional pair, sampled as the authors' MATLAB probably ran it:
# v_r' and w_r' by backward difference (docs/theory.md 3.7 a), which turns speed jumps into the
# torque spikes the paper calls impractical: at t = 0 here, and at t = 8 s under variant A. The path after 8 s is the paper's
# text's, the error (0, 1) (variant C, as configs/paper/step_path_bb_bsmc.yaml); its printed
# x = 11 + t (variant A, `--set reference.variant=A`) adds a 9 m jump in x, and with it CB's
# 18 m/s jump in v_r at 8 s and its 2257 N m spike (5.47 N m here).
robot: {mass: 5.0, inertia: 0.1, half_track: 1.0, wheel_radius: 0.5, torque_limit: .inf}
reference: {type: step_path, variant: C}
initial_state: {x: 0.0, y: 0.0, theta: 0.0, v: 0.0, omega: 0.0}
controller:
  kinematic: {law: backstepping, k1: 2.0, k2: 2.0, k3: 2.0, ramp_time_constant: 0.0}
  dynamic: {law: smc, C4: 2.0, C5: 2.0, phi4: 1.0, phi5: 1.0}
simulation:
  mode: sampled
  duration: 20.0
  sample_time: 0.01
  reference_derivative: backward_difference
