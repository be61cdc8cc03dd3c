"""Parameters of the simulator and its node: one table, one validation.

:func:`parameter_specs` lists every parameter of the ``puma_sim`` node (name,
type, default, range or choices, description, whether it may change at run
time).  The node declares exactly these; :meth:`SimulatorConfig.from_dict`
validates a dict of them (the in-process loop uses the same path), raising
``ValueError`` messages that name the parameter, the value and what is allowed.

Per-joint arrays accept 1 value (used for every joint) or n values.  Model
dependent defaults (joint names, effort limits) follow ``arm_model``.
"""

from dataclasses import dataclass, field, fields

import numpy as np
from sernn_node_common.parameter_table import ParameterError, ParameterSpec, check_value

from .arm_parameters import DEFAULT_EFFORT_LIMIT
from .integrators import INTEGRATORS

ARM_MODELS = {'puma3': 3, 'puma600': 6}
MODES = ('lockstep', 'realtime')
SAFE_STOPS = ('brake', 'zero_torque')
#: substeps used when the parameter is 0
DEFAULT_SUBSTEPS = {'rk4': 4, 'euler': 1}


def parameter_specs(arm_model='puma3'):
    """The parameter table, with defaults for ``arm_model``; list of ParameterSpec."""
    n = ARM_MODELS.get(arm_model, 3)
    S = ParameterSpec
    return [
        S('arm_model', 'string', 'puma3',
          "arm: 'puma3' = the 3-joint closed form of thesis Appendix A (plant of ch. 7); "
          "'puma600' = the six-joint PUMA 600 of chapter 2 (tables 2.2-2.4)",
          choices=tuple(ARM_MODELS)),
        S('joint_names', 'string_array', [f'joint_{i + 1}' for i in range(n)],
          'joint names in command/state order, one per joint, unique'),
        S('sample_time', 'double', 0.01, 'sample period Ts [s] (thesis 2.8.1: 0.01)',
          low=1e-4, high=1.0),
        S('integrator', 'string', 'rk4',
          "'rk4' = classical Runge-Kutta 4 with substeps (default, accurate); "
          "'euler' = the thesis's eq. 2.45-2.46", choices=INTEGRATORS),
        S('substeps', 'int', 0,
          "integrator steps per sample period; 0 = the integrator's default "
          "(rk4: 4; euler: 1, i.e. exactly eq. 2.45-2.46 on Ts)", low=0, high=1000),
        S('duration', 'double', 0.0,
          'simulated time [s] after which the node stops (0 = forever)', low=0.0, high=1e7),
        S('initial_position', 'double_array', [0.0], 'q(0) [rad], 1 or n values',
          low=-10.0, high=10.0),
        S('initial_velocity', 'double_array', [0.0], 'qd(0) [rad/s], 1 or n values',
          low=-10.0, high=10.0),
        S('velocity_noise_variance', 'double', 0.01,
          'variance of the white Gaussian velocity measurement noise [(rad/s)^2] '
          '(eq. 2.47: 0.01); may change at run time', low=0.0, high=100.0, runtime=True),
        S('noise_seed', 'int', 1,
          'seed of the measurement noise; -1 = from the clock as eq. 2.49 '
          '(hour*10000 + minute*100 + second)', low=-1, high=2 ** 31 - 1),
        S('publish_position', 'bool', False,
          'also publish a measured position (encoders); the thesis measures velocity only'),
        S('position_noise_variance', 'double', 0.0,
          'variance of the position measurement noise [rad^2]; may change at run time',
          low=0.0, high=100.0, runtime=True),
        S('payload_mass', 'double', 0.0,
          'payload [kg] (7.4.2: 2.3 kg); 3-joint arm: point mass at link frame 3 origin '
          '(added to m3 as Appendix A does); 6-joint arm: at link frame 6 origin',
          low=0.0, high=100.0),
        S('payload_pickup_time', 'double', 3.0,
          'time [s] the payload is picked up (sample round(t/Ts); 7.4.2: 3 s, 5.4.6: 8 s); '
          '< 0 = never', low=-1.0, high=1e7),
        S('payload_release_time', 'double', -1.0,
          'time [s] the payload is released (after the pick-up); < 0 = never',
          low=-1.0, high=1e7),
        S('viscous_friction', 'double_array', [0.0],
          'viscous friction coefficients [N m s/rad], 1 or n values', low=0.0, high=1e4),
        S('coulomb_friction', 'double_array', [0.0],
          'Coulomb friction torques [N m] (tau_f = -F sign(qd)), 1 or n values',
          low=0.0, high=1e4),
        S('disturbance_torque', 'double_array', [0.0],
          'external disturbance torque [N m] added at the joints, 1 or n values',
          low=-1e4, high=1e4),
        S('disturbance_start_time', 'double', 0.0, 'disturbance on from this time [s]',
          low=0.0, high=1e7),
        S('disturbance_end_time', 'double', -1.0,
          'disturbance off from this time [s]; < 0 = never', low=-1.0, high=1e7),
        S('effort_limit', 'double_array', list(DEFAULT_EFFORT_LIMIT[:n]),
          'actuator torque limits [N m], commands are saturated to +-limit and counted '
          '(default: PUMA 560 peak torques; the thesis gives none), 1 or n values',
          low=1e-6, high=1e5),
        S('mode', 'string', 'lockstep',
          "'lockstep' = publish state k, wait for the command u(k), step (deterministic); "
          "'realtime' = step on a wall-clock timer, zero-order hold", choices=MODES),
        S('speed_factor', 'double', 1.0, 'realtime: simulated seconds per wall second',
          low=0.01, high=100.0),
        S('command_timeout', 'double', 0.5,
          'realtime: wall time [s] without a valid command before the safe stop',
          low=0.001, high=3600.0),
        S('safe_stop', 'string', 'brake',
          "realtime safe stop: 'brake' = joint brakes engaged (qd = 0, q held, as the "
          "PUMA's power-off brakes); 'zero_torque' = commanded torque 0", choices=SAFE_STOPS),
        S('min_state_subscribers', 'int', 1,
          'lockstep: subscribers to the state topic to wait for before publishing state 0',
          low=0, high=100),
        S('startup_timeout', 'double', 20.0,
          'lockstep: wall time [s] to wait for min_state_subscribers and a command publisher '
          'before publishing state 0 anyway (with a warning); 0 = wait forever',
          low=0.0, high=3600.0),
        S('diagnostics_period', 'double', 1.0,
          'period [s] of /diagnostics (realtime: wall time; lockstep: sim time)',
          low=0.01, high=3600.0),
    ]


@dataclass(frozen=True, eq=False)
class SimulatorConfig:
    """Validated simulator (and node) configuration; see :func:`parameter_specs`.

    Per-joint arrays are numpy arrays of shape (n,).  Build with
    :meth:`from_dict`; ``SimulatorConfig()`` gives all defaults (the table's:
    a field left ``None`` takes its parameter's default).
    """

    arm_model: str = None
    joint_names: list = None
    sample_time: float = None
    integrator: str = None
    substeps: int = None
    duration: float = None
    initial_position: np.ndarray = None
    initial_velocity: np.ndarray = None
    velocity_noise_variance: float = None
    noise_seed: int = None
    publish_position: bool = None
    position_noise_variance: float = None
    payload_mass: float = None
    payload_pickup_time: float = None
    payload_release_time: float = None
    viscous_friction: np.ndarray = None
    coulomb_friction: np.ndarray = None
    disturbance_torque: np.ndarray = None
    disturbance_start_time: float = None
    disturbance_end_time: float = None
    effort_limit: np.ndarray = None
    mode: str = None
    speed_factor: float = None
    command_timeout: float = None
    safe_stop: str = None
    min_state_subscribers: int = None
    startup_timeout: float = None
    diagnostics_period: float = None
    _validated: bool = field(default=False, repr=False, compare=False)

    def __post_init__(self):
        if not self._validated:           # SimulatorConfig(...) directly: validate too
            validated = SimulatorConfig.from_dict(
                {f.name: getattr(self, f.name) for f in fields(self)
                 if f.name != '_validated' and getattr(self, f.name) is not None})
            for f in fields(self):
                object.__setattr__(self, f.name, getattr(validated, f.name))

    @property
    def n(self):
        """Number of joints."""
        return ARM_MODELS[self.arm_model]

    @classmethod
    def from_dict(cls, params):
        """Validate ``params`` (node parameter names -> values); missing = default.

        Raises
        ------
        ValueError
            naming the parameter, its value and what is allowed; also for
            unknown names and inconsistent event times.
        """
        params = dict(params)
        arm_model = params.get('arm_model', 'puma3')
        if arm_model not in ARM_MODELS:
            raise ParameterError('arm_model', arm_model, f'one of {list(ARM_MODELS)}')
        specs = parameter_specs(arm_model)
        known = {s.name for s in specs}
        unknown = sorted(set(params) - known)
        if unknown:
            raise ValueError(f'unknown parameter(s) {unknown}; known: {sorted(known)}')
        n = ARM_MODELS[arm_model]
        values = {s.name: check_value(s, params.get(s.name, s.default), n) for s in specs}
        if values['substeps'] == 0:
            values['substeps'] = DEFAULT_SUBSTEPS[values['integrator']]
        pickup, release = values['payload_pickup_time'], values['payload_release_time']
        if release >= 0 and pickup >= 0 and release <= pickup:
            raise ParameterError('payload_release_time', release,
                                 f'a time after payload_pickup_time = {pickup} (or < 0 = never)')
        start, end = values['disturbance_start_time'], values['disturbance_end_time']
        if end >= 0 and end <= start:
            raise ParameterError('disturbance_end_time', end,
                                 f'a time after disturbance_start_time = {start} '
                                 '(or < 0 = never)')
        return cls(**values, _validated=True)

    def to_dict(self):
        """Plain dict of the parameters (lists for arrays)."""
        out = {}
        for f in fields(self):
            if f.name == '_validated':
                continue
            value = getattr(self, f.name)
            out[f.name] = value.tolist() if isinstance(value, np.ndarray) else value
        return out
