"""The ``sernn_ident`` node's parameters: one table, one set of defaults.

Plain data (no rclpy): the node declares it
(:func:`sernn_node_common.ros_parameters.declare_table`), the scenarios of
:mod:`sernn_experiment.scenario` take their identifier defaults from it, and
``config/sernn_ident.yaml`` lists the same values (tests/test_config_files.py).
The defaults are the closed-loop identifier of the scenarios: the
single-layer net of eq. 7.2 (A, B, C: what the LOQ law needs), SRLS, VFF
floored at 0.95, averaged forgetting signal (eq. 7.6).
"""

from sernn_node_common.parameter_table import STATISTICS_FILE, ParameterSpec, table_defaults

from .weights import INITIAL_WEIGHTS

S = ParameterSpec
PARAMETERS = (
    S('preset', 'string', 'thesis_proposed',
      'identifier options: a preset name in config/presets/ or a YAML path'),
    S('preset_overrides', 'string',
      '{network: single_layer, estimator: srls, vff_gamma_min: 0.95, vff_signal: averaged, '
      'scaling: auto}',
      "options that replace the preset's, as a YAML mapping in a string, e.g. "
      '"{network: single_layer, estimator: srls}"'),
    S('scaling', 'string', '',
      "signal scaling (sernn_ident.scaling): '' keeps the preset's, none, declared "
      '(from output_range, input_range) or auto', choices=('', 'none', 'declared', 'auto')),
    S('output_range', 'string', '',
      'scaling declared: [lo, hi] per joint velocity [rad/s], YAML, e.g. '
      '"[[-5, 5], [-5, 5], [-5, 5]]"; \'\' keeps the preset\'s'),
    S('input_range', 'string', '',
      "scaling declared: [lo, hi] per joint effort [N m], YAML; '' keeps the preset's"),
    S('initial_weights', 'string', 'random',
      'initial weights: random (scale * N(0, 1) for A, B, C in that order, from '
      'initial_weights_seed), zero, or the fixed sets I, II, III, or IV (random '
      'set of the chapter-6 benchmarks, from initial_weights_seed)', choices=INITIAL_WEIGHTS),
    S('initial_weights_seed', 'int', 0, 'seed of the random initial weights',
      low=0, high=2**31 - 1),
    S('initial_weights_scale', 'double', 0.1,
      'standard deviation of the random initial weights', low=0.0, high=10.0),
    S('max_abs_velocity', 'double', 50.0,
      'a measured velocity beyond this bound [rad/s] is rejected', low=0.0, high=1e6),
    S('max_abs_effort', 'double', 5000.0,
      'an applied effort beyond this bound [N m] is rejected', low=0.0, high=1e9),
    S('weight_limit', 'double', 1e6,
      'an update leaving any |weight| above this is undone (divergence)', low=1.0, high=1e300),
    S('covariance_trace_limit', 'double', 1e12,
      'an update leaving a covariance trace above this is undone (divergence)',
      low=1.0, high=1e300),
    S('reference_timeout', 'double', 5.0,
      'vff_signal averaged: wall seconds at most to wait for y_des(k) while it can '
      'still come (then without it, counted), and for a reference publisher before '
      'taking /joint_states', low=0.0, high=3600.0, runtime=True),
    S('diagnostics_period', 'double', 1.0,
      'period of /diagnostics [s, node clock: sim time with use_sim_time]',
      low=0.01, high=3600.0, runtime=True),
    S('error_window', 'int', 100,
      'samples in the running RMS of the prediction error', low=1, high=100000, runtime=True),
    STATISTICS_FILE,
    S('joint_names', 'string_array', ['joint_1', 'joint_2', 'joint_3'],
      'joint names of /joint_states in order (the sim\'s); they size the network '
      '(P = M = their number); a message with other names is rejected'),
)

#: ``{name: default}`` of :data:`PARAMETERS`.
DEFAULTS = table_defaults(PARAMETERS)
