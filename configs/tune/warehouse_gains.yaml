# The warehouse robot (configs/warehouse/robot.yaml: the controller and its filters assume the
# datasheet, the robot is 10 % heavier with friction), its gains tuned alone: 7 gains, two 40 s
# tasks, each candidate scored on the true tracking error over 4 noise seeds held fixed across
# candidates, the result re-scored on 8 fresh seeds. warehouse_joint.yaml tunes the same gains
# and the filters' process covariance scales together (README, "Tuning the controller and its
# filters together").
# `biotrack tune configs/tune/warehouse_gains.yaml --out runs/tune-warehouse-gains`.
base: ../warehouse/robot.yaml
scenarios:
  - name: figure_eight
  - name: circle
    set:
      reference: {type: circle, center: [0.0, 0.0], radius: 2.0, angular_rate: 0.25, phase: 0.0}
      initial_state: {x: 2.0, y: 0.0, theta: 1.5707963267948966, v: 0.0, omega: 0.0}
parameters:
  controller.kinematic.k1: [0.2, 10.0]
  controller.kinematic.k2: [0.2, 10.0]
  controller.kinematic.k3: [0.2, 10.0]
  controller.dynamic.k4: [0.2, 20.0]
  controller.dynamic.k5: [0.2, 20.0]
  controller.dynamic.neuron4.B: [0.5, 10.0]
  controller.dynamic.neuron5.B: [0.5, 10.0]
tie:
  controller.dynamic.neuron4.D: controller.dynamic.neuron4.B
  controller.dynamic.neuron5.D: controller.dynamic.neuron5.B
objective: {ise: {e1: 1.0, e2: 1.0, e3: 0.1}}
constraints:
  max_linear_velocity: 1.5
  max_angular_velocity: 2.0
  max_torque: 15.0
  disturbance_bound: [0.3, 0.3]
noise_seeds: 4
rescore_seeds: 8
optimizer: {algorithm: auto, max_evaluations: 400, seed: 1}
