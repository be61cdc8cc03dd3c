"""Start-up phase, supervisor and observer of S controllers at once (arrays with a run axis).

The phase machine of :class:`loq_controller.startup.Supervisor` (with its
:class:`~loq_controller.startup.ErrorMonitor`) and the velocity observer of
:class:`loq_controller.smooth_law.IdentifierObserver`, per run, on arrays
with a leading run axis S; the same floating-point operations in the same
order, so each run's phase, alpha and estimate are the single controller's.
Phases are the codes of :data:`PHASES` (``startup`` 0, ``blend`` 1, ``loq``
2, ``fallback`` 3, as ``sernn_experiment.closed_loop.PHASE_CODES``).
"""

import numpy as np

__all__ = ['BatchedSupervisor', 'BatchedObserver', 'PHASES']

STARTUP, BLEND, LOQ, FALLBACK = 0, 1, 2, 3
PHASES = ('startup', 'blend', 'loq', 'fallback')


class BatchedSupervisor:
    """S phase machines deciding alpha, the weight of the LOQ torque (thesis 8.2 measures).

    Parameters
    ----------
    config : loq_controller.controller.ControllerConfig
        Shared switches and thresholds.
    torque_limit : numpy.ndarray, shape (S, M)
        Per run.
    """

    def __init__(self, config, torque_limit):
        self.cfg = config
        S = torque_limit.shape[0]
        self.torque_limit = torque_limit
        self.lam = min(1.0, float(config.Ts) / float(config.error_window))
        self.mean_square = np.full(S, np.nan)          # NaN: no sample yet
        self.phase = np.full(S, STARTUP if config.startup else LOQ)
        self.alpha = np.full(S, 0.0 if config.startup else 1.0)
        self._phase_start = np.zeros(S)
        self._implausible = np.zeros(S, dtype=int)
        self.fallback_count = np.zeros(S, dtype=int)

    def _monitor(self, e):
        """Running RMS of E_o: ``ms(k) = (1 - lam) ms(k-1) + lam |e(k)|^2 / P``."""
        finite = np.isfinite(e).all(axis=1)
        value = np.where(finite, np.add.reduce(e * e, axis=1) / e.shape[1], np.inf)
        first = np.isnan(self.mean_square)
        self.mean_square = np.where(first, value,
                                    (1.0 - self.lam) * self.mean_square + self.lam * value)
        return np.sqrt(self.mean_square)

    def step(self, t, E_o, u_loq, position_error):
        """Advance every run one sample (:meth:`loq_controller.startup.Supervisor.step`);
        returns alpha (S,)."""
        cfg = self.cfg
        rms = self._monitor(E_o)
        phase, start = self.phase.copy(), self._phase_start.copy()
        if cfg.supervisor:
            checked = (phase == BLEND) | (phase == LOQ)
            nonfinite = ~np.isfinite(u_loq).all(axis=1)
            counted = checked & ~nonfinite
            over = (np.abs(u_loq) > cfg.supervisor_torque_ratio * self.torque_limit).any(axis=1)
            implausible = np.where(counted, np.where(over, self._implausible + 1, 0),
                                   self._implausible)
            tripped = counted & (implausible >= cfg.supervisor_samples)
            self._implausible = np.where(tripped, 0, implausible)
            with np.errstate(invalid='ignore'):
                position_far = np.abs(position_error).max(axis=1) > cfg.supervisor_position_error
            reason = checked & (nonfinite | tripped | (rms > cfg.supervisor_error_threshold)
                                | position_far)
            self.fallback_count += reason
            phase = np.where(reason, FALLBACK, phase)
            start = np.where(reason, t, start)
        healthy = (t - 0.0 >= 0.0) & (rms <= cfg.startup_error_threshold)
        from_startup = (phase == STARTUP) & (t >= cfg.startup_min_time) & healthy
        from_fallback = (phase == FALLBACK) & (t - start >= cfg.supervisor_hold_time) & healthy \
            & np.isfinite(u_loq).all(axis=1)
        to_blend = from_startup | from_fallback
        phase = np.where(to_blend, BLEND, phase)
        start = np.where(to_blend, t, start)
        blending = phase == BLEND
        with np.errstate(divide='ignore', invalid='ignore'):
            ramp = (t - start) / cfg.blend_time if cfg.blend_time > 0 else np.ones_like(start)
        to_loq = blending & (ramp >= 1.0)
        phase = np.where(to_loq, LOQ, phase)
        start = np.where(to_loq, t, start)
        # alpha: 0 in startup/fallback, linear ramp in blend, 1 in loq
        alpha = np.where(phase == LOQ, 1.0, 0.0)
        if cfg.blend_time > 0:
            ramp = np.minimum(np.maximum((t - start) / cfg.blend_time, 0.0), 1.0)
            alpha = np.where(phase == BLEND, ramp, alpha)
        self.phase, self._phase_start, self.alpha = phase, start, alpha
        return alpha


class BatchedObserver:
    """S fixed-gain velocity observers on the identifier's one-step model.

    ``xhat(k) = yhat_o(k) + K (ydot(k) - yhat_o(k))``,
    ``yhat_o(k) = g(A^T xhat(k-1) + B^T U(k-1) + C^T E_o(k-1))`` (weights of k-1);
    the first sample, and a run whose estimate or command was non-finite, use
    the measurement (:class:`loq_controller.smooth_law.IdentifierObserver`).
    """

    def __init__(self, gain, activation, S, n):
        self.gain = float(gain)
        self.activation = activation
        self._xhat = np.zeros((S, n))
        self._model = None                       # A, B, C, E_o, u of k-1
        self._valid = np.zeros(S, dtype=bool)    # xhat, model and u of k-1 all there

    def estimate(self, ydot, A, B, C, E_o):
        """``(xhat(k), xhat(k) - yhat_o(k))`` per run, (S, P) each."""
        def mv(M, x):
            return np.matmul(np.swapaxes(M, 1, 2), x[:, :, None])[:, :, 0]

        xhat, innovation = ydot.copy(), E_o.copy()
        if self._valid.any():
            A1, B1, C1, E1, u1 = self._model
            with np.errstate(all='ignore'):
                # yhat_o(k) = g(A^T xhat(k-1) + B^T U(k-1) + C^T E_o(k-1))
                v = mv(A1, self._xhat) + mv(B1, u1) + mv(C1, E1)
                yhat = self.activation.g(v)
                estimated = yhat + self.gain * (ydot - yhat)
                use = self._valid & np.isfinite(estimated).all(axis=1)
                xhat = np.where(use[:, None], estimated, xhat)
                innovation = np.where(use[:, None], estimated - yhat, innovation)
        self._xhat = xhat
        self._model = [A, B, C, E_o, None]
        return xhat, innovation

    def applied(self, u):
        """The commands U(k) (S, M) that go with the last estimates."""
        self._model[4] = u
        self._valid = np.isfinite(u).all(axis=1)
