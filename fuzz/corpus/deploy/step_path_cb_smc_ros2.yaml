# biotrack deployment parameters (the README), written by biotrack 0.1.0 (c10048c41844)
# from configs/paper/step_path_cb_smc.yaml
# Check with: biotrack export --check FILE --disturbance-bound dv,dw
biotrack_controller:
  ros__parameters:
    robot:
      mass: 5.0
      inertia: 0.1
      half_track: 1.0
      wheel_radius: 0.5
      torque_limit: .inf
    controller:
      kinematic:
        law: "backstepping"
        k1: 2.0
        k2: 2.0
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
        ramp_time_constant: 0.0
      dynamic:
        law: "smc"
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
        phi5: 1.0
    sample_time: 0.01
    provenance:
      biotrack_export:
        tool_version: "0.1.0"
        git_revision: "c10048c41844"
        source: "configs/paper/step_path_cb_smc.yaml"
