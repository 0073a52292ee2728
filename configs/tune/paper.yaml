# The default tuning problem on the paper's robot (m = 5 kg, I = 0.1 kg m^2, l = 1 m, r = 0.5 m):
# the 13 BB/BSMC gains over three scenarios, with a per-wheel torque bound, speed bounds that
# forbid a jump in the commanded speed, and the BSMC margin k4 min(B4, D4) > delta4 (docs/theory.md 4.3)
# over a stated disturbance bound. `biotrack tune configs/tune/paper.yaml --out runs/tune`.
base: ../paper/circle_bb_bsmc.yaml
scenarios:
  # The step path jumps 9 m at t = 8 s: under the bound's constant corners the speed bounds below
  # leave it catching up into the last quarter of the run (measured 0.2-0.5 m for the tuned gains),
  # so this problem asks that it be within 1 m there; the other scenarios keep the default 0.1 m
  # (`biotrack verify` reads the tolerance from the config).
  # It is the paper's printed x = 11 + t (variant A), the harder of the path's readings: the
  # paper's text's (0, 1) error (variant C, the scenario config's own) has no jump in x.
  - name: step_path
    config: ../paper/step_path_bb_bsmc.yaml
    set: {reference.variant: A, verification.tracking_tolerance: 1.0}
  - {name: circle}
  - name: disturbed_line
    set:
      reference: {type: line, start: [0.0, 1.0], velocity: [1.0, 0.0]}
      disturbance: {type: sinusoid, amplitude: [0.5, 0.3], frequency: [1.0, 2.0]}
parameters:
  controller.kinematic.k1: [0.2, 5.0]
  controller.kinematic.k2: [0.2, 10.0]
  controller.kinematic.k3: [0.2, 10.0]
  controller.kinematic.neuron1.A: [0.5, 20.0]
  controller.kinematic.neuron1.B: [0.5, 10.0]
  controller.kinematic.neuron2.A: [0.5, 20.0]
  controller.kinematic.neuron2.B: [0.5, 10.0]
  controller.dynamic.k4: [0.2, 10.0]
  controller.dynamic.k5: [0.2, 10.0]
  controller.dynamic.neuron4.A: [0.5, 30.0]
  controller.dynamic.neuron4.B: [0.5, 10.0]
  controller.dynamic.neuron5.A: [0.5, 30.0]
  controller.dynamic.neuron5.B: [0.5, 10.0]
tie:
  controller.kinematic.neuron1.D: controller.kinematic.neuron1.B
  controller.kinematic.neuron2.D: controller.kinematic.neuron2.B
  controller.dynamic.neuron4.D: controller.dynamic.neuron4.B
  controller.dynamic.neuron5.D: controller.dynamic.neuron5.B
objective: {ise: {e1: 1.0, e2: 1.0, e3: 1.0}, torque_total_variation: 0.0, normalize: false}
constraints:
  max_linear_velocity: 3.5
  max_angular_velocity: 3.0
  max_torque: 20.0
  disturbance_bound: [1.0, 1.0]
  conditions: ["k5*B5 > 1.2*delta5"]
optimizer: {algorithm: auto, max_evaluations: 600, max_time: 45, seed: 1}
