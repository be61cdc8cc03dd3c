"""Options of the identifier: one validated dataclass, loadable from YAML presets.

Every option that the thesis leaves ambiguous is named here, with the thesis
reading available (ALGORITHM.md sections 1-4). Options marked *extension* are
not in the thesis; the thesis presets switch them off.

``IdentifierConfig.from_dict(d)`` validates and raises ``ValueError`` naming the
bad key, its value and what is allowed. ``load_preset(name_or_path)`` reads
``config/presets/<name>.yaml`` (a plain YAML mapping of these options).
"""

import dataclasses
import os
from pathlib import Path

import yaml

_CHOICES = {
    'network': ('single_layer', 'two_layer', 'conventional'),
    'linearisation': ('linear_observation', 'taylor'),
    'estimator': ('srls', 'mrls'),
    'mrls_error': ('posterior', 'prior'),
    'forgetting': ('constant', 'variable'),
    'vff_rule': ('figures', 'pseudocode', 'change'),
    'mrls_q_reset': ('none', 'seed', 'zero'),
    'vff_signal': ('measured', 'averaged'),
    'scaling': ('none', 'declared', 'auto'),
}


def check_choices(config, choices):
    """Raise ``ValueError`` naming the first attribute of ``config`` not in its choices.

    ``choices``: ``{attribute: allowed values}``.
    """
    for key, allowed in choices.items():
        value = getattr(config, key)
        if value not in allowed:
            raise ValueError(f'{key}={value!r} is not allowed; expected one of '
                             f'{", ".join(allowed)}')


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

    def __post_init__(self):
        self.validate()

    def validate(self):
        """Check every option; raise ``ValueError`` naming key, value and what is allowed."""
        check_choices(self, _CHOICES)

        def check(key, ok, what):
            value = getattr(self, key)
            try:
                good = ok(value)
            except TypeError:
                good = False
            if not good:
                raise ValueError(f'{key}={value!r} is not allowed; expected {what}')

        def is_num(v):
            return isinstance(v, (int, float)) and not isinstance(v, bool) and v == v

        check('n_hidden', lambda v: v is None or (isinstance(v, int) and not isinstance(v, bool)
                                                  and v >= 1), 'null or an integer >= 1')
        check('activation_a', lambda v: is_num(v) and v > 0, 'a number > 0')
        check('activation_b', lambda v: is_num(v) and v > 0, 'a number > 0')
        check('clip_eps', lambda v: is_num(v) and 0 < v < 1, 'a number in (0, 1)')
        check('mrls_scale', lambda v: is_num(v) and v >= 0, 'a number >= 0')
        check('cff', lambda v: is_num(v) and 0 < v <= 1, 'a number in (0, 1]')
        check('vff_c', lambda v: is_num(v) and v > 0, 'a number > 0')
        check('vff_gamma_min', lambda v: is_num(v) and 0 < v <= 1, 'a number in (0, 1]')
        check('vff_eps', lambda v: is_num(v) and v >= 0, 'a number >= 0')
        check('gamma0', lambda v: is_num(v) and 0 < v <= 1, 'a number in (0, 1]')
        check('reset_period', lambda v: isinstance(v, int) and not isinstance(v, bool)
              and v >= 0, 'an integer >= 0 (0 disables)')
        check('p0', lambda v: is_num(v) and v > 0, 'a number > 0')
        check('teaching_damping', lambda v: is_num(v) and v >= 0, 'a number >= 0')
        check('teaching_clip', lambda v: is_num(v) and 0 < v < 1, 'a number in (0, 1)')
        check('trace_max', lambda v: v is None or (is_num(v) and v > 0), 'null or a number > 0')
        check('trace_min', lambda v: v is None or (is_num(v) and v > 0), 'null or a number > 0')
        check('scaling_target', lambda v: is_num(v) and v > 0, 'a number > 0')
        for key in ('scaling_warmup', 'order_y', 'order_u'):
            check(key, lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 1,
                  'an integer >= 1')
        for key in ('output_range', 'input_range'):
            check(key, lambda v: v is None or (isinstance(v, (list, tuple)) and all(
                isinstance(r, (list, tuple)) and len(r) == 2 and all(is_num(x) for x in r)
                and abs(r[0]) < 1e300 and abs(r[1]) < 1e300 and r[1] > r[0] for r in v)),
                  'null or a list of [lo, hi] per channel with lo < hi, finite')
        if self.scaling == 'declared' and self.output_range is None \
                and self.input_range is None:
            raise ValueError("scaling='declared' is not allowed without output_range or "
                             'input_range; expected a list of [lo, hi] per channel')
        if self.trace_max is not None and self.trace_min is not None \
                and self.trace_min >= self.trace_max:
            raise ValueError(f'trace_min={self.trace_min!r} is not allowed; expected a number '
                             f'below trace_max={self.trace_max!r}')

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

    candidates = []
    root = os.environ.get('SERNN_ROS_ROOT')
    if root:
        candidates.append(Path(root) / 'config' / sub)
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
        try:
            candidates.append(Path(get_package_share_directory(package)) / 'config' / sub)
        except PackageNotFoundError:
            pass
    except ImportError:
        pass
    here = Path(os.path.realpath(__file__)).parent
    candidates += [parent / 'config' / sub for parent in [here, *here.parents]]
    for candidate in candidates:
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
