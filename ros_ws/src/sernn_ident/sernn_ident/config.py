"""Options of the identifier: one validated dataclass, loadable from YAML presets.

Every option that the thesis leaves ambiguous is named here, with the thesis
reading available (docs/method.md sections 1-4). Options marked *extension* are
not in the thesis; the thesis presets switch them off.

``IdentifierConfig.from_dict(d)`` validates and raises ``ValueError`` naming the
bad key, its value and what is allowed. ``load_preset(name_or_path)`` reads
``config/presets/<name>.yaml`` (a plain YAML mapping of these options).
"""

import dataclasses
import math
import os
from pathlib import Path

import yaml
from sernn_node_common.parameter_table import ParameterError, ParameterSpec, check_value

S = ParameterSpec
POSITIVE = dict(low=0, low_open=True)
UNIT = dict(low=0, high=1, low_open=True, high_open=True)      # (0, 1)
FACTOR = dict(low=0, high=1, low_open=True)                    # (0, 1]
#: One row per option of :class:`IdentifierConfig` (its one validation); the
#: defaults are the dataclass's.
OPTIONS = (
    S('network', 'string', None, 'architecture',
      choices=('single_layer', 'two_layer', 'conventional')),
    S('n_hidden', 'int', None, 'hidden neurons N; null = P', low=1, optional=True),
    S('activation_a', 'double', None, 'slope a of g', **POSITIVE),
    S('activation_b', 'double', None, 'saturation b of g', **POSITIVE),
    S('clip_eps', 'double', None, 'ginv clip margin', **UNIT),
    S('linearisation', 'string', None, 'linearisation',
      choices=('linear_observation', 'taylor')),
    S('estimator', 'string', None, 'estimator', choices=('srls', 'mrls')),
    S('mrls_error', 'string', None, 'MRLS error', choices=('posterior', 'prior')),
    S('mrls_scale', 'double', None, 'scale of the MRLS term', low=0),
    S('mrls_q_reset', 'string', None, 'Q at covariance resets',
      choices=('none', 'seed', 'zero')),
    S('forgetting', 'string', None, 'forgetting', choices=('constant', 'variable')),
    S('cff', 'double', None, 'constant forgetting factor', **FACTOR),
    S('vff_rule', 'string', None, 'VFF rule', choices=('figures', 'pseudocode', 'change')),
    S('vff_signal', 'string', None, 'VFF signal', choices=('measured', 'averaged')),
    S('vff_c', 'double', None, 'Cauchy constant c', **POSITIVE),
    S('vff_gamma_min', 'double', None, 'floor of gamma', **FACTOR),
    S('vff_eps', 'double', None, 'eps of eq. 7.6', low=0),
    S('gamma0', 'double', None, 'first forgetting factor', **FACTOR),
    S('reset_period', 'int', None, 'covariance reset period r; 0 disables', low=0),
    S('p0', 'double', None, 'P(0) = p0 I', **POSITIVE),
    S('teaching_damping', 'double', None, 'Tikhonov damping delta', low=0),
    S('teaching_clip', 'double', None, 'teaching signal clip', **UNIT),
    S('trace_max', 'double', None, 'upper bound on trace(P_j); null = off', optional=True,
      **POSITIVE),
    S('trace_min', 'double', None, 'lower bound on trace(P_j); null = off', optional=True,
      **POSITIVE),
    S('scaling', 'string', None, 'signal scaling (sernn_ident.scaling)',
      choices=('none', 'declared', 'auto')),
    S('scaling_target', 'double', None, 'ranges map onto +-scaling_target', **POSITIVE),
    S('scaling_warmup', 'int', None, 'auto: samples of the warm-up window', low=1),
    S('order_y', 'int', None, 'tapped output delays n_y', low=1),
    S('order_u', 'int', None, 'tapped input delays n_u', low=1),
    S('kernel', 'string', None, 'layer update arithmetic: numpy or compiled numba',
      choices=('numpy', 'numba')),
)
#: Per-channel ranges ``[[lo, hi], ...]`` (checked apart: not a table kind).
RANGE_OPTIONS = ('output_range', 'input_range')


def _is_range_list(v):
    """A list of finite ``[lo, hi]`` pairs with lo < hi."""
    def num(x):
        return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
    return isinstance(v, (list, tuple)) and all(
        isinstance(r, (list, tuple)) and len(r) == 2 and num(r[0]) and num(r[1])
        and r[1] > r[0] for r in v)


@dataclasses.dataclass
class IdentifierConfig:
    """All options of a SERNN / conventional identifier.

    Attributes
    ----------
    network : str
        ``single_layer`` (fig. 41, eq. 7.2), ``two_layer`` (fig. 59, eq. 5.39)
        or ``conventional`` (self-recurrent RNN with bias +1, chapter 6.1).
    n_hidden : int or None
        Hidden neurons N of the two-layer nets; ``None`` means N = P (thesis).
    activation_a, activation_b : float
        Slope ``a`` and saturation ``b`` of ``g(v) = b tanh(a v / 2)``.
    clip_eps : float
        ``ginv`` clips its argument to ``+-(1 - clip_eps) b``.
    linearisation : str
        ``linear_observation`` (thesis default) or ``taylor`` (eq. 5.34-5.37).
    estimator : str
        ``srls`` (eq. 5.4-5.5) or ``mrls`` (eq. 5.26-5.28).
    mrls_error : str
        Error multiplying the MRLS term: ``posterior`` (eq. 5.19) or ``prior`` (eq. 5.26).
    mrls_scale : float
        *Extension*: scale on the MRLS term (1.0 = as printed).
    mrls_q_reset : str
        *Extension*: at the covariance resets also restart Q: ``none`` (thesis),
        ``seed`` (Q = Q(r), kept with P_seed) or ``zero``.
    forgetting : str
        ``constant`` (EW-CFF) or ``variable`` (EW-VFF, eq. 5.31-5.32).
    cff : float
        Constant forgetting factor (thesis conventional: 0.98).
    vff_rule : str
        ``figures`` (figs. 35-40, ``|x| >= 1``) or ``pseudocode`` (printed code);
        *extension* ``change``: ``x = ratio - 1`` of the figures' ratio, so that a
        constant output gives gamma = 1 (the behaviour the text of 5.4.6 describes).
    vff_signal : str
        ``measured`` (eq. 5.32) or ``averaged`` (eq. 7.6, needs y_nn, y_des, u).
    vff_c, vff_gamma_min, vff_eps : float
        Cauchy constant c, floor of gamma, eps of eq. 7.6.
    gamma0 : float
        Forgetting factor used by the first update (before any ratio exists).
    reset_period : int
        Periodic covariance reset r (5.4.7); 0 disables.
    p0 : float
        ``P(0) = p0 I``.
    teaching_damping : float
        Tikhonov damping delta of the hidden teaching signal solve,
        ``min ||r - B^T Yh||^2 + delta ||Yh||^2``; 0 = Moore-Penrose pseudo-inverse.
    teaching_clip : float
        Hidden teaching signal clipped to ``+-teaching_clip * b`` (0 < . < 1).
    trace_max, trace_min : float or None
        *Extension*: bounds on trace(P_j) (rescale P_j into the band); None = off.
    scaling : str
        *Extension* (:mod:`sernn_ident.scaling`): per-channel affine map of the
        signals into the activation's linear range: ``none`` (thesis),
        ``declared`` (from ``output_range``/``input_range``) or ``auto``
        (robust statistics of the first ``scaling_warmup`` samples, then frozen).
    output_range, input_range : list of [lo, hi] or None
        ``declared``: range of each output / input channel in the user's units
        (None: that side unscaled).
    scaling_target : float
        The declared or measured range maps onto ``+-scaling_target``.
    scaling_warmup : int
        ``auto``: samples of the warm-up window.
    order_y, order_u : int
        *Extension*: tapped delays at the network input: ``n_y`` outputs
        y(k)..y(k-n_y+1) and ``n_u`` inputs u(k)..u(k-n_u+1) (thesis: 1, 1).
    kernel : str
        Arithmetic of the layer update (not a model option): ``numpy`` (the
        reference) or ``numba`` (:mod:`sernn_ident.rls_kernel`, compiled; equal
        to numpy within rounding, needs numba).
    """

    network: str = 'two_layer'
    n_hidden: object = None
    activation_a: float = 1.0
    activation_b: float = 3.0
    clip_eps: float = 1e-6
    linearisation: str = 'linear_observation'
    estimator: str = 'mrls'
    mrls_error: str = 'posterior'
    mrls_scale: float = 1.0
    mrls_q_reset: str = 'none'
    forgetting: str = 'variable'
    cff: float = 0.98
    vff_rule: str = 'figures'
    vff_signal: str = 'measured'
    vff_c: float = 5.0
    vff_gamma_min: float = 0.7
    vff_eps: float = 1e-6
    gamma0: float = 1.0
    reset_period: int = 35
    p0: float = 100.0
    teaching_damping: float = 0.0
    teaching_clip: float = 0.99
    trace_max: object = None
    trace_min: object = None
    scaling: str = 'none'
    output_range: object = None
    input_range: object = None
    scaling_target: float = 1.0
    scaling_warmup: int = 100
    order_y: int = 1
    order_u: int = 1
    kernel: str = 'numpy'

    def __post_init__(self):
        self.validate()

    def validate(self):
        """Check every option by its row of :data:`OPTIONS`; raise ``ValueError``
        (:class:`~sernn_node_common.parameter_table.ParameterError`) naming key,
        value and what is allowed."""
        for spec in OPTIONS:
            setattr(self, spec.name, check_value(spec, getattr(self, spec.name)))
        for key in RANGE_OPTIONS:
            value = getattr(self, key)
            if value is not None and not _is_range_list(value):
                raise ParameterError(key, value, 'null or a list of [lo, hi] per channel with '
                                     'lo < hi, finite')
        if self.scaling == 'declared' and self.output_range is None \
                and self.input_range is None:
            raise ParameterError('scaling', self.scaling, "'none' or 'auto' without "
                                 'output_range or input_range (declared needs a range)')
        if self.trace_max is not None and self.trace_min is not None \
                and self.trace_min >= self.trace_max:
            raise ParameterError('trace_min', self.trace_min,
                                 f'a number below trace_max={self.trace_max!r}')

    @classmethod
    def from_dict(cls, d):
        """Build and validate from a mapping; unknown keys are errors.

        Parameters
        ----------
        d : dict or None

        Returns
        -------
        IdentifierConfig
        """
        d = dict(d or {})
        names = [f.name for f in dataclasses.fields(cls)]
        for key in d:
            if key not in names:
                raise ValueError(f'{key}={d[key]!r} is not allowed: unknown option; expected '
                                 f'one of {", ".join(names)}')
        # YAML writes 1e-6 as a string in some dialects: accept numeric strings for floats.
        for f in dataclasses.fields(cls):
            if f.name in d and f.type is float and isinstance(d[f.name], str):
                try:
                    d[f.name] = float(d[f.name])
                except ValueError:
                    pass
            if f.name in d and f.type is float and isinstance(d[f.name], int) \
                    and not isinstance(d[f.name], bool):
                d[f.name] = float(d[f.name])
        return cls(**d)

    def to_dict(self):
        """Plain dict of all options."""
        return dataclasses.asdict(self)

    def replace(self, **changes):
        """Validated copy with some options changed."""
        d = self.to_dict()
        d.update(changes)
        return IdentifierConfig.from_dict(d)


def config_dir(sub, package, marker=None):
    """A folder of the project's ``config/`` (``presets``, ``scenarios``).

    Looked for in ``$SERNN_ROS_ROOT/config/<sub>``, then in the installed
    ``share/<package>/config/<sub>`` (ament index: a plain ``colcon build``),
    then up from this file (a symlink install resolves into the source tree).
    ``marker``: a file the folder must contain.
    """
    def ok(path):
        return path.is_dir() and (marker is None or (path / marker).exists())

    def share_dir():
        """The installed share/ folder; None outside a sourced ROS shell."""
        try:
            from ament_index_python.packages import get_package_share_directory
            return Path(get_package_share_directory(package)) / 'config' / sub
        except (ImportError, LookupError, OSError):
            # PackageNotFoundError is a LookupError; an unset AMENT_PREFIX_PATH an OSError
            return None

    root = os.environ.get('SERNN_ROS_ROOT')
    if root and ok(Path(root) / 'config' / sub):
        return Path(root) / 'config' / sub
    installed = share_dir()
    if installed is not None and ok(installed):
        return installed
    here = Path(os.path.realpath(__file__)).parent
    for candidate in [parent / 'config' / sub for parent in [here, *here.parents]]:
        if ok(candidate):
            return candidate
    raise FileNotFoundError(f'config/{sub} not found (set SERNN_ROS_ROOT to the repository)')


def presets_dir():
    """Directory of the YAML presets: ``config/presets`` (see :func:`config_dir`)."""
    return config_dir('presets', 'sernn_ident', marker='thesis_proposed.yaml')


def load_preset(name_or_path):
    """Load a preset by name (``config/presets/<name>.yaml``) or by file path.

    Parameters
    ----------
    name_or_path : str or os.PathLike

    Returns
    -------
    IdentifierConfig
    """
    p = Path(name_or_path)
    if not (p.suffix in ('.yaml', '.yml') and p.exists()):
        p = presets_dir() / f'{name_or_path}.yaml'
    with open(p) as fh:
        d = yaml.safe_load(fh) or {}
    if not isinstance(d, dict):
        raise ValueError(f'{p}: a preset must be a YAML mapping of options, '
                         f'got {type(d).__name__}')
    return IdentifierConfig.from_dict(d)
