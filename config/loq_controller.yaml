# Parameters of the loq_controller node (written by scripts/write_controller_config.py
# from the 'default' preset; every parameter: loq_controller/controller.py ControllerConfig).
# Start: ros_ws/install/loq_controller/lib/loq_controller/loq_controller \
#            --ros-args --params-file config/loq_controller.yaml
loq_controller:
  ros__parameters:
    use_sim_time: true
    preset: default              # default | thesis (the pure law of eq. 7.4, every extension off)
    # The start-up measures (startup, supervisor, dither, torque_rate_limit, ...) take
    # their values from the preset; set any of them here to override it.
    reference_file: ''           # YAML with a 'reference:' mapping (a scenario file); '' = hold q0
    snapshot_timeout: 5.0        # [s wall] wait for the snapshot of the current sample
    max_snapshot_age: 10         # [samples] oldest snapshot used when the current one is late
    oracle_sim_params_file: ''   # mode computed_torque: the puma_sim params file
    statistics_file: ''          # if set: messages published per topic, JSON, written at exit
    diagnostics_period: 1.0      # [s, node clock]
    mode: loq
    n_joints: 3
    Ts: 0.01
    q0: [0.0, 0.0, 0.0]
    activation_a: 1.0
    activation_b: 3.0
    position_source: integrated
    Q: [1.0, 1.0, 1.0]
    R: [1.0e-06, 1.0e-06, 1.0e-06]
    rho: [20.0, 20.0, 20.0]
    torque_limit: [97.6, 186.4, 89.4]
    pd_kp: [3000.0, 6000.0, 300.0]
    pd_kd: [100.0, 200.0, 3.0]
    pd_ki: [0.0, 0.0, 0.0]
    ct_kp: [400.0, 400.0, 400.0]
    ct_kd: [40.0, 40.0, 40.0]
