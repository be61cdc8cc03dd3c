# Parameters of the sernn_ident node (identifier of the arm's joint velocities).
# Start: ros_ws/install/sernn_ident/lib/sernn_ident/sernn_ident --ros-args --params-file config/sernn_ident.yaml
sernn_ident:
  ros__parameters:
    use_sim_time: true
    preset: recommended          # config/presets/<name>.yaml, or a path to a preset YAML
    initial_weights_seed: 0      # -1: zero initial weights
    initial_weights_scale: 0.1
    max_abs_velocity: 50.0       # [rad/s] measurements beyond are rejected
    max_abs_effort: 5000.0       # [N m]
    weight_limit: 1.0e6          # divergence detection: |w| above -> undo the update
    covariance_trace_limit: 1.0e12
    diagnostics_period: 1.0      # [s]
    error_window: 100            # samples in the running prediction-error RMS
    statistics_file: ''          # if set: messages published per topic, JSON, written at exit
