"""Closed-loop scenarios: one YAML file in ``config/scenarios/`` per experiment.

Layout (every section optional except ``reference``)::

    name: thesis_7_4_2
    description: free text
    duration: 20.0                 # simulated time [s]
    seed: 1                        # noise seed of the simulator, dither seed,
                                   # and the seed of initial weight set IV
    sim:                           # puma_sim.config.SimulatorConfig parameters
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
    controller:                    # loq_controller ControllerConfig parameters
      preset: default              # or thesis
    reference:                     # loq_controller.references
      name: sines_fast
      joints: [...]

Consistency the loader enforces, so that no number is given twice: the
controller's ``Ts``, ``q0`` (the known rest position), ``torque_limit``
(equal torque limits for every controller) and ``activation_a/b`` come from
the simulator and identifier sections; ``dither_seed`` from ``seed``.
"""

import copy
from dataclasses import dataclass, field
from pathlib import Path

import yaml

_SECTIONS = ('name', 'description', 'duration', 'seed', 'sim', 'identifier', 'controller',
             'reference')
_IDENT_KEYS = ('preset', 'initial_weights', 'initial_weights_scale', 'overrides', 'y_des',
               'weight_limit', 'covariance_trace_limit')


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
    reference : dict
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
    source: str = field(default='', repr=False)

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
                'reference': copy.deepcopy(self.reference)}

    @classmethod
    def from_dict(cls, d, source=''):
        """Validate a scenario mapping; ``ValueError`` naming key, value, allowed."""
        from loq_controller.controller import ControllerConfig
        from puma_sim.config import SimulatorConfig
        from sernn_ident.config import load_preset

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

        sim = dict(d.get('sim') or {})
        sim['noise_seed'] = seed
        sim_cfg = SimulatorConfig.from_dict(sim)

        ident = dict(d.get('identifier') or {})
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
        from sernn_ident.weights import INITIAL_WEIGHTS
        if ident['initial_weights'] not in INITIAL_WEIGHTS:
            raise ValueError(f"identifier.initial_weights={ident['initial_weights']!r} is not "
                             f"allowed; expected one of {', '.join(INITIAL_WEIGHTS)}")
        if ident['y_des'] not in ('reference', 'none'):
            raise ValueError(f"identifier.y_des={ident['y_des']!r} is not allowed; expected "
                             'reference or none')
        ident_cfg = load_preset(ident['preset']).replace(**ident['overrides'])
        if ident_cfg.network != 'single_layer':
            raise ValueError(f'identifier network={ident_cfg.network!r} is not allowed; the '
                             'LOQ law needs single_layer (eq. 7.2)')

        ctrl = dict(d.get('controller') or {})
        for key in ('Ts', 'q0', 'torque_limit', 'activation_a', 'activation_b', 'dither_seed'):
            if key in ctrl:
                raise ValueError(f'controller.{key}={ctrl[key]!r} is not allowed: it is '
                                 'derived from the sim / identifier / seed sections')
        ctrl.update(Ts=sim_cfg.sample_time, q0=sim_cfg.initial_position.tolist(),
                    torque_limit=sim_cfg.effort_limit.tolist(),
                    activation_a=ident_cfg.activation_a, activation_b=ident_cfg.activation_b,
                    dither_seed=seed, n_joints=sim_cfg.n)
        ctrl_cfg = ControllerConfig.from_dict(ctrl)      # validate now
        if ctrl_cfg.position_source == 'measured' and not sim_cfg.publish_position:
            raise ValueError("controller.position_source='measured' is not allowed without "
                             'sim.publish_position: true (the encoder option of the sim)')

        from loq_controller.references import Reference
        Reference.from_dict(d['reference'], sim_cfg.initial_position)  # validate now
        return cls(name=str(d.get('name', Path(source).stem or 'scenario')),
                   duration=float(duration), seed=seed, sim=sim, identifier=ident,
                   controller=ctrl, reference=copy.deepcopy(d['reference']),
                   description=str(d.get('description', '')), source=str(source))


def load_scenario(name_or_path):
    """Load ``config/scenarios/<name>.yaml`` or a file path; returns :class:`Scenario`."""
    p = Path(name_or_path)
    if not (p.suffix in ('.yaml', '.yml') and p.exists()):
        p = scenarios_dir() / f'{name_or_path}.yaml'
    if not p.exists():
        raise FileNotFoundError(f'scenario {name_or_path!r} not found (looked for {p})')
    with open(p) as fh:
        d = yaml.safe_load(fh)
    return Scenario.from_dict(d, source=str(p))


def list_scenarios():
    """Names of the scenarios in ``config/scenarios``."""
    return sorted(p.stem for p in scenarios_dir().glob('*.yaml'))
