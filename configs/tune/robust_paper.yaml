# Robust tuning of the paper problem (configs/tune/paper.yaml): the same 13 BB/BSMC gains, ties,
# objective and hard constraints, over a spread of what the paper's robot does not know exactly.
# Every scenario runs on K = 4 sample configs drawn by the `campaign:` block (the real robot's
# mass, `plant.mass`, uniform on 4-6 kg while the controller keeps its 5 kg model `robot:`; a constant acceleration disturbance of normal per-channel value); the objective is the
# mean over the samples of each scenario's cost, and the torque and speed bounds hold on every
# sample. The disturbance spread (3 std = 0.6, 0.45) stays inside the stated disturbance bound
# [1, 1] the margins are checked against. The paper problem's disturbed-line scenario is replaced by this
# spread (a campaign's keys must exist in every scenario: `value` is a constant disturbance's).
# `biotrack tune configs/tune/robust_paper.yaml --out runs/tune_robust`.
base: ../paper/circle_bb_bsmc.yaml
scenarios:
  - name: step_path
    config: ../paper/step_path_bb_bsmc.yaml
    # 1 m of tracking tolerance, as in paper.yaml: the 9 m jump at 8 s is still being caught up
    # in the last quarter of the run.
    # Variant A, the 9 m jump, as in paper.yaml.
    set:
      reference.variant: A
      disturbance: {type: constant, value: [0.0, 0.0]}
      verification.tracking_tolerance: 1.0
  - name: circle
    set: {disturbance: {type: constant, value: [0.0, 0.0]}}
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
optimizer: {algorithm: auto, max_evaluations: 200, max_time: 30, seed: 1}
campaign:
  samples: 4
  statistic: mean
  vary:
    plant.mass: {uniform: [4.0, 6.0]}
    disturbance.value: {normal: [[0.0, 0.0], [0.2, 0.15]]}
