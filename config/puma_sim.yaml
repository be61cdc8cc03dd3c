# Defaults of the puma_sim node (the simulated PUMA arm).  Every parameter,
# its range and its thesis source: ros_ws/src/puma_sim/puma_sim/config.py.
# Run:  ros_ws/install/puma_sim/lib/puma_sim/puma_sim --ros-args --params-file config/puma_sim.yaml
puma_sim:
  ros__parameters:
    arm_model: puma3                # Appendix A 3-joint closed form (plant of ch. 7)
    joint_names: [joint_1, joint_2, joint_3]
    sample_time: 0.01               # Ts [s], section 2.8.1
    integrator: rk4                 # rk4 (default) | euler (thesis eq. 2.45-2.46)
    substeps: 0                     # steps per sample; 0 = rk4: 4, euler: 1 (the thesis)
    duration: 0.0                   # [s], 0 = run until stopped
    initial_position: [0.0, 0.0, 0.0]   # q(0) [rad]
    initial_velocity: [0.0, 0.0, 0.0]   # qd(0) [rad/s]
    velocity_noise_variance: 0.01   # sigma^2 [(rad/s)^2], eq. 2.47
    noise_seed: 1                   # -1 = from the clock (eq. 2.49)
    publish_position: false         # the thesis measures velocity only
    position_noise_variance: 0.0    # [rad^2]
    payload_mass: 0.0               # [kg]; 7.4.2: 2.3 kg at 3 s
    payload_pickup_time: 3.0        # [s], < 0 = never
    payload_release_time: -1.0      # [s], < 0 = never
    viscous_friction: [0.0, 0.0, 0.0]   # [N m s/rad]
    coulomb_friction: [0.0, 0.0, 0.0]   # [N m]
    disturbance_torque: [0.0, 0.0, 0.0] # [N m]
    disturbance_start_time: 0.0     # [s]
    disturbance_end_time: -1.0      # [s], < 0 = never
    effort_limit: [97.6, 186.4, 89.4]   # [N m], PUMA 560 peak torques (not in the thesis)
    mode: lockstep                  # lockstep | realtime
    speed_factor: 1.0               # realtime: sim seconds per wall second
    command_timeout: 0.5            # realtime: [s] wall without a command -> safe stop
    safe_stop: brake                # brake (qd = 0, q held) | zero_torque
    min_state_subscribers: 1        # lockstep: wait for this many /joint_states subscribers
    startup_timeout: 20.0           # lockstep: [s] wall, then state 0 anyway; 0 = wait forever
    diagnostics_period: 1.0         # [s] (realtime: wall, lockstep: sim time)
    statistics_file: ''           # if set: messages published per topic, JSON, written at exit
