"""S LOQ controllers stepped at once: the LOQ law and the PD baseline on stacks (no ROS).

:class:`BatchedController` does for S runs what
:meth:`loq_controller.controller.LoqController.compute` does for one, every
array with a leading run axis S, the same operations in the same order:

* position ``Y(k)`` by the trapezoidal rule (eq. 2.48) from the known rest
  position, ``Y(k+1)`` by eq. 7.5 (:mod:`loq_controller.position_estimate`);
* the safe law ``tau = Kp (q_d - Y) + Kd (qd_d - ydot) + Ki I``
  (:class:`~.baselines.PDController`, integral clamped);
* mode ``pd``: that law;
* mode ``loq``::

      r = v_d(k+1) - A^T ydot(k) - C^T E_o(k) - rho (p(k+1) - p_d(k+1))     (7.1, 7.3)
      U*(k) = (R + B Q B^T)^-1 B Q r                                         (7.4 corrected)

  with ``v_d = ginv(ydot_d)``, ``p = ginv(Y)`` (or the linear reading), and
  the measures of the ``default`` preset, each as its switch says: the B
  singular-value floor, the velocity observer (:class:`.batched_supervisor.BatchedObserver`),
  the start-up phase and supervisor with the blended hand-over
  ``u = (1 - alpha) u_safe + alpha U*`` (:class:`.batched_supervisor.BatchedSupervisor`),
  the Gaussian dither (each run's own generator, ``dither_seed``), the
  torque-rate limit, and the options beyond them: weight filter, velocity
  blend, the smooth law's velocity approach and increment weight
  (:mod:`~.smooth_law`), the relative effort weight; without start-up and
  supervisor (``thesis``) a non-finite U* gives 0;
* the non-finite guard and, with ``clip_torque``, the clip to ``torque_limit``.

The reference is read from tables (:func:`reference_table`) filled by the
single controller's own :class:`~.references.Reference`, so the numbers are
the single controller's bit for bit (tests/test_batched_loop.py).
:func:`check_supported` refuses every other option by name (identified
dither, identified safe law, probed start-up, delay compensation, computed
torque).
"""

import numpy as np

from sernn_ident.activation import Activation

from .batched_supervisor import BatchedObserver, BatchedSupervisor
from .control_law import position_slope

__all__ = ['BatchedController', 'check_supported', 'reference_table', 'PER_RUN']

#: Options that may differ between the runs of a batch (stacked per run).
PER_RUN = ('q0', 'torque_limit', 'Q', 'R', 'rho', 'pd_kp', 'pd_kd', 'pd_ki', 'dither_seed')

#: mode -> {option: allowed values}: what the batched controller implements.
REQUIRED = {
    'pd': {'delay_compensation': ('none', 'auto'), 'safe_position_torque': (0.0,),
           'safe_rejoin_bandwidth': (0.0,)},
    'loq': {'delay_compensation': ('none', 'auto'), 'safe_position_torque': (0.0,),
            'safe_rejoin_bandwidth': (0.0,),
            'safe_law': ('fixed',), 'startup_law': ('fixed',), 'horizon': (1,)},
}
#: per-joint options that must be all zero (loq).
ZERO_LISTS = ('dither_velocity',)


def check_supported(config):
    """Raise ValueError naming the first option of ``config`` (ControllerConfig) the
    batched controller does not implement, with its value and what is supported."""
    if config.mode not in REQUIRED:
        raise ValueError(f'batched controller: controller.mode={config.mode!r} is not '
                         f'supported; supported: {", ".join(map(repr, REQUIRED))}')
    for key, allowed in REQUIRED[config.mode].items():
        value = getattr(config, key)
        if value not in allowed:
            raise ValueError(f'batched controller: controller.{key}={value!r} is not '
                             f'supported with mode {config.mode!r}; supported: '
                             f'{", ".join(map(repr, allowed))}')
    if config.mode == 'loq':
        for key in ZERO_LISTS:
            value = getattr(config, key)
            if any(v != 0.0 for v in value):
                raise ValueError(f'batched controller: controller.{key}={value!r} is not '
                                 "supported with mode 'loq'; supported: all 0.0")


def reference_table(reference, K, Ts):
    """``q_d, qd_d`` at ``t = k Ts`` and at ``t + Ts`` for k < K, as the controller reads
    them (same calls, same floats): arrays (K, P) each, in a tuple of four."""
    rows = []
    for k in range(K):
        t = k * Ts
        q_d, qd_d = reference(t)
        q_d_next, qd_d_next = reference(t + Ts)
        rows.append((q_d, qd_d, q_d_next, qd_d_next))
    return tuple(np.array(column) for column in zip(*rows))


class BatchedController:
    """S controllers of one mode and one set of switches.

    Parameters
    ----------
    configs : sequence of ControllerConfig
        One per run; only :data:`PER_RUN` options may differ.
    tables : sequence of tuple
        Per run, the :func:`reference_table` of its reference (runs may share
        one table object).
    """

    def __init__(self, configs, tables):
        configs = list(configs)
        cfg = configs[0]
        check_supported(cfg)
        shared = {k: v for k, v in vars(cfg).items() if k not in PER_RUN}
        for c in configs:
            if {k: v for k, v in vars(c).items() if k not in PER_RUN} == shared:
                continue
            for key, value in vars(c).items():
                if key not in PER_RUN and value != getattr(cfg, key):
                    raise ValueError(f'batched controller: controller.{key} differs between '
                                     f'runs ({getattr(cfg, key)!r}, {value!r}); only '
                                     f'{", ".join(PER_RUN)} may')
        self.cfg = cfg
        self.S, self.n = len(configs), cfg.n_joints
        self.Ts = float(cfg.Ts)
        self.activation = Activation(cfg.activation_a, cfg.activation_b, cfg.clip_eps)
        self._position_slope = (None if cfg.position_observation == 'ginv' else
                                position_slope(self.activation, cfg.position_observation))

        def stack(key):
            return np.array([np.asarray(getattr(c, key), dtype=float) for c in configs])

        self.q0 = stack('q0')
        self.torque_limit = stack('torque_limit')
        self.kp, self.kd, self.ki = stack('pd_kp'), stack('pd_kd'), stack('pd_ki')
        self.integral_limit = float(cfg.pd_integral_limit)
        self.Q = np.array([np.diag(c.Q) for c in configs])
        self.R = np.array([np.diag(c.R) for c in configs])
        self.R_diagonal = stack('R')
        self.rho = np.array([np.diag(np.asarray(c.rho)) for c in configs])
        # the reference of every run: its table's rows, gathered per sample
        unique = {id(t): t for t in tables}
        order = list(unique)
        self._ref_index = np.array([order.index(id(t)) for t in tables])
        self._tables = tuple(np.stack([unique[i][j] for i in order]) for j in range(4))
        self.supervisor = BatchedSupervisor(cfg, self.torque_limit)
        self.observer = (BatchedObserver(cfg.velocity_observer_gain, self.activation, self.S,
                                         self.n)
                         if cfg.velocity_observer_gain < 1.0 and cfg.mode == 'loq' else None)
        self.sigma = np.asarray(cfg.dither_amplitude, dtype=float)
        self._rngs = [np.random.default_rng(c.dither_seed) for c in configs]
        self._dither_block = None
        self._dithers = 0
        self._u_prev = np.zeros((self.S, self.n))
        self._weights_filtered = None
        self.k = 0
        self.position = None
        self.integral = np.zeros((self.S, self.n))
        self.nonfinite_count = np.zeros(self.S, dtype=int)
        self._ydot = None
        self._ydot_prev = None
        self._Y_prev = None
        self.last = {}

    def reference(self, k):
        """``(q_d, qd_d, q_d_next, qd_d_next)`` of sample k, each (S, P)."""
        return tuple(table[self._ref_index, k] for table in self._tables)

    def _positions(self, ydot, measured=None):
        """Y(k) (eq. 2.48, or the encoders' ``measured`` position) and Y(k+1) (eq. 7.5),
        as :class:`~.position_estimate.PositionIntegrator`."""
        Ts = self.Ts
        if measured is not None:
            self._Y_prev = self.position if self._ydot is not None else self.q0.copy()
            self.position = np.array(measured, dtype=float)
        elif self._ydot is None:
            # Y(0) = q0 (known rest position)
            self._Y_prev = self.q0.copy()
            self.position = self.q0.copy()
        else:
            self._Y_prev = self.position
            # Y(k) = Y(k-1) + (Ts/2) (ydot(k-1) + ydot(k))                  (2.48)
            self.position = self.position + 0.5 * Ts * (self._ydot + ydot)
        self._ydot_prev = self._ydot
        self._ydot = ydot.copy()
        if self._ydot_prev is None:
            # Y(1) ~= Y(0) + Ts ydot(0)
            return self.position, self.position + Ts * self._ydot
        # Y(k+1) = Y(k-1) + (Ts/2) ydot(k-1) + (3 Ts/2) ydot(k)          (7.5)
        return self.position, self._Y_prev + 0.5 * Ts * self._ydot_prev + 1.5 * Ts * self._ydot

    def _safe_law(self, q_d, qd_d, Y, ydot):
        """:meth:`~.baselines.PDController.compute` per run."""
        e = q_d - Y
        # I(k) = I(k-1) + e(k) Ts  (clamped so that |Ki I| <= integral_limit)
        self.integral = self.integral + e * self.Ts
        bound = np.divide(self.integral_limit, self.ki, out=np.full(self.ki.shape, np.inf),
                          where=self.ki > 0)
        self.integral = np.minimum(np.maximum(self.integral, -bound), bound)
        # tau = Kp e + Kd (qd_d - ydot) + Ki I
        return self.kp * e + self.kd * (qd_d - ydot) + self.ki * self.integral

    def compute(self, ydot, snapshot, position=None):
        """Torques U(k) (S, M) for sample k (called for k = 0, 1, ... in order).

        ``ydot`` (S, P) measured velocities; ``snapshot``: the identifier's
        :meth:`sernn_ident.batched.BatchedSERNN.snapshot` of sample k (``A``,
        ``B``, ``C``, ``E_o``; unused by ``pd``); ``position`` (S, P) the encoders'
        measured positions (used with ``position_source: measured``).  :attr:`last` holds ``Y``,
        ``q_d``, ``qd_d``, ``alpha`` (S,) of the sample.
        """
        cfg, Ts, k = self.cfg, self.Ts, self.k
        self.k += 1
        ydot = np.asarray(ydot, dtype=float)
        if cfg.position_source == 'measured':
            if position is None:
                raise ValueError('position_source=measured needs the measured position '
                                 '(compute(..., position=...))')
            Y, Y_next = self._positions(ydot, position)
        else:
            Y, Y_next = self._positions(ydot)
        q_d, qd_d, q_d_next, qd_d_next = self.reference(k)
        if cfg.reference_prediction == 'euler':
            # Y_d(k+1) = Y_d(k) + ydot_d(k) Ts   (thesis, under eq. 7.1)
            q_d_next = q_d + qd_d * Ts
        u_safe = self._safe_law(q_d, qd_d, Y, ydot)
        if cfg.mode == 'pd':
            u, alpha, phase = u_safe, np.zeros(self.S), None
        else:
            u_loq, E_o = self._loq(ydot, snapshot, qd_d_next, Y_next, q_d_next)
            t = k * Ts
            alpha = self.supervisor.step(t, E_o, u_loq, Y - q_d)
            phase = self.supervisor.phase
            if not cfg.startup and not cfg.supervisor:
                alpha = np.ones(self.S)
            finite = np.isfinite(u_loq).all(axis=1)
            # blended hand-over: u = (1 - alpha) u_safe + alpha U*; the safe law (or 0
            # without start-up and supervisor) where alpha <= 0 or U* is not finite
            fallback = u_safe if (cfg.startup or cfg.supervisor) else np.zeros_like(u_safe)
            blended = (1.0 - alpha)[:, None] * u_safe + alpha[:, None] * u_loq
            u = np.where(((alpha <= 0.0) | ~finite)[:, None], fallback, blended)
            if (self.sigma > 0.0).any() and (cfg.dither_time == 0.0 or t < cfg.dither_time):
                # persistently exciting dither, N(0, sigma_d^2) per joint, each run's stream
                u = u + self._dither() * self.sigma
        u = self._finish(u, rate_limit=alpha > 0.0 if cfg.mode == 'loq' else None)
        self.last = {'Y': Y.copy(), 'q_d': q_d, 'qd_d': qd_d, 'alpha': alpha, 'phase': phase}
        return u

    def _dither(self):
        """This sample's standard normal draws (S, P), from each run's generator in blocks
        (the same numbers as one draw of P per sample)."""
        i = self._dithers % 256
        if i == 0:
            self._dither_block = np.stack([rng.standard_normal((256, self.n))
                                           for rng in self._rngs])
        self._dithers += 1
        return self._dither_block[:, i]

    def _loq(self, ydot, snapshot, qd_d_next, Y_next, q_d_next):
        """``(U*(k), E_o(k))`` of eq. 7.4 (corrected) per run (``LoqController._loq``:
        :func:`~.control_law.loq_target`, :func:`~.control_law.loq_control`,
        :mod:`~.smooth_law`)."""
        cfg, n, act = self.cfg, self.n, self.activation
        A_raw, B_raw, C_raw = snapshot['A'], snapshot['B'], snapshot['C']
        A, B, C = A_raw, B_raw, C_raw
        E_o = snapshot['E_o']
        if cfg.weight_filter_time > 0.0:
            lam = min(1.0, cfg.Ts / cfg.weight_filter_time)
            if self._weights_filtered is None:
                self._weights_filtered = [A.copy(), B.copy(), C.copy()]
            else:
                # W_f(k) = W_f(k-1) + lam (W(k) - W_f(k-1)),  lam = Ts / tau
                for W_f, W in zip(self._weights_filtered, (A, B, C)):
                    W_f += lam * (W - W_f)
            A, B, C = (W.copy() for W in self._weights_filtered)
        if cfg.b_min_singular_ratio > 0.0:
            # B <- U diag(max(s, ratio s_max)) V^T   (projection away from singular)
            with np.errstate(all='ignore'):
                U_, s, Vt = self._svd(B)
                s = np.maximum(s, cfg.b_min_singular_ratio * s[:, :1])
                B = (U_ * s[:, None, :]) @ Vt
        if cfg.velocity_blend < 1.0:
            # ydot_hat(k) = ydot(k) - (1 - K) E_o(k)
            ydot = ydot - (1.0 - cfg.velocity_blend) * E_o
        E_m = E_o
        if self.observer is not None:
            # xhat(k) on the identifier's own one-step model replaces ydot(k), E_o(k)
            ydot, E_m = self.observer.estimate(ydot, A_raw, B_raw, C_raw, E_o)
        if cfg.position_observation == 'ginv':
            # v_d(k+1) = ginv(ydot_d(k+1)); p = ginv(Y(k+1)), p_d = ginv(Y_d(k+1))   (7.1)
            stacked = act.ginv(np.concatenate((qd_d_next, Y_next, q_d_next), axis=1),
                               count=False).reshape(self.S, 3, n)
            v_d_next, p_next, p_d_next = stacked[:, 0], stacked[:, 1], stacked[:, 2]
        else:
            v_d_next = act.ginv(qd_d_next, count=False)
            p_next, p_d_next = self._position_slope * Y_next, self._position_slope * q_d_next

        def mv(M, x):
            return np.matmul(M, x[:, :, None])[:, :, 0]

        def target(v_d, p, p_d):
            # r = v_d(k+1) - A^T ydot(k) - C^T E_o(k) - rho (p(k+1) - p_d(k+1))
            return v_d - mv(np.swapaxes(A, 1, 2), ydot) - mv(np.swapaxes(C, 1, 2), E_m) \
                - mv(self.rho, p - p_d)

        r = target(v_d_next, p_next, p_d_next)
        beta = np.asarray(cfg.velocity_approach, dtype=float)
        if (beta < 1.0).any():
            # r_beta = beta r + (1 - beta) h;  h holds v(k) = ginv(ydot(k))
            h = target(act.ginv(ydot, count=False), p_next, p_next)
            r = beta * r + (1.0 - beta) * h
        with np.errstate(all='ignore'):
            BQ = B @ self.Q
            BQBt = BQ @ np.swapaxes(B, 1, 2)
            R = self.R
            if cfg.effort_weight == 'relative':
                # R_eff = diag(R_j (B Q B^T)_jj)
                R = self._diagonal(self.R_diagonal * np.diagonal(BQBt, axis1=1, axis2=2))
            if any(cfg.increment_weight):
                # min J + ||U - U(k-1)||_S^2,  S = diag(s_j (B Q B^T)_jj)
                S_inc = self._diagonal(np.asarray(cfg.increment_weight, dtype=float)
                                       * np.diagonal(BQBt, axis1=1, axis2=2))
                H = R + S_inc + BQBt
                rhs = mv(BQ, r) + mv(S_inc, self._u_prev)
            else:
                # H = R + B Q B^T ;  U* = H^-1 B Q r
                H = R + BQBt
                rhs = mv(BQ, r)
            try:
                u = np.linalg.solve(H, rhs[:, :, None])[:, :, 0]
            except np.linalg.LinAlgError:
                u = np.array([self._solve_one(H[s], rhs[s]) for s in range(self.S)])
        return u, E_o

    @staticmethod
    def _diagonal(values):
        """Stack of diagonal matrices (S, n, n) with ``values`` (S, n) on the diagonals."""
        out = np.zeros(values.shape + values.shape[-1:])
        i = np.arange(values.shape[-1])
        out[:, i, i] = values
        return out

    def _svd(self, B):
        """np.linalg.svd per run; a run whose B has no SVD (non-finite) gets NaN."""
        n = B.shape[1]
        try:
            return np.linalg.svd(B)
        except np.linalg.LinAlgError:
            out = [np.full((self.S,) + shape, np.nan) for shape in ((n, n), (n,), (n, n))]
            for s in range(self.S):
                try:
                    for o, part in zip(out, np.linalg.svd(B[s])):
                        o[s] = part
                except np.linalg.LinAlgError:
                    pass
            return out

    @staticmethod
    def _solve_one(H, rhs):
        """One run's solve, least squares where H is singular (as loq_control)."""
        try:
            return np.linalg.solve(H, rhs)
        except np.linalg.LinAlgError:
            return np.linalg.lstsq(H, rhs, rcond=None)[0]

    def _finish(self, u, rate_limit=None):
        """Non-finite guard, torque-rate limit (runs where ``rate_limit``), actuator clip."""
        cfg = self.cfg
        finite = np.isfinite(u)
        if not finite.all():
            self.nonfinite_count += ~finite.all(axis=1)
            u = np.where(finite, u, 0.0)
        if rate_limit is not None and cfg.torque_rate_limit > 0.0 and self.k > 1:
            # |U(k) - U(k-1)| <= rate_limit Ts
            step = cfg.torque_rate_limit * cfg.Ts
            limited = np.clip(u, self._u_prev - step, self._u_prev + step)
            u = np.where(rate_limit[:, None], limited, u)
        if cfg.clip_torque:
            lim = self.torque_limit
            u = np.minimum(np.maximum(u, -lim), lim)
        self._u_prev = u.copy()
        if self.observer is not None:
            self.observer.applied(u)
        return u
