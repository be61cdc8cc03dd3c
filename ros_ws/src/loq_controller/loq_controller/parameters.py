"""The ``loq_controller`` parameters: one table (type, range or choices, description).

:data:`CONFIG_PARAMETERS` are the fields of
:class:`loq_controller.controller.ControllerConfig` (its one validation);
their defaults are the dataclass's, changed by a preset
(:func:`config_specs`).  :data:`NODE_PARAMETERS` are the node's own.
Per-joint parameters (``double_array``) take 1 value (used for every joint)
or ``n_joints`` values.  Run-time changeable: ``Q``, ``R``, ``rho``.
"""

import dataclasses

from sernn_node_common.parameter_table import STATISTICS_FILE, ParameterSpec

from .control_law import POSITION_OBSERVATIONS
from .delay_compensation import DELAY_COMPENSATIONS, DELAY_TRUSTS

MODES = ('loq', 'pd', 'computed_torque')
PRESET_NAMES = ('default', 'puma3', 'thesis', 'any_arm')


def _spec(name, kind, description, **allowed):
    return ParameterSpec(name, kind, None, description, **allowed)


POSITIVE = dict(low=0, low_open=True)
NON_NEGATIVE = dict(low=0)

CONFIG_PARAMETERS = (
    _spec('mode', 'string', 'loq (the LOQ law, eq. 7.4), pd (fixed gains, no model) or '
          'computed_torque (oracle: the true arm model)', choices=MODES),
    _spec('n_joints', 'int', 'P = M, joints controlled', low=1, high=64),
    _spec('Ts', 'double', 'sampling period [s]', **POSITIVE),
    _spec('q0', 'double_array', 'known initial (rest) position Y(0) the integrator starts '
          'from [rad]'),
    _spec('activation_a', 'double', 'slope a of g (must equal the identifier\'s)', **POSITIVE),
    _spec('activation_b', 'double', 'saturation b of g (must equal the identifier\'s)',
          **POSITIVE),
    _spec('clip_eps', 'double', 'ginv clips its argument to +-(1 - clip_eps) b', low=0, high=1,
          low_open=True, high_open=True),
    _spec('Q', 'double_array', 'diagonal of the tracking weight Q of eq. 7.1 (positive '
          'definite); may change at run time', runtime=True, **POSITIVE),
    _spec('R', 'double_array', 'diagonal of the effort weight R of eq. 7.1 [1/(N m)^2]; may '
          'change at run time', runtime=True, **NON_NEGATIVE),
    _spec('rho', 'double_array', 'position-over-velocity weight rho of eq. 7.1 [1/s]; may '
          'change at run time', runtime=True, **NON_NEGATIVE),
    _spec('torque_limit', 'double_array', 'actuator limit per joint [N m] (the simulator\'s)',
          **POSITIVE),
    _spec('clip_torque', 'bool', 'clip the command to torque_limit (off in the thesis preset)'),
    _spec('reference_prediction', 'string', 'exact: q_d((k+1) Ts) from the reference; euler: '
          'the thesis\'s Y_d(k+1) = Y_d(k) + ydot_d(k) Ts', choices=('exact', 'euler')),
    _spec('position_observation', 'string', "linearised: p = ginv'(0) position, the weight "
          'eq. 7.1 gives small angles, for any angle; ginv: p = ginv(position) as eq. 7.1 '
          '(presets puma3, thesis; |q| < activation_b); linear: p = position',
          choices=POSITION_OBSERVATIONS),
    _spec('position_source', 'string', 'integrated: Y(k) from the measured velocity (eq. '
          '2.48, the thesis); measured: the encoder reading (beyond the thesis)',
          choices=('integrated', 'measured')),
    _spec('effort_weight', 'string', 'absolute: R as in eq. 7.1 (thesis); relative: R_j '
          'scaled by (B Q B^T)_jj of the current snapshot', choices=('absolute', 'relative')),
    _spec('velocity_blend', 'double', 'K: the law uses ydot(k) - (1 - K) E_o(k); 1 = the '
          'measured velocity (thesis)', low=0, high=1, low_open=True),
    _spec('velocity_approach', 'double_array', 'beta_j: the law asks for the fraction beta '
          'of the one-step velocity correction (smooth_law.py); 1 = dead-beat (thesis)',
          low=0, high=1, low_open=True),
    _spec('increment_weight', 'double_array', 's_j: adds ||U - U(k-1)||^2 weighted by '
          's_j (B Q B^T)_jj to the cost (smooth_law.py); 0 = off (thesis)', **NON_NEGATIVE),
    _spec('velocity_observer_gain', 'double', 'K of the observer on the identifier\'s '
          'one-step prediction that replaces ydot(k) and E_o(k) in the law (smooth_law.py); '
          '1 = the measured velocity (thesis)', low=0, high=1, low_open=True),
    _spec('horizon', 'int', 'N: the law minimises the cost of the next N samples with the '
          'torque-change weight increment_weight over a plan of N torques and sends the first '
          '(horizon_law.py); 1 = one sample (thesis)', low=1, high=100),
    _spec('pd_kp', 'double_array', 'PD proportional gains [N m/rad] (mode pd; the safe law '
          'with safe_law fixed); 0 with startup_law probed: from the probe', **NON_NEGATIVE),
    _spec('pd_kd', 'double_array', 'PD derivative gains [N m s/rad] (mode pd; the safe law '
          'with safe_law fixed); 0 with startup_law probed: from the probe', **NON_NEGATIVE),
    _spec('pd_ki', 'double_array', 'safe law / PD integral gains [N m/(rad s)]', **NON_NEGATIVE),
    _spec('safe_law', 'string', 'fixed: the safe law is the PD pd_kp, pd_kd; identified: '
          'that PD in the start-up phase, after it (fallbacks) gains from the identified model '
          '(kd = safe_velocity_gain m / Ts, kp = safe_position_gain kd / Ts, ki = '
          'safe_integral_gain kp / Ts, m = Ts / |G_jj| at most pd_kd Ts / safe_velocity_gain)',
          choices=('fixed', 'identified')),
    _spec('safe_rejoin_bandwidth', 'double', 'f [Hz]: the safe law tracks a critically '
          'damped path from the arm\'s state to the reference, started when it takes over (first '
          'sample, each fallback); 0 = the reference itself', low=0, high=10),
    _spec('safe_position_torque', 'double', 'bound of the safe law\'s (and mode pd\'s) '
          'proportional term |kp e|, fraction of torque_limit; 0 = none', low=0, high=1),
    _spec('startup_law', 'string', 'fixed: the start-up law is the safe law\'s PD; probed: a '
          'probe sized from the torque limits measures each joint\'s input gain and sets the '
          'start-up (and safe) PD gains', choices=('fixed', 'probed')),
    _spec('probe_floor', 'double', 'startup_law probed: first probe amplitude, fraction of '
          'torque_limit', low=0, high=1, low_open=True),
    _spec('probe_ramp_rate', 'double', 'startup_law probed: growth of the probe per sample '
          'while the response is not significant', low=1, low_open=True),
    _spec('probe_torque_fraction', 'double', 'startup_law probed: largest probe, fraction of '
          'torque_limit', low=0, high=1, low_open=True),
    _spec('probe_velocity', 'double_array', 'startup_law probed: velocity change per sample '
          '[rad/s] of the probe once the response is significant', **POSITIVE),
    _spec('probe_estimator', 'string', 'startup_law probed: integrated: the velocity against '
          'the integrated applied torque; one_step: each probe against the next velocity change',
          choices=('integrated', 'one_step')),
    _spec('probe_precision', 'double', 'startup_law probed: the probe stops when every joint\'s '
          'gain is known to this relative confidence half-width (1: once significant)',
          low=0, high=1, low_open=True),
    _spec('probe_velocity_step', 'double', 'startup_law probed, after the probe: the command '
          'departs from the safe law by at most probe inertia x this / Ts per joint, i.e. '
          'this much more velocity change per sample [rad/s]; 0 = off', low=0),
    _spec('safe_velocity_gain', 'double_array', 'kappa_d of the identified safe law: fraction '
          'of a velocity error removed per sample (stable below 2)', low=0, high=2,
          high_open=True),
    _spec('safe_position_gain', 'double_array', 'kappa_p of the identified safe law: fraction '
          'of a position error turned into a velocity correction per sample', low=0, high=1),
    _spec('safe_integral_gain', 'double_array', 'kappa_i of the derived safe law: fraction of '
          'the proportional torque integrated per sample', low=0, high=1),
    _spec('safe_integral_fraction', 'double', 'bound of the derived safe law\'s integral '
          'torque, fraction of torque_limit', low=0, high=1),
    _spec('inertia_growth', 'double', 'largest factor per sample by which the trusted '
          'identified inertia may grow', low=1, low_open=True),
    _spec('pd_integral_limit', 'double', 'bound on the PID integral torque [N m]',
          **NON_NEGATIVE),
    _spec('ct_kp', 'double_array', 'computed-torque outer loop stiffness [1/s^2]',
          **NON_NEGATIVE),
    _spec('ct_kd', 'double_array', 'computed-torque outer loop damping [1/s]', **NON_NEGATIVE),
    _spec('startup', 'bool', 'start-up PD phase with blended hand-over'),
    _spec('startup_min_time', 'double', 'shortest start-up phase [s]', **NON_NEGATIVE),
    _spec('startup_error_threshold', 'double', 'running RMS of E_o below which the LOQ law '
          'takes over [rad/s]', **POSITIVE),
    _spec('error_window', 'double', 'time constant of that running RMS [s]', **POSITIVE),
    _spec('blend_time', 'double', 'duration of the linear hand-over ramp [s]', **NON_NEGATIVE),
    _spec('supervisor', 'bool', 'fall back to the safe law on implausible torque or error'),
    _spec('supervisor_torque_ratio', 'double', '|U*_j| above this times torque_limit_j '
          'counts as implausible', **POSITIVE),
    _spec('supervisor_samples', 'int', 'consecutive implausible samples that trigger the '
          'fallback', low=1, high=1000000),
    _spec('supervisor_error_threshold', 'double', 'running RMS of E_o that triggers the '
          'fallback [rad/s]', **POSITIVE),
    _spec('supervisor_position_error', 'double', 'max |Y - q_d| that triggers the fallback '
          '[rad]', **POSITIVE),
    _spec('supervisor_hold_time', 'double', 'least time in fallback before a new hand-over '
          '[s]', **NON_NEGATIVE),
    _spec('torque_rate_limit', 'double', 'max |dU/dt| per joint [N m/s] while the LOQ torque '
          'has a share; 0 = off', **NON_NEGATIVE),
    _spec('weight_filter_time', 'double', 'time constant [s] of a low-pass on the snapshot\'s '
          'A, B, C; 0 = off (thesis: the latest weights)', **NON_NEGATIVE),
    _spec('b_min_singular_ratio', 'double', 'floor of the singular values of B, as a fraction '
          'of the largest; 0 = off', low=0, high=1, high_open=True),
    _spec('dither_amplitude', 'double_array', 'fixed part of the standard deviation of a '
          'Gaussian PE dither added to the torque [N m]', **NON_NEGATIVE),
    _spec('dither_velocity', 'double_array', 'identified part of it: the velocity change per '
          'sample [rad/s] it causes through the identified model (m / Ts times it)',
          **NON_NEGATIVE),
    _spec('dither_torque_fraction', 'double', 'bound of the identified dither as a fraction '
          'of torque_limit', low=0, high=1),
    _spec('dither_time', 'double', 'dither only during the first dither_time seconds; '
          '0 = always', **NON_NEGATIVE),
    _spec('dither_seed', 'int', 'seed of the dither generator', low=-2**63, high=2**63 - 1),
    _spec('delay_compensation', 'string', 'none: u(k) for the state at k (lockstep, thesis); '
          'predict: for the state at k+1 predicted with the identified model (the command '
          'acts one sample late in realtime); auto: predict with loop_mode realtime, else none',
          choices=DELAY_COMPENSATIONS),
    _spec('delay_trust', 'string', 'with predict, when a joint uses the model\'s prediction '
          '(else its velocity is held): compare, while the model\'s recent one-step error is '
          'below holding\'s; threshold, while its RMS is below startup_error_threshold',
          choices=DELAY_TRUSTS),
)

NODE_PARAMETERS = (
    ParameterSpec('preset', 'string', 'default',
                  'controller preset: default (nothing per arm: the probed start-up, safe '
                  'law and dither from the controller\'s own measurements; with the '
                  'identifier\'s scaling auto), puma3 (the start-up PD tuned by hand for the '
                  'thesis\'s PUMA 3), thesis (the pure law of eq. 7.4) or any_arm (= default)',
                  choices=PRESET_NAMES),
    ParameterSpec('reference_file', 'string', '',
                  'YAML file with a "reference:" mapping (a scenario file works); '
                  'empty: hold the initial position'),
    ParameterSpec('snapshot_timeout', 'double', 5.0,
                  'wall-clock seconds to wait for the snapshot of the current sample',
                  low=0.0, high=3600.0, runtime=True),
    ParameterSpec('max_snapshot_age', 'int', 10,
                  'oldest snapshot [samples] used when the current one is late', low=0,
                  high=1000000, runtime=True),
    ParameterSpec('snapshot_wait', 'double', 0.0,
                  'loop_mode realtime: how long u(k) waits for state k\'s own snapshot before '
                  'it uses the previous one, as a fraction of the period between states on '
                  'the wall clock (measured); 0: no wait (at 100 Hz beside a CPU hog a wait '
                  'of 0.4 missed a median of 48 deadlines in 1000, against 14)', low=0.0,
                  high=0.9, runtime=True),
    ParameterSpec('command_revision', 'string', 'auto',
                  "loop_mode realtime: on (when u(k) was sent without state k's own snapshot "
                  'and that snapshot arrives within revision_window, u(k) is computed again '
                  'with it and sent with the same stamp; the sim applies it if it comes '
                  'before its latch), off, or auto (on when this process runs at a real-time '
                  'priority, SERNN_THREAD_PRIORITY: at normal priority beside a CPU hog the '
                  'extra millisecond a sample cost more than it gained)',
                  choices=('auto', 'on', 'off')),
    ParameterSpec('revision_window', 'double', 0.6,
                  'command_revision: the latest a revision is sent, as a fraction of the '
                  'period between states (wall clock) after the receipt of state k; never '
                  'once state k+1 is there', low=0.0, high=0.95, runtime=True),
    ParameterSpec('loop_mode', 'string', 'lockstep',
                  "the sim's mode: lockstep (each state waits for its own snapshot, every "
                  'state answered); realtime (the own snapshot if there within snapshot_wait, '
                  'else the newest no older than max_snapshot_age; only the newest state '
                  'answered, '
                  'delay_compensation auto = predict)', choices=('lockstep', 'realtime')),
    ParameterSpec('oracle_sim_params_file', 'string', '',
                  'mode computed_torque: the puma_sim params file whose model the oracle '
                  'reads (payload events included)'),
    STATISTICS_FILE,
    ParameterSpec('diagnostics_period', 'double', 1.0,
                  'period of /diagnostics [s, node clock: sim time with use_sim_time]',
                  low=0.01, high=3600.0),
    ParameterSpec('max_abs_velocity', 'double', 50.0,
                  'a measured velocity beyond this bound [rad/s] is rejected', low=0.0,
                  high=1e6),
)

#: The configured joint set (n_joints names, the sim's order); declared once n_joints is known.
JOINT_NAMES = ParameterSpec(
    'joint_names', 'string_array', None,
    'joint names of /joint_states and the commands, in order (n_joints unique names); '
    'a message with other names is rejected')


def default_joint_names(n):
    """The simulator's default names: joint_1 .. joint_n."""
    return [f'joint_{i + 1}' for i in range(n)]


def config_specs(preset):
    """:data:`CONFIG_PARAMETERS` with the defaults of ``preset`` (node declaration).

    Per-joint defaults keep their own length (one value: every joint), not
    the length of the dataclass's ``n_joints``, so that a node with another
    number of joints broadcasts them instead of rejecting them.
    """
    from .controller import PRESETS, ControllerConfig
    ControllerConfig.from_dict({}, preset=preset)          # the preset is valid
    defaults = {f.name: (f.default_factory() if f.default_factory is not dataclasses.MISSING
                         else f.default) for f in dataclasses.fields(ControllerConfig)}
    defaults.update(PRESETS[preset])
    return tuple(dataclasses.replace(spec, default=_as_list(spec, defaults[spec.name]))
                 for spec in CONFIG_PARAMETERS)


def _as_list(spec, value):
    """A per-joint default as a list of floats; others unchanged."""
    if spec.kind == 'double_array':
        return [float(v) for v in (value if isinstance(value, (list, tuple)) else [value])]
    return value
