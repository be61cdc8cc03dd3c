"""Parameters of the simulator and its node: one table, one validation.

:func:`parameter_specs` lists every parameter of the ``puma_sim`` node (name,
type, default, range or choices, description, whether it may change at run
time).  The node declares exactly these; :meth:`SimulatorConfig.from_dict`
validates a dict of them (the in-process loop uses the same path), raising
``ValueError`` messages that name the parameter, the value and what is allowed.

Per-joint arrays accept 1 value (used for every joint) or n values.  Model
dependent defaults (joint names, effort limits, friction) follow the arm
(``arm_model``, and for URDF arms ``robot_description`` / ``urdf_path``).
"""

from dataclasses import dataclass, field, fields

import numpy as np
from sernn_node_common.parameter_table import ParameterError, ParameterSpec, check_value

from .arm_model import BUILT_IN_ARMS, describe_arm
from .integrators import INTEGRATORS
from .joint_friction import FRICTION_INTEGRATIONS
from .urdf_arm import EXAMPLE_ROBOTS

#: Values of ``arm_model``: built in, 'urdf' (robot_description / urdf_path), by name.
ARM_MODELS = (*BUILT_IN_ARMS, 'urdf', *EXAMPLE_ROBOTS)
#: The parameters that say which arm (declared first: they set the other defaults).
ARM_PARAMETERS = ('arm_model', 'robot_description', 'urdf_path', 'locked_joints',
                  'payload_link')
MODES = ('lockstep', 'realtime')
SAFE_STOPS = ('brake', 'zero_torque')
#: substeps used when the parameter is 0
DEFAULT_SUBSTEPS = {'rk4': 4, 'euler': 1}


def arm_of(values):
    """The :class:`~puma_sim.urdf_arm.ArmDescription` named by ``values``' arm parameters."""
    get = {name: values.get(name, '') for name in ARM_PARAMETERS}
    locked = tuple(j.strip() for j in get['locked_joints'].split(',') if j.strip())
    try:
        return describe_arm(get['arm_model'] or 'puma3', get['robot_description'],
                            get['urdf_path'], locked, get['payload_link'])
    except ValueError as error:
        raise ParameterError('arm_model', get['arm_model'] or 'puma3', str(error)) from None


def parameter_specs(arm_model='puma3', arm=None):
    """The parameter table, defaults for ``arm`` (or the built-in ``arm_model``).

    ``arm``: :class:`~puma_sim.urdf_arm.ArmDescription` (:func:`arm_of`);
    joint names, effort limits, damping and friction default to its values.
    """
    arm = arm if arm is not None else describe_arm(
        arm_model if arm_model in BUILT_IN_ARMS else 'puma3')
    S = ParameterSpec
    return [
        S('arm_model', 'string', 'puma3',
          "arm: 'puma3' = the 3-joint closed form of thesis Appendix A (plant of ch. 7); "
          "'puma600' = the six-joint PUMA 600 of chapter 2 (tables 2.2-2.4); 'urdf' = the "
          "URDF of robot_description or urdf_path; or a robot of example-robot-data "
          f"(requirements/arms.txt): {', '.join(EXAMPLE_ROBOTS)}",
          choices=ARM_MODELS),
        S('robot_description', 'string', '',
          "arm_model 'urdf': the URDF XML (fixed base; non-revolute joints are locked)"),
        S('urdf_path', 'string', '',
          "arm_model 'urdf' without robot_description: path of a URDF file"),
        S('locked_joints', 'string', '',
          'URDF arms: comma-separated joints to lock at their neutral position, besides '
          'the non-revolute ones (gripper fingers)'),
        S('payload_link', 'string', '',
          "URDF arms: link whose origin carries the payload; '' = the link fixed to the "
          'last joint farthest from it (flange / tool frame)'),
        S('joint_names', 'string_array', list(arm.joint_names),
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
        S('viscous_friction', 'double_array', _short(arm.damping),
          'viscous friction coefficients [N m s/rad], 1 or n values (URDF: damping)',
          low=0.0, high=1e4),
        S('coulomb_friction', 'double_array', _short(arm.friction),
          'Coulomb friction torques [N m] (tau_f = -F sign(qd)), 1 or n values '
          '(URDF: friction)', low=0.0, high=1e4),
        S('friction_integration', 'string', 'implicit',
          "'implicit' = damping and Coulomb friction as a backward-Euler velocity update "
          "after each integration step, friction set-valued (stable for any damping; "
          "docs/arm_model.md); 'explicit' = inside the integrator's acceleration (unstable "
          "when damping / inertia is large: xArm7, Z1); the same without friction",
          choices=FRICTION_INTEGRATIONS),
        S('disturbance_torque', 'double_array', [0.0],
          'external disturbance torque [N m] added at the joints, 1 or n values',
          low=-1e4, high=1e4),
        S('disturbance_start_time', 'double', 0.0, 'disturbance on from this time [s]',
          low=0.0, high=1e7),
        S('disturbance_end_time', 'double', -1.0,
          'disturbance off from this time [s]; < 0 = never', low=-1.0, high=1e7),
        S('effort_limit', 'double_array', arm.effort_limit.tolist(),
          'actuator torque limits [N m], commands are saturated to +-limit and counted '
          '(default: URDF effort; PUMAs: PUMA 560 peak torques, the thesis gives none), '
          '1 or n values',
          low=1e-6, high=1e5),
        S('actuator_model', 'bool', False,
          'actuator model (beyond the thesis; docs/arm_model.md section 3): the joint '
          'receives the saturated command through a first-order lag of actuator_bandwidth '
          'with the rate limit; off = the thesis, the command acts at once'),
        S('actuator_bandwidth', 'double_array', [20.0],
          'actuator_model: torque bandwidth f_b [Hz] per joint (lag T = 1/(2 pi f_b)); '
          '0 = no lag, 1 or n values', low=0.0, high=1e5),
        S('actuator_rate_limit', 'double_array', [0.0],
          'actuator_model: torque rate limit [N m/s] per joint; 0 = from the joint\'s '
          'limit: effort_limit / actuator_slew_time; 1 or n values', low=0.0, high=1e9),
        S('actuator_slew_time', 'double', 0.05,
          'actuator_model: time [s] from 0 to the effort limit at the rate limit, for joints '
          'whose actuator_rate_limit is 0; 0 = no rate limit there', low=0.0, high=100.0),
        S('mode', 'string', 'lockstep',
          "'lockstep' = publish state k, wait for the command u(k), step (deterministic); "
          "'realtime' = step on a wall-clock timer, zero-order hold", choices=MODES),
        S('speed_factor', 'double', 1.0, 'realtime: simulated seconds per wall second',
          low=0.01, high=100.0),
        S('command_delay', 'int', 1,
          'realtime: samples between the state a command answers and the period it acts '
          'over (puma_sim.command_latch): 1 = the command computed from state k acts from '
          'sample k+1 on (a real robot; default); 0 = it acts over k -> k+1, the period it '
          'arrived in (no delay; not causal)', low=0, high=1),
        S('command_timeout', 'double', 0.05,
          'realtime: sim time [s] without a valid command (the last one held) before the '
          'safe stop; wall time command_timeout / speed_factor',
          low=0.001, high=3600.0),
        S('safe_stop', 'string', 'brake',
          "realtime safe stop: 'brake' = joint brakes engaged (qd = 0, q held, as the "
          "PUMA's power-off brakes); 'zero_torque' = commanded torque 0", choices=SAFE_STOPS),
        S('min_state_subscribers', 'int', 1,
          'subscribers to the state topic to wait for before publishing state 0 (realtime: '
          'and starting the clock)',
          low=0, high=100),
        S('min_truth_subscribers', 'int', 0,
          'subscribers to the ground-truth and clock topics to wait for as well '
          '(1 when a recorder records the run)', low=0, high=100),
        S('startup_timeout', 'double', 20.0,
          'wall time [s] to wait for min_state_subscribers and a command publisher '
          'before publishing state 0 anyway (with a warning); 0 = wait forever',
          low=0.0, high=3600.0),
        S('diagnostics_period', 'double', 1.0,
          'period [s] of /diagnostics (realtime: wall time; lockstep: sim time)',
          low=0.01, high=3600.0),
    ]


def _short(values):
    """A per-joint default as 1 value when all are equal (the file stays readable)."""
    values = [float(v) for v in values]
    return values[:1] if len(set(values)) == 1 else values


@dataclass(frozen=True, eq=False)
class SimulatorConfig:
    """Validated simulator (and node) configuration; see :func:`parameter_specs`.

    Per-joint arrays are numpy arrays of shape (n,).  Build with
    :meth:`from_dict`; ``SimulatorConfig()`` gives all defaults (the table's:
    a field left ``None`` takes its parameter's default).
    """

    arm_model: str = None
    robot_description: str = None
    urdf_path: str = None
    locked_joints: str = None
    payload_link: str = None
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
    friction_integration: str = None
    disturbance_torque: np.ndarray = None
    disturbance_start_time: float = None
    disturbance_end_time: float = None
    effort_limit: np.ndarray = None
    actuator_model: bool = None
    actuator_bandwidth: np.ndarray = None
    actuator_rate_limit: np.ndarray = None
    actuator_slew_time: float = None
    mode: str = None
    speed_factor: float = None
    command_delay: int = None
    command_timeout: float = None
    safe_stop: str = None
    min_state_subscribers: int = None
    min_truth_subscribers: int = None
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
        return len(self.joint_names)

    def arm(self):
        """The :class:`~puma_sim.urdf_arm.ArmDescription` of this configuration."""
        return arm_of(self.to_dict())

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
        for spec in parameter_specs()[1:len(ARM_PARAMETERS)]:
            check_value(spec, params.get(spec.name, spec.default))
        arm = arm_of(params)
        specs = parameter_specs(arm_model, arm)
        known = {s.name for s in specs}
        unknown = sorted(set(params) - known)
        if unknown:
            raise ValueError(f'unknown parameter(s) {unknown}; known: {sorted(known)}')
        n = arm.n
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
