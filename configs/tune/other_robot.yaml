# A second robot for measuring the default strategy (bench/tuning_strategy.md): a heavier,
# narrower robot with small wheels on a figure eight and the discrete step path, 13 gains,
# wheel torques saturating at 6 N m and a bound of 4 N m that the paper's gains break.
# `biotrack tune configs/tune/other_robot.yaml --out runs/tune-other`.
base: ../paper/circle_bb_bsmc.yaml
scenarios:
  - name: figure_eight
    set:
      robot: {mass: 12.0, inertia: 0.4, half_track: 0.25, wheel_radius: 0.08, torque_limit: 6.0}
      reference: {type: figure_eight, center: [0.0, 0.0], size: [3.0, 2.0], angular_rate: 0.4, phase: 0.0}
  - name: step_path
    config: ../paper/step_path_bb_bsmc.yaml
    # 30 s and 1 m of tracking tolerance: after the path's 9 m jump at 8 s this robot is still
    # 3.5 m behind at 15 s without any disturbance, so over 20 s the last quarter would measure
    # the jump; over 30 s it measures the disturbance.
    set:
      robot: {mass: 12.0, inertia: 0.4, half_track: 0.25, wheel_radius: 0.08, torque_limit: 6.0}
      reference.variant: A  # the 9 m jump, as in paper.yaml
      simulation.duration: 30.0
      verification.tracking_tolerance: 1.0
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
  max_torque: 4.0
  disturbance_bound: [1.0, 1.0]
optimizer: {algorithm: auto, max_evaluations: 600, max_time: 45, seed: 1}
