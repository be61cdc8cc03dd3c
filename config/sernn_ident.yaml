# Parameters of the sernn_ident node (identifier of the arm's joint velocities).
# Start: ros_ws/install/sernn_ident/lib/sernn_ident/sernn_ident --ros-args --params-file config/sernn_ident.yaml
sernn_ident:
  ros__parameters:
    use_sim_time: true
    preset: thesis_proposed      # config/presets/<name>.yaml, or a path to a preset YAML
    # The closed-loop identifier of the scenarios: the single-layer net of eq. 7.2
    # (A, B, C: what the LOQ law needs), SRLS, VFF floored at 0.95, with the averaged
    # signal of eq. 7.6 (y_des from /loq_controller/reference). The thesis's printed
    # reading is '{network: single_layer}' (MRLS, gamma_min 0.7): with the pure law it
    # diverged in every run measured (docs/results/chapter7.md).
    preset_overrides: '{network: single_layer, estimator: srls, vff_gamma_min: 0.95, vff_signal: averaged}'
    scaling: ''                  # '' = the preset's | none | declared | auto (sernn_ident.scaling)
    output_range: ''             # declared: [[lo, hi], ...] per joint velocity [rad/s], YAML
    input_range: ''              # declared: [[lo, hi], ...] per joint effort [N m], YAML
    initial_weights: random      # random | zero | I | II | III | IV
    initial_weights_seed: 0
    initial_weights_scale: 0.1
    max_abs_velocity: 50.0       # [rad/s] measurements beyond are rejected
    max_abs_effort: 5000.0       # [N m]
    weight_limit: 1.0e6          # divergence detection: |w| above -> undo the update
    covariance_trace_limit: 1.0e12
    diagnostics_period: 1.0      # [s]
    reference_timeout: 5.0       # [s wall] vff_signal averaged: wait for y_des(k)
    error_window: 100            # samples in the running prediction-error RMS
    statistics_file: ''          # if set: messages published per topic, JSON, written at exit
