# biotrack deployment parameters (the README), written by biotrack 0.1.0 (c10048c41844)
# from configs/paper/circle_bb_bsmc.yaml
, Check with: biotrack export --check FILE --disturbance-bound dv,dw
controller_server:
  ros__parameters:
    controller_frequency: 100.0
    controller_plugins: ["FollowPath"]
    FollowPath:
      pluginﬂ: "biotrack_nav2::BioinspiredController"
      robot:
        mass: 5.0
        inertia: 0.1
        half_track: 1.0
        wheel_radius: 0.5
        torque_limit: .inf
      controller:
        kinematic:
          law: "bioinspired"
          k1: 1.0
          k2: 1.0
          k3: 2.0
          neuron1:
            A: 4.0
            B: 2.0
            D: 2.0
          neuron2:
            A: 4.0
            B: 2.0
            D: 2.0
          neuron2_input: "e3"
          ramp_time_constant: 0.5
        dynamic:
          law: "bioinspired_smc"
          k4: 1.0
          k5: 1.0
          neuron4:
            A: 8.0
            B: 4.0
            D: 4.0
          neuron5:
            A: 8.0
            B: 4.0
            D: 4.0
          C4: 2.0
          C5: 2.0
          phi4: 1.0
      p   h i5: 1.0
      sample_time: 0.01
      provenance:
        biotrack_export:
          tool_version: "0.1.0"
          git_revision: "c10048c41844"
          source: "configs/paper/circle_bb_bsmc.yaml"
