# Defaults of the puma_sim node (the simulated PUMA arm), written by
# scripts/write_node_configs.py from puma_sim/config.py parameter_specs().
# Start: ros_ws/install/puma_sim/lib/puma_sim/puma_sim --ros-args --params-file config/puma_sim.yaml
/**:
  ros__parameters:
    # arm: 'puma3' = the 3-joint closed form of thesis Appendix A (plant of ch. 7); 'puma600'
    # = the six-joint PUMA 600 of chapter 2 (tables 2.2-2.4); 'urdf' = the URDF of
    # robot_description or urdf_path; or a robot of example-robot-data
    # (requirements/arms.txt): ur3, ur5, ur10, panda, xarm7, z1, kinova
    arm_model: puma3
    # arm_model 'urdf': the URDF XML (fixed base; non-revolute joints are locked)
    robot_description: ''
    # arm_model 'urdf' without robot_description: path of a URDF file
    urdf_path: ''
    # URDF arms: comma-separated joints to lock at their neutral position, besides the non-
    # revolute ones (gripper fingers)
    locked_joints: ''
    # URDF arms: link whose origin carries the payload; '' = the link fixed to the last joint
    # farthest from it (flange / tool frame)
    payload_link: ''
    # joint names in command/state order, one per joint, unique
    joint_names: [joint_1, joint_2, joint_3]
    # sample period Ts [s] (thesis 2.8.1: 0.01)
    sample_time: 0.01
    # 'rk4' = classical Runge-Kutta 4 with substeps (default, accurate); 'euler' = the
    # thesis's eq. 2.45-2.46
    integrator: rk4
    # integrator steps per sample period; 0 = the integrator's default (rk4: 4; euler: 1, i.e.
    # exactly eq. 2.45-2.46 on Ts)
    substeps: 0
    # simulated time [s] after which the node stops (0 = forever)
    duration: 0.0
    # q(0) [rad], 1 or n values
    initial_position: [0.0, 0.0, 0.0]
    # qd(0) [rad/s], 1 or n values
    initial_velocity: [0.0, 0.0, 0.0]
    # variance of the white Gaussian velocity measurement noise [(rad/s)^2] (eq. 2.47: 0.01);
    # may change at run time
    velocity_noise_variance: 0.01
    # seed of the measurement noise; -1 = from the clock as eq. 2.49 (hour*10000 + minute*100
    # + second)
    noise_seed: 1
    # also publish a measured position (encoders); the thesis measures velocity only
    publish_position: false
    # variance of the position measurement noise [rad^2]; may change at run time
    position_noise_variance: 0.0
    # payload [kg] (7.4.2: 2.3 kg); 3-joint arm: point mass at link frame 3 origin (added to
    # m3 as Appendix A does); 6-joint arm: at link frame 6 origin
    payload_mass: 0.0
    # time [s] the payload is picked up (sample round(t/Ts); 7.4.2: 3 s, 5.4.6: 8 s); < 0 =
    # never
    payload_pickup_time: 3.0
    # time [s] the payload is released (after the pick-up); < 0 = never
    payload_release_time: -1.0
    # viscous friction coefficients [N m s/rad], 1 or n values (URDF: damping)
    viscous_friction: [0.0, 0.0, 0.0]
    # Coulomb friction torques [N m] (tau_f = -F sign(qd)), 1 or n values (URDF: friction)
    coulomb_friction: [0.0, 0.0, 0.0]
    # 'implicit' = damping and Coulomb friction as a backward-Euler velocity update after each
    # integration step, friction set-valued (stable for any damping; docs/arm_model.md);
    # 'explicit' = inside the integrator's acceleration (unstable when damping / inertia is
    # large: xArm7, Z1); the same without friction
    friction_integration: implicit
    # external disturbance torque [N m] added at the joints, 1 or n values
    disturbance_torque: [0.0, 0.0, 0.0]
    # disturbance on from this time [s]
    disturbance_start_time: 0.0
    # disturbance off from this time [s]; < 0 = never
    disturbance_end_time: -1.0
    # actuator torque limits [N m], commands are saturated to +-limit and counted (default:
    # URDF effort; PUMAs: PUMA 560 peak torques, the thesis gives none), 1 or n values
    effort_limit: [97.6, 186.4, 89.4]
    # actuator model (beyond the thesis; docs/arm_model.md section 3): the joint receives the
    # saturated command through a first-order lag of actuator_bandwidth with the rate limit;
    # off = the thesis, the command acts at once
    actuator_model: false
    # actuator_model: torque bandwidth f_b [Hz] per joint (lag T = 1/(2 pi f_b)); 0 = no lag,
    # 1 or n values
    actuator_bandwidth: [20.0, 20.0, 20.0]
    # actuator_model: torque rate limit [N m/s] per joint; 0 = from the joint's limit:
    # effort_limit / actuator_slew_time; 1 or n values
    actuator_rate_limit: [0.0, 0.0, 0.0]
    # actuator_model: time [s] from 0 to the effort limit at the rate limit, for joints whose
    # actuator_rate_limit is 0; 0 = no rate limit there
    actuator_slew_time: 0.05
    # 'lockstep' = publish state k, wait for the command u(k), step (deterministic);
    # 'realtime' = step on a wall-clock timer, zero-order hold
    mode: lockstep
    # realtime: simulated seconds per wall second
    speed_factor: 1.0
    # realtime: samples between the state a command answers and the period it acts over
    # (puma_sim.command_latch): 1 = the command computed from state k acts from sample k+1 on
    # (a real robot; default); 0 = it acts over k -> k+1, the period it arrived in (no delay;
    # not causal)
    command_delay: 1
    # realtime: sim time [s] without a valid command (the last one held) before the safe stop;
    # wall time command_timeout / speed_factor
    command_timeout: 0.05
    # realtime safe stop: 'brake' = joint brakes engaged (qd = 0, q held, as the PUMA's power-
    # off brakes); 'zero_torque' = commanded torque 0
    safe_stop: brake
    # subscribers to the state topic to wait for before publishing state 0 (realtime: and
    # starting the clock)
    min_state_subscribers: 1
    # subscribers to the ground-truth and clock topics to wait for as well (1 when a recorder
    # records the run)
    min_truth_subscribers: 0
    # wall time [s] to wait for min_state_subscribers and a command publisher before
    # publishing state 0 anyway (with a warning); 0 = wait forever
    startup_timeout: 20.0
    # period [s] of /diagnostics (realtime: wall time; lockstep: sim time)
    diagnostics_period: 1.0
    # if set, messages published per topic are written there (JSON) at exit; its folder must
    # exist
    statistics_file: ''
