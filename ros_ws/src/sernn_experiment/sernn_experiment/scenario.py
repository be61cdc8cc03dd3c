"""Closed-loop scenarios: one YAML file in ``config/scenarios/`` per experiment.

Layout (every section optional except ``reference``)::

    name: thesis_7_4_2
    description: free text
    duration: 20.0                 # simulated time [s]
    seed: 1                        # noise seed of the simulator, dither seed,
                                   # and the seed of initial weight set IV
    sim:                           # puma_sim.config.SimulatorConfig parameters
      arm_model: puma3             # the arm (puma3, puma600, urdf + urdf_path, ur5, ...)
      velocity_noise_variance: 0.01
      payload_mass: 2.3
      payload_pickup_time: 3.0
    identifier:
      preset: thesis_proposed      # config/presets/<name>.yaml (sernn_ident); the
                                   # defaults of this section: the sernn_ident node's
      initial_weights: random      # 'random': scale * N(0, 1) from ``seed`` (the
                                   # sernn_ident node's rule); or set I, II, III, IV
      initial_weights_scale: 0.1
      weight_limit: 1.0e6          # divergence guard of the node: an update that
      covariance_trace_limit: 1.0e12  # exceeds these is undone (last good state)
      overrides: {network: single_layer, vff_signal: averaged}
      y_des: reference             # what update() gets as y_des (eq. 7.6):
                                   # 'reference' (qd_d(k)) or 'none'
      input_signal: applied        # the identifier's input u(k-1): 'applied' (the
                                   # /joint_states effort: with the sim's actuator
                                   # model the torque the joints received) or
                                   # 'commanded' (the saturated command; in process
                                   # only: the sernn_ident node reads /joint_states)
    controller:                    # loq_controller ControllerConfig parameters
      preset: default              # or puma3, thesis
    tuned_pd:                      # optional: a PD tuned by hand for this arm
      pd_kp: [...]                 # (pd_kp, pd_kd, pd_ki, dither_amplitude); not
                                   # used by this scenario's controller, but by the
                                   # sweep's hand-tuned entries (mode pd, presets
                                   # puma3 and thesis) in place of the PUMA 3's
    reference:                     # loq_controller.references
      name: sines_fast
      relative_to: joint_limits    # optional: angles as fractions of the half
                                   # ranges, joints cycled (one file, any arm)
      joints: [...]

Consistency the loader enforces, so that no number is given twice: the
controller's ``Ts``, ``q0`` (the known rest position), ``torque_limit``
(equal torque limits for every controller) and ``activation_a/b`` come from
the simulator and identifier sections; ``dither_seed`` from ``seed``.  A
limit-relative reference must stay within the arm's position and velocity
limits (from the initial position, over ``duration``).

A scenario file's ``name`` (default: the file's stem) must be a plain name
(letters, digits, ``_ - .``; not starting with ``.``), since it names the
experiment's folder. :func:`load_scenario` raises ``ValueError`` whose
message starts with the file and names key, value and what is allowed.
"""

import copy
from dataclasses import dataclass, field
import math
from pathlib import Path
import re

import numpy as np
import yaml

_SECTIONS = ('name', 'description', 'duration', 'seed', 'sim', 'identifier', 'controller',
             'tuned_pd', 'reference')
#: Controller keys of a ``tuned_pd`` section: the gains a user tunes by hand for an arm.
TUNED_PD_KEYS = ('pd_kp', 'pd_kd', 'pd_ki', 'dither_amplitude')
_IDENT_KEYS = ('preset', 'initial_weights', 'initial_weights_scale', 'overrides', 'y_des',
               'weight_limit', 'covariance_trace_limit', 'input_signal')
_IDENT_POSITIVE = ('initial_weights_scale', 'weight_limit', 'covariance_trace_limit')
_PLAIN_NAME = re.compile(r'[A-Za-z0-9_-][A-Za-z0-9_.-]*')


def check_name(name):
    """Refuse a scenario name that is not a plain file name (it names the output folder)."""
    if not isinstance(name, str) or not _PLAIN_NAME.fullmatch(name):
        raise ValueError(f'name={name!r} is not allowed; expected a plain name of letters, '
                         "digits, '_', '-', '.' (not starting with '.'; it names the "
                         'experiment folder)')
    return name


def _mapping(d, key):
    """Section ``key`` of ``d`` as a dict (absent or null: empty); refuse anything else."""
    value = d.get(key)
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ValueError(f'{key}={value!r} is not allowed; expected a mapping')
    return dict(value)


def _in_section(section, build, values):
    """``build(values)``; a ``ValueError`` (or ``TypeError``) gets the section's name."""
    try:
        return build(values)
    except (TypeError, ValueError) as error:
        text = str(error)
        raise ValueError(text if text.startswith(section) else f'{section}: {text}') from None


def _reference_error(spec, error):
    """The message of a reference error, with the joint entry it comes from."""
    from loq_controller.references import JointProfile
    text = str(error)
    joints = spec.get('joints') if isinstance(spec, dict) else None
    for i, joint in enumerate(joints if isinstance(joints, list) else []):
        try:
            JointProfile(joint)
        except (TypeError, ValueError):
            return f'reference.joints[{i}]: {text}'
    return text if text.startswith('reference') else f'reference: {text}'


def _is_positive_number(value):
    return (not isinstance(value, bool) and isinstance(value, (int, float))
            and math.isfinite(value) and value > 0)


def scenarios_dir():
    """``config/scenarios`` (see :func:`sernn_ident.config.config_dir`)."""
    from sernn_ident.config import config_dir
    return config_dir('scenarios', 'sernn_experiment')


@dataclass
class Scenario:
    """A validated scenario (plain dicts; built into cores by ``closed_loop``).

    Attributes
    ----------
    name : str
    duration : float [s]
    seed : int
    sim : dict
        SimulatorConfig parameters (noise seed filled in from ``seed``).
    identifier : dict
        ``preset``, ``initial_weights``, ``overrides``, ``y_des``.
    controller : dict
        ControllerConfig parameters (consistency keys filled in).
    tuned_pd : dict
        The arm's hand-tuned PD (:data:`TUNED_PD_KEYS`), for the sweep's
        hand-tuned baselines; empty when the scenario has none.
    reference : dict
        As written (radians, or ``relative_to: joint_limits``; the cores get
        :meth:`absolute_reference`).
    description : str
    """

    name: str
    duration: float
    seed: int
    sim: dict
    identifier: dict
    controller: dict
    reference: dict
    description: str = ''
    tuned_pd: dict = field(default_factory=dict)
    source: str = field(default='', repr=False)

    def absolute_reference(self):
        """The reference in radians for this scenario's arm (limit-relative ones resolved)."""
        from loq_controller.references import resolve_limits
        from puma_sim.config import SimulatorConfig
        if 'relative_to' not in self.reference:
            return copy.deepcopy(self.reference)
        arm = SimulatorConfig.from_dict(self.sim).arm()
        return resolve_limits(self.reference, arm.lower_position_limit,
                              arm.upper_position_limit)

    def with_changes(self, seed=None, controller=None, reference=None, sim=None,
                     identifier=None, duration=None, name=None):
        """A copy with some sections replaced / updated (validated again).

        ``controller``, ``sim`` and ``identifier`` (its ``overrides`` too) are
        merged into the existing sections; ``reference`` replaces.
        """
        d = self.to_dict()
        if seed is not None:
            d['seed'] = int(seed)
        if duration is not None:
            d['duration'] = float(duration)
        if name is not None:
            d['name'] = name
        if reference is not None:
            d['reference'] = copy.deepcopy(reference)
        if sim:
            d['sim'].update(sim)
        if controller:
            if 'preset' in controller:       # a new preset: start from it, not the old keys
                d['controller'] = {}
            d['controller'].update(controller)
        if identifier:
            ident = copy.deepcopy(identifier)
            over = ident.pop('overrides', None)
            d['identifier'].update(ident)
            if over:
                d['identifier'].setdefault('overrides', {}).update(over)
        for key in ('Ts', 'q0', 'torque_limit', 'activation_a', 'activation_b', 'dither_seed'):
            d['controller'].pop(key, None)   # re-derived
        d['sim'].pop('noise_seed', None)
        return Scenario.from_dict(d, source=self.source)

    def to_dict(self):
        """Plain, re-loadable dict."""
        return {'name': self.name, 'description': self.description,
                'duration': self.duration, 'seed': self.seed,
                'sim': copy.deepcopy(self.sim), 'identifier': copy.deepcopy(self.identifier),
                'controller': copy.deepcopy(self.controller),
                'tuned_pd': copy.deepcopy(self.tuned_pd),
                'reference': copy.deepcopy(self.reference)}

    @classmethod
    def from_dict(cls, d, source=''):
        """Validate a scenario mapping; ``ValueError`` naming key, value, allowed."""
        from loq_controller.controller import ControllerConfig
        from puma_sim.config import SimulatorConfig

        if not isinstance(d, dict):
            raise ValueError(f'scenario={d!r} is not allowed; expected a mapping')
        unknown = sorted(set(d) - set(_SECTIONS))
        if unknown:
            raise ValueError(f'scenario keys {unknown} are not allowed; expected a subset of '
                             f'{list(_SECTIONS)}')
        if 'reference' not in d:
            raise ValueError("scenario: key 'reference' is missing; expected a reference "
                             'mapping (loq_controller.references)')
        duration = d.get('duration', 20.0)
        if isinstance(duration, bool) or not isinstance(duration, (int, float)) \
                or not duration > 0:
            raise ValueError(f'duration={duration!r} is not allowed; expected a number > 0 [s]')
        seed = d.get('seed', 1)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ValueError(f'seed={seed!r} is not allowed; expected an integer >= 0')

        if not isinstance(d.get('description', ''), str):
            raise ValueError(f"description={d['description']!r} is not allowed; expected text")
        sim = _mapping(d, 'sim')
        sim['noise_seed'] = seed
        sim_cfg = _in_section('sim', SimulatorConfig.from_dict, sim)

        ident = _mapping(d, 'identifier')
        bad = sorted(set(ident) - set(_IDENT_KEYS))
        if bad:
            raise ValueError(f'identifier keys {bad} are not allowed; expected a subset of '
                             f'{list(_IDENT_KEYS)}')
        # the sernn_ident node's defaults (one table: sernn_ident.node_parameters)
        from sernn_ident.node_parameters import DEFAULTS
        for key in ('preset', 'initial_weights', 'initial_weights_scale', 'weight_limit',
                    'covariance_trace_limit'):
            ident.setdefault(key, DEFAULTS[key])
        ident.setdefault('overrides', yaml.safe_load(DEFAULTS['preset_overrides']))
        ident.setdefault('y_des', 'reference')
        ident.setdefault('input_signal', 'applied')
        for key in _IDENT_POSITIVE:
            if not _is_positive_number(ident[key]):
                raise ValueError(f'identifier.{key}={ident[key]!r} is not allowed; expected a '
                                 'number > 0')
        if not isinstance(ident['overrides'], dict):
            raise ValueError(f"identifier.overrides={ident['overrides']!r} is not allowed; "
                             'expected a mapping of identifier options')
        from sernn_ident.weights import INITIAL_WEIGHTS
        if ident['initial_weights'] not in INITIAL_WEIGHTS:
            raise ValueError(f"identifier.initial_weights={ident['initial_weights']!r} is not "
                             f"allowed; expected one of {', '.join(INITIAL_WEIGHTS)}")
        if ident['y_des'] not in ('reference', 'none'):
            raise ValueError(f"identifier.y_des={ident['y_des']!r} is not allowed; expected "
                             'reference or none')
        if ident['input_signal'] not in ('applied', 'commanded'):
            raise ValueError(f"identifier.input_signal={ident['input_signal']!r} is not "
                             'allowed; expected applied or commanded')
        ident_cfg = _identifier_config(ident)
        if ident_cfg.network != 'single_layer':
            raise ValueError(f'identifier network={ident_cfg.network!r} is not allowed; the '
                             'LOQ law needs single_layer (eq. 7.2)')

        ctrl = _mapping(d, 'controller')
        for key in ('Ts', 'q0', 'torque_limit', 'activation_a', 'activation_b', 'dither_seed'):
            if key in ctrl:
                raise ValueError(f'controller.{key}={ctrl[key]!r} is not allowed: it is '
                                 'derived from the sim / identifier / seed sections')
        ctrl.update(Ts=sim_cfg.sample_time, q0=sim_cfg.initial_position.tolist(),
                    torque_limit=sim_cfg.effort_limit.tolist(),
                    activation_a=ident_cfg.activation_a, activation_b=ident_cfg.activation_b,
                    dither_seed=seed, n_joints=sim_cfg.n)
        ctrl_cfg = _in_section('controller', ControllerConfig.from_dict, ctrl)   # validate
        if ctrl_cfg.position_source == 'measured' and not sim_cfg.publish_position:
            raise ValueError("controller.position_source='measured' is not allowed without "
                             'sim.publish_position: true (the encoder option of the sim)')
        tuned = _mapping(d, 'tuned_pd')
        bad = sorted(set(tuned) - set(TUNED_PD_KEYS))
        if bad:
            raise ValueError(f'tuned_pd keys {bad} are not allowed; expected a subset of '
                             f'{list(TUNED_PD_KEYS)}')
        if tuned:   # the gains as the hand-tuned PD baseline would run them on this arm
            ctrl_keys = {k: v for k, v in ctrl.items() if k != 'preset'}
            _in_section('tuned_pd', ControllerConfig.from_dict,
                        dict(ctrl_keys, preset='puma3', mode='pd', **tuned))

        from loq_controller.references import Reference, resolve_limits
        try:
            arm = sim_cfg.arm()
            reference = Reference.from_dict(resolve_limits(
                d['reference'], arm.lower_position_limit, arm.upper_position_limit),
                sim_cfg.initial_position)  # validate now
        except (TypeError, ValueError) as error:
            raise ValueError(_reference_error(d['reference'], error)) from None
        if 'relative_to' in d['reference']:
            _check_within_limits(reference, arm, float(duration))
        return cls(name=str(d.get('name', Path(source).stem or 'scenario')),
                   duration=float(duration), seed=seed, sim=sim, identifier=ident,
                   controller=ctrl, tuned_pd=tuned, reference=copy.deepcopy(d['reference']),
                   description=str(d.get('description', '')), source=str(source))


def _identifier_config(ident):
    """The preset with the overrides applied; a missing preset named with the choices."""
    from sernn_ident.config import load_preset, presets_dir
    preset = ident['preset']
    path = Path(str(preset))
    if not (isinstance(preset, str) and ((path.suffix in ('.yaml', '.yml') and path.is_file())
                                         or (presets_dir() / f'{preset}.yaml').is_file())):
        names = sorted(p.stem for p in presets_dir().glob('*.yaml'))
        raise ValueError(f"identifier.preset={preset!r} is not allowed; expected one of "
                         f"{', '.join(names)} or a preset YAML file")
    config = load_preset(preset)
    return _in_section('identifier.overrides', lambda over: config.replace(**over),
                       ident['overrides'])


def _check_within_limits(reference, arm, duration):
    """A limit-relative reference must stay within the arm's position and velocity limits."""
    q_d, qd_d = reference.sample(np.arange(0.0, duration + 0.005, 0.01))
    peak = np.abs(qd_d).max(axis=0)
    fast = np.flatnonzero(peak > arm.velocity_limit)
    if fast.size:
        j = int(fast[0])
        raise ValueError(f'reference: joint {arm.joint_names[j]} reaches {peak[j]:.4g} rad/s, '
                         f'over its velocity limit {arm.velocity_limit[j]:.4g} rad/s; expected '
                         'a reference within the joint limits')
    low, high = q_d.min(axis=0), q_d.max(axis=0)
    bad = np.flatnonzero((low < arm.lower_position_limit) | (high > arm.upper_position_limit))
    if bad.size:
        j = int(bad[0])
        raise ValueError(
            f"reference: joint {arm.joint_names[j]} goes over [{low[j]:.4g}, {high[j]:.4g}] "
            f'rad, outside its limits [{arm.lower_position_limit[j]:.4g}, '
            f'{arm.upper_position_limit[j]:.4g}]; expected a reference (from the initial '
            'position) within the joint limits')


def load_scenario(name_or_path):
    """Load ``config/scenarios/<name>.yaml`` or a file path; returns :class:`Scenario`.

    Raises
    ------
    FileNotFoundError
        No such scenario (the message names the choices).
    ValueError
        Not YAML, or not a valid scenario: ``"<file>: <key>=<value> is not
        allowed; expected ..."``.
    """
    p = Path(name_or_path)
    if not (p.suffix in ('.yaml', '.yml') and p.is_file()):
        p = scenarios_dir() / f'{name_or_path}.yaml'
    if not p.is_file():
        raise FileNotFoundError(f'scenario {str(name_or_path)!r} not found (no file {p}); '
                                f"expected a YAML file or one of {', '.join(list_scenarios())}")
    try:
        with open(p) as fh:
            d = yaml.safe_load(fh)
    except (yaml.YAMLError, UnicodeDecodeError) as error:
        mark = getattr(error, 'problem_mark', None)
        where = f' (line {mark.line + 1}, column {mark.column + 1})' if mark else ''
        problem = getattr(error, 'problem', None) or ' '.join(str(error).split())
        raise ValueError(f'{p}: not valid YAML: {problem}{where}') from None
    try:
        scenario = Scenario.from_dict(d, source=str(p))
        check_name(d.get('name', p.stem))     # a file's name names the output folder
        return scenario
    except ValueError as error:
        raise ValueError(f'{p}: {error}') from None


def list_scenarios():
    """Names of the scenarios in ``config/scenarios``."""
    return sorted(p.stem for p in scenarios_dir().glob('*.yaml'))
