# The README's identification chain, step "robust tuning over the identified spread": the gains for
# the figure eight on the identified robot (configs/model/identified.yaml), the cost the mean over
# K = 4 plants drawn from fit-model's campaign block (estimate, standard error), every constraint
# on every sample.
# `biotrack tune configs/tune/chain_identified.yaml --out runs/chain/tune-identified`.
base: ../model/identified.yaml
scenarios:
  - name: figure_eight
parameters:
  controller.kinematic.k1: [0.2, 5.0]
  controller.kinematic.k2: [0.2, 10.0]
  controller.kinematic.k3: [0.2, 10.0]
  controller.dynamic.k4: [0.2, 10.0]
  controller.dynamic.k5: [0.2, 10.0]
objective: {ise: {e1: 1.0, e2: 1.0, e3: 1.0}, torque_total_variation: 0.0, normalize: false}
constraints:
  max_linear_velocity: 3.5
  max_angular_velocity: 3.0
  max_torque: 20.0
optimizer: {algorithm: auto, max_evaluations: 120, max_time: 20, seed: 1}
campaign:
  samples: 4
  statistic: mean
  vary:  # pasted from runs/chain/model/model.yaml's campaign block (rounded)
    plant.mass: {normal: [5.929, 0.152]}
    plant.inertia: {normal: [0.1287, 0.00186]}
    plant.viscous_friction: {normal: [[0.362, 0.472], [0.0409, 0.0184]]}
    plant.accel_bias: {normal: [[0.269, -0.0911], [0.0477, 0.0123]]}
