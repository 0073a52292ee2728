# The README's identification chain, step "tune on the believed model": the BB/BSMC gains for
# the figure eight on the paper's robot as the user believes it (configs/model/believed.yaml).
# `biotrack tune configs/tune/chain_believed.yaml --out runs/chain/tune-believed`.
base: ../model/believed.yaml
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
