"""``LoqController``: the LOQ self-tuning controller of thesis chapter 7, and its baselines.

Plain numpy, no ROS.  One call per sample::

    ctrl = LoqController(ControllerConfig.from_dict(params), reference, model=None)
    tau_k = ctrl.compute(k, ydot_k, snapshot)    # snapshot: A, B, C, E_o of sample k

Modes: ``loq`` (the law of :mod:`loq_controller.control_law` with the
start-up measures of :mod:`loq_controller.startup`), ``pd`` (fixed gains, no
model), ``computed_torque`` (oracle, needs the simulator's model object).

Presets: ``default`` (nothing per arm: every measure this package found
useful, the start-up, safe law and dither derived from the controller's own
measurements), ``puma3`` (the start-up and safe PD tuned by hand for the
thesis's PUMA 3: the default before the tenth session, kept by the thesis
scenarios) and ``thesis`` (the pure law 7.4 as derived, every extension off).
Parameters given with a preset override it.
"""

import dataclasses

import numpy as np
from sernn_ident.activation import Activation
from sernn_node_common.parameter_table import ParameterError, check_value
from sernn_ident.scaling import snapshot_scales, snapshot_taps, split_input_weights

from .baselines import ComputedTorqueController, PDController
from .control_law import loq_control, loq_target, position_slope
from .derived_gains import (StartupProbe, TrustedInertia, dither_sigma, effective_inertia,
                            input_gain, safe_gains)
from .delay_compensation import OneSampleAhead, delayed_ahead, positions_ahead
from .parameters import CONFIG_PARAMETERS
from .position_estimate import PositionIntegrator
from .rejoin import RejoinReference
from .horizon_law import horizon_control
from .smooth_law import (IdentifierObserver, approach_target, increment_weight,
                         loq_control_smooth)
from .startup import LOQ, STARTUP, Supervisor

_RUNTIME = ('Q', 'R', 'rho')


@dataclasses.dataclass
class ControllerConfig:
    """Every parameter of the controller (units SI; per-joint lists may be scalars).

    Attributes
    ----------
    mode : str
        ``loq``, ``pd`` or ``computed_torque``.
    n_joints : int
        P = M, joints controlled.
    Ts : float
        Sampling period [s].
    q0 : list of float
        Known initial (rest) position Y(0) the integrator starts from [rad].
    activation_a, activation_b, clip_eps : float
        g of the identifier (must equal the identifier's).
    Q, R, rho : list of float
        Diagonals of the LOQ weights (eq. 7.1): tracking Q > 0, effort
        R >= 0 [1/(N m)^2], position-over-velocity rho >= 0 [1/s]; rho 30 by
        default (docs/results/arms.md: with encoders 20 loses to a tuned PD), 20 in
        the ``puma3`` and ``thesis`` presets.
    torque_limit : list of float
        Actuator limit per joint [N m] (the simulator's).
    clip_torque : bool
        Clip the command to ``torque_limit`` (the simulator saturates anyway;
        off in ``thesis``).
    reference_prediction : str
        ``exact``: q_d((k+1) Ts) from the reference; ``euler``: the thesis's
        ``Y_d(k+1) = Y_d(k) + ydot_d(k) Ts``.
    position_observation : str
        ``linearised`` (default): p = ginv'(0) position = 2 position / (a b),
        ginv linearised at 0: the weight eq. 7.1 gives small angles, for any
        angle; ``ginv``: p = ginv(position) as eq. 7.1 (presets ``puma3``,
        ``thesis``; needs |position| < b); ``linear``: p = position.
    position_source : str
        ``integrated``: Y(k) from the measured velocity (eq. 2.48, the
        thesis: no position sensor); ``measured``: Y(k) is the encoder
        reading passed to :meth:`LoqController.compute` (an option beyond the
        thesis, to show what a position measurement buys).
    effort_weight : str
        ``absolute``: R is the matrix of eq. 7.1 (thesis); ``relative``: the
        effort weight of joint j is ``R_j (B Q B^T)_jj`` of the current
        snapshot, so R_j is the fraction by which the one-step (dead-beat)
        correction is shortened, ``1 / (1 + R_j)``, whatever the joint's inertia.
    velocity_blend : float
        K in (0, 1]: the law uses ``ydot(k) - (1 - K) E_o(k)``, i.e. the
        identifier's prediction yhat(k) corrected by K times the measured
        innovation (a fixed-gain observer), in place of the noisy measured
        ydot(k); 1 = the measured velocity (thesis).
    velocity_approach : list of float
        beta_j in (0, 1]: the law asks the model for the fraction beta of the
        one-step velocity correction, from the torque that holds the present
        velocity (:mod:`.smooth_law`); 1 = dead-beat (thesis).
    increment_weight : list of float
        s_j >= 0: the cost gets ``||U - U(k-1)||_S^2``, ``S = diag(s_j (B Q
        B^T)_jj)`` (:mod:`.smooth_law`); 0 = off (thesis).
    velocity_observer_gain : float
        K in (0, 1] of the observer on the identifier's one-step prediction
        whose estimate replaces ydot(k) and E_o(k) in the law
        (:class:`.smooth_law.IdentifierObserver`); 1 = measured (thesis);
        default 0.5 (issue 17: docs/results/chatter.md).
    horizon : int
        N: minimise the cost of the next N samples over a plan of N torques,
        with the torque-change weight ``increment_weight``, and send the first
        (:mod:`.horizon_law`); 1 = one sample (thesis).
    pd_kp, pd_kd, pd_ki : list of float
        PD baseline gains (mode ``pd``, and the safe law with ``safe_law:
        fixed``) [N m/rad], [N m s/rad], [N m/(rad s)]; 0 (default, with
        ``startup_law: probed``): derived from the probe's measured inertia;
        the ``puma3`` preset's are tuned by hand for the PUMA 3.
    safe_law : str
        ``fixed``: the safe law is the PD ``pd_kp``, ``pd_kd``;
        ``identified``: that PD in the start-up phase, after it (the
        supervisor's fallbacks) gains from the identified model, ``kd =
        safe_velocity_gain m / Ts``, ``kp = safe_position_gain kd / Ts``,
        ``ki = safe_integral_gain kp / Ts`` (:mod:`.derived_gains`), with m
        at most ``pd_kd Ts / safe_velocity_gain`` (the start-up PD's own
        inertia scale).
    safe_position_torque : float
        b: the safe law's (and mode ``pd``'s) proportional term is clipped to
        ``b torque_limit`` (:class:`.baselines.PDController`); 0 = unbounded.
    safe_rejoin_bandwidth : float
        f [Hz]: the safe law tracks a critically damped path from the arm's
        state to the reference, started when it takes over (the first
        sample, each fallback; :mod:`.rejoin`); 0 = the reference itself.
    safe_velocity_gain, safe_position_gain, safe_integral_gain : list of float
        kappa_d, kappa_p, kappa_i of the derived safe law: fractions of a
        velocity error removed, of a position error turned into a velocity
        correction, and of the proportional torque integrated, per sample.
    safe_integral_fraction : float
        Bound of the derived law's integral torque, fraction of ``torque_limit``.
    inertia_growth : float
        Largest factor per sample by which the trusted identified inertia
        may grow.
    startup_law : str
        ``fixed``: the start-up law is the safe law's PD; ``probed``: a
        probe sized from the torque limits (:class:`.derived_gains.StartupProbe`)
        measures each joint's input gain, and the start-up PD's gains (and
        the safe law's after it, unless ``safe_law: identified``) follow from
        it; the start-up lasts until every joint's gain is measured (``probe_precision``).
    probe_floor, probe_ramp_rate, probe_torque_fraction : float
        The probe's first amplitude and cap (fractions of ``torque_limit``)
        and its growth per sample.
    probe_velocity : list of float
        Velocity change per sample [rad/s] of the probe once the joint's
        response is known.
    probe_estimator : str
        How the probe's response is measured: ``integrated`` (the velocity
        against the integrated applied torque,
        :class:`.derived_gains.IntegratedTorqueResponse`) or ``one_step``
        (each probe against the next velocity change: the first version).
    probe_precision : float
        The probe stops when every joint's gain is known to this relative
        confidence half-width (``t se <= probe_precision |G|``; 1: as soon as
        it is significant, the first version's rule).
    probe_velocity_step : float
        ``startup_law: probed``, once the probe has stopped: the command's
        departure from the safe law per joint bounded to ``m_j v / Ts`` (m_j the
        probe's inertia), so that it changes the velocity by at most ``v`` [rad/s]
        per sample more than the safe law would; 0 = off. Against a
        hand-over on a badly identified light joint (docs/results/arms.md).
    pd_integral_limit : float
        Bound on the PID integral torque [N m].
    ct_kp, ct_kd : list of float
        Computed-torque outer loop [1/s^2], [1/s].
    startup : bool
        Start-up PD phase with blended hand-over (see :mod:`.startup`).
    startup_min_time : float
        Shortest start-up phase [s].
    startup_error_threshold : float
        Running RMS of E_o below which the LOQ law takes over [rad/s].
    error_window : float
        Time constant of that running RMS [s].
    blend_time : float
        Duration of the linear hand-over ramp [s].
    supervisor : bool
        Fallback to the safe law on implausible torque or error.
    supervisor_torque_ratio : float
        |U*_j| above this times torque_limit_j counts as implausible.
    supervisor_samples : int
        Consecutive implausible samples that trigger the fallback.
    supervisor_error_threshold : float
        Running RMS of E_o that triggers the fallback [rad/s].
    supervisor_position_error : float
        Max |Y - q_d| that triggers the fallback [rad].
    supervisor_hold_time : float
        Least time in fallback before a new hand-over [s].
    torque_rate_limit : float
        Max |dU/dt| per joint [N m/s] while the LOQ torque has a share
        (alpha > 0; the safe law is never rate limited); 0 = off.
    weight_filter_time : float
        Time constant [s] of a first-order low-pass on the snapshot's A, B,
        C before the law uses them (damps jumps of the estimate, e.g. at
        covariance resets); 0 = off (thesis: the latest weights).
    b_min_singular_ratio : float
        Floor the singular values of B at this fraction of the largest
        before the law uses it (projection away from singular); 0 = off.
    dither_amplitude : list of float
        Fixed part of the standard deviation of a Gaussian PE dither added
        to the torque [N m].
    dither_velocity : list of float
        Identified part of it: the velocity change per sample [rad/s] the
        dither causes through the identified model (``m / Ts`` times it),
        at most ``dither_torque_fraction`` of the torque limit.
    dither_torque_fraction : float
        Bound of the identified dither as a fraction of ``torque_limit``.
    dither_time : float
        Dither only during the first dither_time seconds; 0 = always.
    dither_seed : int
        Seed of the dither generator.
    delay_compensation : str
        ``none``: the command of sample k is computed for state k (lockstep,
        the thesis); ``predict``: for the state at k+1, predicted with the
        snapshot's model from u(k-1) (:mod:`.delay_compensation`; the command
        acts one sample late in realtime); ``auto``: ``predict`` when the
        node runs with ``loop_mode: realtime``, else (and in the core) ``none``.
    delay_trust : str
        With ``predict``, when a joint's prediction is the model's (else its
        velocity is held): ``compare``, while the model's recent one-step error
        is below holding's; ``threshold``, while its RMS is below
        ``startup_error_threshold`` (the first reading).
    """

    mode: str = 'loq'
    n_joints: int = 3
    Ts: float = 0.01
    q0: list = dataclasses.field(default_factory=lambda: [0.0])
    activation_a: float = 1.0
    activation_b: float = 3.0
    clip_eps: float = 1e-6
    Q: list = dataclasses.field(default_factory=lambda: [1.0])
    R: list = dataclasses.field(default_factory=lambda: [1e-6])
    rho: list = dataclasses.field(default_factory=lambda: [30.0])
    torque_limit: list = dataclasses.field(default_factory=lambda: [97.6, 186.4, 89.4])
    clip_torque: bool = True
    reference_prediction: str = 'exact'
    position_observation: str = 'linearised'
    position_source: str = 'integrated'
    effort_weight: str = 'absolute'
    velocity_blend: float = 1.0
    velocity_approach: list = dataclasses.field(default_factory=lambda: [1.0])
    increment_weight: list = dataclasses.field(default_factory=lambda: [0.0])
    velocity_observer_gain: float = 0.5
    horizon: int = 1
    pd_kp: list = dataclasses.field(default_factory=lambda: [0.0])
    pd_kd: list = dataclasses.field(default_factory=lambda: [0.0])
    pd_ki: list = dataclasses.field(default_factory=lambda: [0.0])
    pd_integral_limit: float = 50.0
    ct_kp: list = dataclasses.field(default_factory=lambda: [400.0])
    ct_kd: list = dataclasses.field(default_factory=lambda: [40.0])
    safe_law: str = 'fixed'
    safe_rejoin_bandwidth: float = 0.0
    safe_position_torque: float = 0.0
    safe_velocity_gain: list = dataclasses.field(default_factory=lambda: [0.45])
    safe_position_gain: list = dataclasses.field(default_factory=lambda: [0.3])
    safe_integral_gain: list = dataclasses.field(default_factory=lambda: [0.05])
    safe_integral_fraction: float = 0.5
    inertia_growth: float = 1.05
    startup_law: str = 'probed'
    probe_floor: float = 1e-6
    probe_ramp_rate: float = 4.0
    probe_torque_fraction: float = 0.5
    probe_velocity: list = dataclasses.field(default_factory=lambda: [0.05])
    probe_estimator: str = 'integrated'
    probe_precision: float = 0.3
    probe_velocity_step: float = 1.0
    startup: bool = True
    startup_min_time: float = 0.3
    startup_error_threshold: float = 0.3
    error_window: float = 0.1
    blend_time: float = 0.3
    supervisor: bool = True
    supervisor_torque_ratio: float = 2.0
    supervisor_samples: int = 5
    supervisor_error_threshold: float = 1.0
    supervisor_position_error: float = 0.3
    supervisor_hold_time: float = 0.3
    torque_rate_limit: float = 0.0
    weight_filter_time: float = 0.0
    b_min_singular_ratio: float = 0.01
    dither_amplitude: list = dataclasses.field(default_factory=lambda: [0.0])
    dither_velocity: list = dataclasses.field(default_factory=lambda: [0.005])
    dither_torque_fraction: float = 0.02
    dither_time: float = 0.0
    dither_seed: int = 0
    delay_compensation: str = 'auto'
    delay_trust: str = 'compare'

    def __post_init__(self):
        self.validate()

    def validate(self):
        """Check every parameter by its row of :data:`loq_controller.parameters.CONFIG_PARAMETERS`.

        Per-joint values become lists of ``n_joints`` floats; raises
        ``ValueError`` naming key, value and what is allowed.
        """
        n_spec, = (spec for spec in CONFIG_PARAMETERS if spec.name == 'n_joints')
        n = check_value(n_spec, self.n_joints)
        for spec in CONFIG_PARAMETERS:
            value = check_value(spec, getattr(self, spec.name), n)
            setattr(self, spec.name, value.tolist() if spec.kind == 'double_array' else value)
        if any(abs(q) >= self.activation_b for q in self.q0) \
                and self.position_observation == 'ginv' and self.mode == 'loq':
            raise ParameterError('q0', self.q0, f'|q0| < activation_b={self.activation_b} '
                                 'with position_observation=ginv (or linearised, the '
                                 'default: any angle)')

    @classmethod
    def from_dict(cls, d, preset=None):
        """Build and validate from a mapping; unknown keys are errors.

        Parameters
        ----------
        d : dict or None
            Parameters; the key ``preset`` (a name of :data:`PRESETS`) selects
            the base values the others override.
        preset : str, optional
            Same as ``d['preset']``.

        Returns
        -------
        ControllerConfig
        """
        d = dict(d or {})
        preset = d.pop('preset', preset) or 'default'
        if preset not in PRESETS:
            raise ValueError(f'preset={preset!r} is not allowed; expected one of '
                             f'{", ".join(PRESETS)}')
        names = [f.name for f in dataclasses.fields(cls)]
        for key in d:
            if key not in names:
                raise ValueError(f'{key}={d[key]!r} is not allowed: unknown parameter; '
                                 f'expected one of preset, {", ".join(names)}')
        values = dict(PRESETS[preset])
        values.update(d)
        for f in dataclasses.fields(cls):  # YAML ints where floats belong
            v = values.get(f.name)
            if f.type is float and isinstance(v, int) and not isinstance(v, bool):
                values[f.name] = float(v)
        return cls(**values)

    def to_dict(self):
        """Plain dict of all parameters."""
        return dataclasses.asdict(self)


#: The start-up and safe PD, and the dither, tuned by hand for the thesis's PUMA 3
#: (the default up to the ninth session; the thesis scenarios keep it).
PUMA3 = {
    'startup_law': 'fixed', 'pd_kp': [3000.0, 6000.0, 300.0], 'pd_kd': [100.0, 200.0, 3.0],
    'dither_amplitude': [2.0, 4.0, 0.2], 'dither_velocity': 0.0, 'probe_velocity_step': 0.0,
    'position_observation': 'ginv', 'rho': [20.0],
}

#: Named parameter sets.  ``default``: the dataclass's values, nothing per arm (issue 12,
#: docs/results/arms.md: the probed start-up, the safe law and the dither from the
#: controller's own measurements, the hand-over bounded through the probe's inertia; with
#: the identifier's scaling auto, its node default).  ``puma3``: :data:`PUMA3`.
#: ``thesis``: the pure law of eq. 7.4 (as derived), with the thesis's own readings; every
#: extension off (on the ``puma3`` values, as before the default changed).
PRESETS = {
    'default': {},
    'puma3': PUMA3,
    'thesis': {
        **PUMA3,
        'startup': False, 'supervisor': False, 'clip_torque': False,
        'torque_rate_limit': 0.0, 'b_min_singular_ratio': 0.0, 'weight_filter_time': 0.0,
        'dither_amplitude': 0.0, 'reference_prediction': 'euler',
        'position_observation': 'ginv', 'effort_weight': 'absolute', 'velocity_blend': 1.0,
        'velocity_approach': 1.0, 'increment_weight': 0.0, 'velocity_observer_gain': 1.0,
        'horizon': 1,
    },
    # the ninth session's name of what is now the default (kept for configs that name it)
    'any_arm': {},
}


class LoqController:
    """The controller core: reference, position integrator, law, safe law, supervisor.

    Parameters
    ----------
    config : ControllerConfig
    reference : callable
        ``reference(t) -> (q_d, qd_d)``, shapes (P,), e.g.
        :class:`loq_controller.references.Reference`.
    model : object, optional
        The simulator's model object; required for ``computed_torque``.

    Attributes
    ----------
    position : numpy.ndarray, shape (P,)
        The controller's integrated position Y(k) [rad].
    last : dict
        Diagnostics of the last :meth:`compute`: ``u_loq``, ``u_safe``,
        ``alpha``, ``phase``, ``q_d``, ``qd_d`` (the reference of sample k,
        also with ``delay_compensation: predict``, whose law uses the one of
        k+1: ``q_d_ahead``, ``qd_d_ahead``, with ``Y_ahead``, ``ydot_ahead``),
        ``rate_limited``, ...
    """

    def __init__(self, config, reference, model=None):
        self.cfg = config
        self.reference = reference
        self.model = model
        cfg = config
        if cfg.mode == 'computed_torque' and model is None:
            raise ValueError('mode=computed_torque needs the simulator model object '
                             '(model=sim.model)')
        self.activation = Activation(cfg.activation_a, cfg.activation_b, cfg.clip_eps)
        # p = slope * position, unless positions are observed through ginv itself (7.1)
        self._position_slope = (None if cfg.position_observation == 'ginv' else
                                position_slope(self.activation, cfg.position_observation))
        self.integrator = PositionIntegrator(cfg.q0, cfg.Ts)
        self.pd = PDController(
            cfg.pd_kp, cfg.pd_kd, cfg.pd_ki, cfg.Ts, cfg.pd_integral_limit,
            position_torque_bound=(cfg.safe_position_torque * np.asarray(cfg.torque_limit)
                                   if cfg.safe_position_torque > 0.0 else None))
        self.rejoin = (RejoinReference(cfg.safe_rejoin_bandwidth, cfg.Ts)
                       if cfg.safe_rejoin_bandwidth > 0.0 else None)
        self.ct = (ComputedTorqueController(model, cfg.ct_kp, cfg.ct_kd)
                   if model is not None else None)
        self.supervisor = Supervisor(cfg)
        self.trusted_inertia = TrustedInertia(cfg.n_joints, cfg.inertia_growth)
        self.inertia = None
        self._dither = np.zeros(cfg.n_joints)
        self.probe = StartupProbe(
            cfg.n_joints, cfg.Ts, cfg.torque_limit, cfg.probe_floor, cfg.probe_ramp_rate,
            cfg.probe_torque_fraction, cfg.probe_velocity, seed=cfg.dither_seed + 1,
            estimator=cfg.probe_estimator, precision=cfg.probe_precision,
            delay=1 if cfg.delay_compensation == 'predict' else 0,
        ) if cfg.startup_law == 'probed' and cfg.startup else None
        self._probing = self.probe is not None
        self._known = np.zeros(cfg.n_joints, dtype=bool)
        self.supervisor.ready = not self._probing
        self._rng = np.random.default_rng(cfg.dither_seed)
        self.set_weights(Q=cfg.Q, R=cfg.R, rho=cfg.rho)
        self._u_prev = np.zeros(cfg.n_joints)
        # delay_compensation predict: the torque acting over k-1 -> k (u_acting of k-1)
        self._u_acting_prev = np.zeros(cfg.n_joints)
        self._weights_filtered = None
        self.observer = (IdentifierObserver(cfg.velocity_observer_gain, self.activation)
                         if cfg.velocity_observer_gain < 1.0 else None)
        self._to_identifier_units = None
        self._delayed_next = None        # d(k+1) of the tapped delays (delay compensation)
        self.ahead = OneSampleAhead(self.activation, cfg.Ts, cfg.error_window,
                                    cfg.startup_error_threshold, trust=cfg.delay_trust)
        self._k_expected = 0
        self.nonfinite_count = 0
        self.missing_snapshot_count = 0
        self.last = {}

    # -- run-time parameters -------------------------------------------------
    def set_weights(self, Q=None, R=None, rho=None):
        """Change the LOQ weights Q, R, rho (diagonals, (P,) or scalar) at run time.

        Raises ``ValueError`` (naming the parameter) for invalid values and
        changes nothing in that case.
        """
        changes = {k: v for k, v in (('Q', Q), ('R', R), ('rho', rho)) if v is not None}
        trial = dataclasses.replace(self.cfg, **changes)  # validates
        for key in _RUNTIME:
            setattr(self.cfg, key, getattr(trial, key))
        self.Q = np.diag(self.cfg.Q)
        self.R = np.diag(self.cfg.R)
        self.rho = np.asarray(self.cfg.rho)
        self._rho_matrix = np.diag(self.rho)      # loq_target's diag(rho), once per change

    @property
    def position(self):
        return self.integrator.position

    # -- one sample ------------------------------------------------------------
    def compute(self, k, ydot_k, snapshot, position_k=None, u_acting=None):
        """Torque U(k) for sample k.

        Parameters
        ----------
        k : int
            Sample index; must be called for k = 0, 1, 2, ... in order.
        ydot_k : array_like, shape (P,)
            Measured joint velocity at k [rad/s].
        snapshot : mapping or None
            The identifier's update of sample k: ``A`` (P, P), ``B`` (M, P),
            ``C`` (P, P), ``E_o`` (P,) or (P, 1); a
            :class:`sernn_node_common.weight_snapshot.WeightSnapshot` works.  ``None``
            (no weights yet): the safe law.
        position_k : array_like, shape (P,), optional
            Measured joint position at k [rad]; used (and required) only with
            ``position_source: measured``.
        u_acting : array_like, shape (M,), optional
            ``delay_compensation: predict``: the torque acting over k -> k+1
            (the command sent last); default: the last one computed.

        Returns
        -------
        numpy.ndarray, shape (M,)
            Joint torque command [N m], finite.
        """
        cfg = self.cfg
        if k != self._k_expected:
            raise ValueError(f'compute() for k={k}, expected k={self._k_expected} '
                             '(one call per sample, in order)')
        self._k_expected += 1
        ydot = np.asarray(ydot_k, dtype=float).reshape(-1)
        t = k * cfg.Ts
        # Y(k) by the trapezoidal rule (2.48), or the encoder; Y(k+1) by (7.5)
        if cfg.position_source == 'measured':
            if position_k is None:
                raise ValueError('position_source=measured needs the measured position '
                                 '(compute(..., position_k=...))')
            Y = self.integrator.update(ydot, measured_position=position_k)
        else:
            Y = self.integrator.update(ydot)
        Y_measured, ydot_measured = Y, ydot
        ahead = cfg.delay_compensation == 'predict'
        # U(k-1), the torque applied over k-1 -> k: behind the delay the one acting then
        u_applied = self._u_acting_prev if ahead else self._u_prev
        if ahead:
            # the command acts from k+1 on: compute it for the state predicted there
            u_now = self._u_prev if u_acting is None else np.asarray(u_acting, dtype=float)
            self._u_acting_prev = u_now
            ydot_next = self.ahead.predict(snapshot, ydot, u_now)
            self._delayed_next = None if snapshot is None else \
                delayed_ahead(snapshot, ydot, u_now)
            Y, Y_next = positions_ahead(Y, ydot, ydot_next, cfg.Ts)
            ydot, t = ydot_next, t + cfg.Ts
        else:
            Y_next = self.integrator.predict()
        q_d, qd_d = self.reference(t)
        q_d_next, qd_d_next = self.reference(t + cfg.Ts)
        if cfg.reference_prediction == 'euler':
            # Y_d(k+1) = Y_d(k) + ydot_d(k) Ts   (thesis, under eq. 7.1)
            q_d_next = q_d + qd_d * cfg.Ts
        if cfg.mode == 'loq':
            self._identify_inertia(ydot, snapshot, ydot_measured, u_applied)
            if cfg.horizon > 1:
                # Y_d(k+i), ydot_d(k+i), i = 1..N (horizon_law.py)
                self._horizon_reference = np.array(
                    [self.reference(t + i * cfg.Ts) for i in range(1, cfg.horizon + 1)])
        info = {'k': k, 'q_d': q_d, 'qd_d': qd_d, 'Y': Y_measured.copy()}
        if ahead:
            # the law's reference is that of k+1; the diagnostics keep sample k's (a
            # tracking error of Y(k) or q(k) against reference(k+1) is one sample off)
            q_d_k, qd_d_k = self.reference(k * cfg.Ts)
            info.update(q_d=q_d_k, qd_d=qd_d_k, q_d_ahead=q_d, qd_d_ahead=qd_d,
                        Y_ahead=Y.copy(), ydot_ahead=ydot.copy())

        if cfg.mode == 'pd':
            u = u_safe = self._safe(k == 0, q_d, qd_d, qd_d_next, Y, ydot, info)
            info.update(phase='pd', alpha=0.0)
        elif cfg.mode == 'computed_torque':
            # qdd_d(k) ~= (qd_d(k+1) - qd_d(k)) / Ts
            qdd_d = (qd_d_next - qd_d) / cfg.Ts
            u = self.ct.compute(q_d, qd_d, qdd_d, Y, ydot)
            info.update(phase='computed_torque', alpha=0.0)
        else:
            u_loq, E_o = self._loq(ydot, snapshot, qd_d_next, Y_next, q_d_next, ahead)
            info['u_loq'] = u_loq
            fallbacks = self.supervisor.fallback_count
            alpha = self.supervisor.step(t, E_o, u_loq, Y - q_d)
            info.update(phase=self.supervisor.phase, alpha=alpha)
            # the safe law takes over at the first sample and at each fallback
            u_safe = self._safe(k == 0 or self.supervisor.fallback_count > fallbacks,
                                q_d, qd_d, qd_d_next, Y, ydot, info)
            if not cfg.startup and not cfg.supervisor:
                alpha = 1.0
            if alpha <= 0.0 or not np.isfinite(u_loq).all():
                u = u_safe if (cfg.startup or cfg.supervisor) else np.zeros_like(u_safe)
            else:
                # blended hand-over: u = (1 - alpha) u_safe + alpha U*
                u = (1.0 - alpha) * u_safe + alpha * u_loq
                if cfg.probe_velocity_step > 0.0 and self.probe is not None \
                        and not self._probing:
                    # |u - u_safe| <= m v / Ts: at most v more velocity change per sample
                    bound = self.probe.inertia * cfg.probe_velocity_step / cfg.Ts
                    u = u_safe + np.clip(u - u_safe, -bound, bound)
            sigma = self._dither_sigma()
            if (sigma > 0.0).any() and (cfg.dither_time == 0.0 or t < cfg.dither_time):
                # persistently exciting dither, N(0, sigma_d^2) per joint
                self._dither = self._rng.standard_normal(cfg.n_joints) * sigma
                u = u + self._dither
            else:
                self._dither = np.zeros(cfg.n_joints)
            if self._probing:
                u = u + self.probe.probe()      # start-up probe (derived_gains.StartupProbe)
        u = self._finish(u, rate_limit=cfg.mode == 'loq' and info.get('alpha', 0.0) > 0.0)
        info['u'] = u
        self.last = info
        return u

    def _safe(self, takes_over, q_d, qd_d, qd_d_next, Y, ydot, info):
        """The safe law's torque (PD) on the reference, or on the rejoin path
        (:mod:`.rejoin`) restarted at the arm's state when the safe law ``takes_over``."""
        if self.rejoin is not None:
            if takes_over:
                # bumpless: the path starts where the PD's torque is the last command,
                # Kp (q_r - Y) = U(k-1) with v_r = ydot (a PD that holds gravity does so
                # by its position error; a path started at Y would drop that torque)
                with np.errstate(divide='ignore', invalid='ignore'):
                    offset = np.where(self.pd.kp > 0, self._u_prev / self.pd.kp, 0.0)
                self.rejoin.start(Y + offset, ydot)
            # qdd_d(k) ~= (qd_d(k+1) - qd_d(k)) / Ts
            q_d, qd_d = self.rejoin.step(q_d, qd_d, (qd_d_next - qd_d) / self.cfg.Ts)
            info.update(q_rejoin=q_d, qd_rejoin=qd_d)
        u_safe = self.pd.compute(q_d, qd_d, Y, ydot)
        info['u_safe'] = u_safe
        return u_safe

    def _identify_inertia(self, ydot, snapshot, ydot_measured, u_applied):
        """The inertia m (the start-up probe's, or the trusted one of the snapshot's B)
        and the safe law's gains of this sample.  ``ydot``: the velocity the command
        meets (predicted behind the delay); the probe learns from the measured
        ``ydot_measured`` and ``u_applied``, the torque applied over k-1 -> k."""
        cfg = self.cfg
        in_startup = self.supervisor.phase == STARTUP
        if self._probing:
            if in_startup and not np.all(self._known):
                # start-up: gains from the probe's inertia (upper confidence bound of G)
                self.probe.update(ydot_measured, u_applied)
                self.inertia = self.probe.inertia
                self._known = self._known | self.probe.precise
                self._set_derived_gains(self.inertia)
                return
            self._probing = False          # every joint's response known: the probe stops
            self.probe.stop()
            self.supervisor.ready = True
        if self.probe is not None and cfg.safe_law == 'fixed':
            return      # the start-up's inertia and gains stay (the probe's safe law)
        if cfg.safe_law == 'fixed' and not any(cfg.dither_velocity):
            return
        if snapshot is not None:
            B_u, _ = split_input_weights(snapshot['B'], cfg.n_joints)
            G = input_gain(B_u, self.activation, ydot, snapshot_scales(snapshot))
            monitor = self.supervisor.monitor
            trusted = self.supervisor.phase == STARTUP or \
                monitor.rms <= cfg.startup_error_threshold
            m = self.trusted_inertia.update(effective_inertia(G, cfg.Ts), trusted=trusted)
            if m is not None and (any(cfg.pd_kd) or self.probe is not None):
                # never above the start-up's inertia: the probe's, or m <= kd Ts / kappa_d
                with np.errstate(divide='ignore', invalid='ignore'):
                    bound = self.probe.inertia if self.probe is not None else \
                        np.asarray(cfg.pd_kd) * cfg.Ts / np.asarray(cfg.safe_velocity_gain)
                m = np.minimum(m, np.where(np.isfinite(bound) & (bound > 0), bound, np.inf))
                self.trusted_inertia.value = m.copy()
            if m is not None:
                self.inertia = m
        if cfg.safe_law == 'fixed' or in_startup:
            self.pd.kp = np.asarray(cfg.pd_kp, dtype=float)
            self.pd.kd = np.asarray(cfg.pd_kd, dtype=float)
            self.pd.ki = np.asarray(cfg.pd_ki, dtype=float)
            self.pd.integral_limit = cfg.pd_integral_limit
        else:
            self._set_derived_gains(self.inertia if self.inertia is not None
                                    else np.zeros(cfg.n_joints))

    def _set_derived_gains(self, m):
        """The safe law's PID from the inertia m (derived_gains.safe_gains)."""
        cfg = self.cfg
        self.pd.kp, self.pd.kd, self.pd.ki = safe_gains(
            m, cfg.Ts, cfg.safe_velocity_gain, cfg.safe_position_gain, cfg.safe_integral_gain)
        self.pd.integral_limit = cfg.safe_integral_fraction * np.asarray(cfg.torque_limit)

    def _dither_sigma(self):
        """Dither standard deviation per joint: fixed part + identified part [N m]."""
        cfg = self.cfg
        sigma = np.asarray(cfg.dither_amplitude, dtype=float)
        if self._probing:
            return sigma
        if self.inertia is not None and any(cfg.dither_velocity) and \
                self.supervisor.phase != STARTUP:
            sigma = sigma + dither_sigma(self.inertia, cfg.Ts, cfg.dither_velocity,
                                         cfg.torque_limit, cfg.dither_torque_fraction)
        return sigma

    def _loq(self, ydot, snapshot, qd_d_next, Y_next, q_d_next, ahead=False):
        """U*(k) of eq. 7.4 (corrected); NaN vector if no snapshot.

        ``ahead``: ``ydot`` is the predicted ydot_hat(k+1), whose E_o is taken
        as its mean, 0 (the snapshot's E_o is returned for the supervisor).

        Tapped delays (snapshot blocks ``input_orders``, ``delayed_input``;
        :mod:`sernn_ident.scaling`): the decision is the current torque U(k)
        (the first M rows of B, ``B_u``); the delayed inputs and outputs d(k)
        are known and enter the target through ``B_d^T d(k)``.
        """
        cfg = self.cfg
        n = cfg.n_joints
        if snapshot is None:
            self.missing_snapshot_count += 1
            if self.observer is not None:
                self.observer.reset()
            return np.full(n, np.nan), np.full(n, np.inf)
        A = np.asarray(snapshot['A'], dtype=float)
        B = np.asarray(snapshot['B'], dtype=float)
        C = np.asarray(snapshot['C'], dtype=float)
        E_o = np.asarray(snapshot['E_o'], dtype=float).reshape(-1)
        if cfg.weight_filter_time > 0.0:
            lam = min(1.0, cfg.Ts / cfg.weight_filter_time)
            if self._weights_filtered is None:
                self._weights_filtered = [A.copy(), B.copy(), C.copy()]
            else:
                # W_f(k) = W_f(k-1) + lam (W(k) - W_f(k-1)),  lam = Ts / tau
                for W_f, W in zip(self._weights_filtered, (A, B, C)):
                    W_f += lam * (W - W_f)
            A, B, C = (W.copy() for W in self._weights_filtered)
        taps = snapshot_taps(snapshot)
        free = free_raw = None
        if taps is not None:
            # x(k) = [u_s(k); d(k)]: the decision multiplies B_u, d(k) is known
            B, B_d = split_input_weights(B, n)
            free = B_d.T @ (self._delayed_next if ahead else taps.delayed)
            _, B_d_raw = split_input_weights(snapshot['B'], n)
            free_raw = B_d_raw.T @ taps.delayed
        if cfg.b_min_singular_ratio > 0.0:
            # B <- U diag(max(s, ratio s_max)) V^T   (projection away from singular)
            U_, s, Vt = np.linalg.svd(B)
            s = np.maximum(s, cfg.b_min_singular_ratio * s[0])
            B = (U_ * s) @ Vt
        act = self.activation
        if cfg.velocity_blend < 1.0 and not ahead:
            # ydot_hat(k) = yhat(k) + K (ydot(k) - yhat(k)) = ydot(k) - (1 - K) E_o(k)
            ydot = ydot - (1.0 - cfg.velocity_blend) * E_o
        scales = snapshot_scales(snapshot)
        E_m = np.zeros_like(E_o) if ahead else E_o
        if scales is not None:
            # the weights act on scaled signals (sernn_ident.scaling): y_s = (y - o_y) / s_y,
            # E_s = E_o / s_y, positions / s_y; qd_d goes through the same map
            s_y, o_y = scales.y_scale, scales.y_offset
            ydot, E_m = (ydot - o_y) / s_y, E_m / s_y
            qd_d_next = (qd_d_next - o_y) / s_y
            Y_next, q_d_next = Y_next / s_y, q_d_next / s_y
        if self.observer is not None and not ahead:
            # xhat(k) on the identifier's own one-step model replaces ydot(k), E_o(k)
            # (with ``ahead`` ydot is already the model's prediction)
            ydot, E_m = self.observer.estimate(
                ydot, np.asarray(snapshot['A'], dtype=float),
                split_input_weights(snapshot['B'], n)[0],
                np.asarray(snapshot['C'], dtype=float), E_m, free=free_raw)
            self._to_identifier_units = (
                (lambda u: u) if scales is None else
                (lambda u, s=scales: (u - s.u_offset) / s.u_scale))
        if cfg.position_observation == 'ginv':
            # v_d(k+1) = ginv(ydot_d(k+1)); p = ginv(Y(k+1)), p_d = ginv(Y_d(k+1))   (7.1)
            # (one elementwise call on the three stacked: the same numbers, a third the cost)
            v_d_next, p_next, p_d_next = act.ginv(
                np.concatenate((qd_d_next, Y_next, q_d_next))).reshape(3, n)
        else:
            # v_d(k+1) = ginv(ydot_d(k+1)); p = Y (linear) or ginv'(0) Y (linearised)
            v_d_next = act.ginv(qd_d_next)
            p_next, p_d_next = self._position_slope * Y_next, self._position_slope * q_d_next
        r = loq_target(A, C, E_m, ydot, v_d_next, p_next, p_d_next, self._rho_matrix, free)
        if any(b < 1.0 for b in cfg.velocity_approach):
            # r_beta = beta r + (1 - beta) h;  h holds v(k) = ginv(ydot(k))
            h = loq_target(A, C, E_m, ydot, act.ginv(ydot), p_next, p_next, self._rho_matrix,
                           free)
            r = approach_target(r, h, np.asarray(cfg.velocity_approach))
        if cfg.horizon > 1:
            q_h, qd_h = self._horizon_reference[:, 0], self._horizon_reference[:, 1]
            if scales is not None:
                qd_h, q_h = (qd_h - scales.y_offset) / scales.y_scale, q_h / scales.y_scale
            v_d_h = act.ginv(qd_h)
            p_d_h = act.ginv(q_h) if self._position_slope is None else \
                self._position_slope * q_h
            # the net input's part that is neither state nor torque (taps, input offset)
            held = np.zeros(n) if free is None else np.array(free, dtype=float)
            if scales is not None:
                held = held - B.T @ (scales.u_offset / scales.u_scale)
        if scales is not None:
            # B^T u_s = (B / s_u)^T u - B^T (o_u / s_u): solve for u in the user's units
            r = r + B.T @ (scales.u_offset / scales.u_scale)
            B = B / scales.u_scale[:, None]
        R = self.R
        if cfg.effort_weight == 'relative':
            # R_eff = diag(R_j (B Q B^T)_jj)
            R = np.diag(np.asarray(cfg.R) * np.diag(B @ self.Q @ B.T))
        with np.errstate(all='ignore'):
            if cfg.horizon > 1:
                # min J_N over the plan U_0..U_{N-1}; U_0 is sent (horizon_law.py)
                S = increment_weight(cfg.increment_weight, B, self.Q)
                u_loq = horizon_control(
                    A, B, held, ydot, Y_next, v_d_h, p_d_h, self._rho_matrix, self.Q, R, S,
                    self._u_prev, cfg.Ts, act, cfg.position_observation, first=C.T @ E_m)
            elif any(cfg.increment_weight):
                # min J + ||U - U(k-1)||_S^2,  S = diag(s_j (B Q B^T)_jj)
                S = increment_weight(cfg.increment_weight, B, self.Q)
                u_loq = loq_control_smooth(B, self.Q, R, S, r, self._u_prev)
            else:
                u_loq = loq_control(B, self.Q, R, r)
        return u_loq, E_o

    def _finish(self, u, rate_limit):
        """Non-finite guard, torque-rate limit (if ``rate_limit``), actuator clip."""
        cfg = self.cfg
        if not np.isfinite(u).all():
            self.nonfinite_count += 1
            u = np.where(np.isfinite(u), u, 0.0)
        if rate_limit and cfg.torque_rate_limit > 0.0 and self._k_expected > 1:
            # |U(k) - U(k-1)| <= rate_limit Ts
            step = cfg.torque_rate_limit * cfg.Ts
            u = np.clip(u, self._u_prev - step, self._u_prev + step)
        if cfg.clip_torque:
            lim = np.asarray(cfg.torque_limit)
            u = np.minimum(np.maximum(u, -lim), lim)        # np.clip's numbers, less overhead
        self._u_prev = u.copy()
        if self.observer is not None and self._to_identifier_units is not None:
            self.observer.applied(self._to_identifier_units(u))
        return u

    @property
    def phase(self):
        """Current phase (``startup``, ``blend``, ``loq``, ``fallback``; mode name otherwise)."""
        return self.supervisor.phase if self.cfg.mode == 'loq' else self.cfg.mode

    @property
    def in_loq(self):
        return self.cfg.mode == 'loq' and self.supervisor.phase == LOQ
