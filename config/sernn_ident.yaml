# Parameters of the sernn_ident node (identifier of the arm's joint velocities),
# written by scripts/write_node_configs.py from sernn_ident/node_parameters.py.
# The defaults are the closed-loop identifier of the scenarios, with its signal
# scaling auto (any arm, any units; the thesis scenarios keep scaling none). The
# thesis's printed reading is preset_overrides '{network: single_layer}' (MRLS,
# gamma_min 0.7): with the pure law it diverged in every run measured.
# Start: ros_ws/install/sernn_ident/lib/sernn_ident/sernn_ident --ros-args --params-file config/sernn_ident.yaml
/**:
  ros__parameters:
    use_sim_time: true
    # identifier options: a preset name in config/presets/ or a YAML path
    preset: thesis_proposed
    # options that replace the preset's, as a YAML mapping in a string, e.g. "{network:
    # single_layer, estimator: srls}"
    preset_overrides: '{network: single_layer, estimator: srls, vff_gamma_min: 0.95, vff_signal: averaged, scaling: auto}'
    # signal scaling (sernn_ident.scaling): '' keeps the preset's, none, declared (from
    # output_range, input_range) or auto
    scaling: ''
    # scaling declared: [lo, hi] per joint velocity [rad/s], YAML, e.g. "[[-5, 5], [-5, 5],
    # [-5, 5]]"; '' keeps the preset's
    output_range: ''
    # scaling declared: [lo, hi] per joint effort [N m], YAML; '' keeps the preset's
    input_range: ''
    # initial weights: random (scale * N(0, 1) for A, B, C in that order, from
    # initial_weights_seed), zero, or the fixed sets I, II, III, or IV (random set of the
    # chapter-6 benchmarks, from initial_weights_seed)
    initial_weights: random
    # seed of the random initial weights
    initial_weights_seed: 0
    # standard deviation of the random initial weights
    initial_weights_scale: 0.1
    # a measured velocity beyond this bound [rad/s] is rejected
    max_abs_velocity: 50.0
    # an applied effort beyond this bound [N m] is rejected
    max_abs_effort: 5000.0
    # an update leaving any |weight| above this is undone (divergence)
    weight_limit: 1000000.0
    # an update leaving a covariance trace above this is undone (divergence)
    covariance_trace_limit: 1000000000000.0
    # vff_signal averaged: wall seconds at most to wait for y_des(k) while it can still come
    # (then without it, counted), and for a reference publisher before taking /joint_states
    reference_timeout: 5.0
    # period of /diagnostics [s, node clock: sim time with use_sim_time]
    diagnostics_period: 1.0
    # samples in the running RMS of the prediction error
    error_window: 100
    # if set, messages published per topic are written there (JSON) at exit; its folder must
    # exist
    statistics_file: ''
    # joint names of /joint_states in order (the sim's); they size the network (P = M = their
    # number); a message with other names is rejected
    joint_names: [joint_1, joint_2, joint_3]
