# Parameters of the loq_controller node, written by scripts/write_node_configs.py
# from loq_controller/parameters.py and the 'default' preset: nothing per arm
# but n_joints, torque_limit and q0 (the start-up, safe law and dither come from
# the controller's own measurements; docs/results/arms.md). The other start-up
# measures (startup, supervisor, torque_rate_limit, ...) take their values from
# the preset; set any of them here to override it. The thesis scenarios use
# preset puma3 (the start-up PD tuned by hand for the PUMA 3).
# Start: ros_ws/install/loq_controller/lib/loq_controller/loq_controller --ros-args --params-file config/loq_controller.yaml
/**:
  ros__parameters:
    use_sim_time: true
    # controller preset: default (nothing per arm: the probed start-up, safe law and dither
    # from the controller's own measurements; with the identifier's scaling auto), puma3 (the
    # start-up PD tuned by hand for the thesis's PUMA 3), thesis (the pure law of eq. 7.4) or
    # any_arm (= default)
    preset: default
    # YAML file with a "reference:" mapping (a scenario file works); empty: hold the initial
    # position
    reference_file: ''
    # wall-clock seconds to wait for the snapshot of the current sample
    snapshot_timeout: 5.0
    # oldest snapshot [samples] used when the current one is late
    max_snapshot_age: 10
    # loop_mode realtime: how long u(k) waits for state k's own snapshot before it uses the
    # previous one, as a fraction of the period between states on the wall clock (measured);
    # 0: no wait (at 100 Hz beside a CPU hog a wait of 0.4 missed a median of 48 deadlines in
    # 1000, against 14)
    snapshot_wait: 0.0
    # loop_mode realtime: on (when u(k) was sent without state k's own snapshot and that
    # snapshot arrives within revision_window, u(k) is computed again with it and sent with
    # the same stamp; the sim applies it if it comes before its latch), off, or auto (on when
    # this process runs at a real-time priority, SERNN_THREAD_PRIORITY: at normal priority
    # beside a CPU hog the extra millisecond a sample cost more than it gained)
    command_revision: auto
    # command_revision: the latest a revision is sent, as a fraction of the period between
    # states (wall clock) after the receipt of state k; never once state k+1 is there
    revision_window: 0.6
    # the sim's mode: lockstep (each state waits for its own snapshot, every state answered);
    # realtime (the own snapshot if there within snapshot_wait, else the newest no older than
    # max_snapshot_age; only the newest state answered, delay_compensation auto = predict)
    loop_mode: lockstep
    # mode computed_torque: the puma_sim params file whose model the oracle reads (payload
    # events included)
    oracle_sim_params_file: ''
    # if set, messages published per topic are written there (JSON) at exit; its folder must
    # exist
    statistics_file: ''
    # period of /diagnostics [s, node clock: sim time with use_sim_time]
    diagnostics_period: 1.0
    # a measured velocity beyond this bound [rad/s] is rejected
    max_abs_velocity: 50.0
    # loq (the LOQ law, eq. 7.4), pd (fixed gains, no model) or computed_torque (oracle: the
    # true arm model)
    mode: loq
    # P = M, joints controlled
    n_joints: 3
    # sampling period [s]
    Ts: 0.01
    # known initial (rest) position Y(0) the integrator starts from [rad]
    q0: [0.0, 0.0, 0.0]
    # slope a of g (must equal the identifier's)
    activation_a: 1.0
    # saturation b of g (must equal the identifier's)
    activation_b: 3.0
    # diagonal of the tracking weight Q of eq. 7.1 (positive definite); may change at run time
    Q: [1.0, 1.0, 1.0]
    # diagonal of the effort weight R of eq. 7.1 [1/(N m)^2]; may change at run time
    R: [1.0e-06, 1.0e-06, 1.0e-06]
    # position-over-velocity weight rho of eq. 7.1 [1/s]; may change at run time
    rho: [30.0, 30.0, 30.0]
    # actuator limit per joint [N m] (the simulator's)
    torque_limit: [97.6, 186.4, 89.4]
    # integrated: Y(k) from the measured velocity (eq. 2.48, the thesis); measured: the
    # encoder reading (beyond the thesis)
    position_source: integrated
    # PD proportional gains [N m/rad] (mode pd; the safe law with safe_law fixed); 0 with
    # startup_law probed: from the probe
    pd_kp: [0.0, 0.0, 0.0]
    # PD derivative gains [N m s/rad] (mode pd; the safe law with safe_law fixed); 0 with
    # startup_law probed: from the probe
    pd_kd: [0.0, 0.0, 0.0]
    # safe law / PD integral gains [N m/(rad s)]
    pd_ki: [0.0, 0.0, 0.0]
    # fixed: the start-up law is the safe law's PD; probed: a probe sized from the torque
    # limits measures each joint's input gain and sets the start-up (and safe) PD gains
    startup_law: probed
    # startup_law probed, after the probe: the command departs from the safe law by at most
    # probe inertia x this / Ts per joint, i.e. this much more velocity change per sample
    # [rad/s]; 0 = off
    probe_velocity_step: 1.0
    # computed-torque outer loop stiffness [1/s^2]
    ct_kp: [400.0, 400.0, 400.0]
    # computed-torque outer loop damping [1/s]
    ct_kd: [40.0, 40.0, 40.0]
    # fixed part of the standard deviation of a Gaussian PE dither added to the torque [N m]
    dither_amplitude: [0.0, 0.0, 0.0]
    # identified part of it: the velocity change per sample [rad/s] it causes through the
    # identified model (m / Ts times it)
    dither_velocity: [0.005, 0.005, 0.005]
