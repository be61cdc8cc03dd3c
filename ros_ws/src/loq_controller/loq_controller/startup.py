"""Start-up and supervision: how the LOQ law survives the learning phase.

Certainty equivalence treats the identifier as the plant even while its
weights are untrained, so ``U*`` can be huge (thesis 8.2).  This module holds
the measures that are *not* part of the thesis law, each named and
switchable (``ControllerConfig``), and each off in the ``thesis`` preset:

``startup``
    Start-up phase: the safe law (fixed-gain PD, no model) drives the arm
    and excites the identifier until at least ``startup_min_time`` has passed
    and the running RMS of the identifier's a priori error E_o is below
    ``startup_error_threshold``; then a blended hand-over
    ``u = (1 - alpha) u_safe + alpha U*`` with alpha rising linearly over
    ``blend_time`` (the thesis's own 8.2 suggestion: the controller helps
    training first, then its training role decays).
``supervisor``
    Fallback to the safe law when the LOQ torque is implausible (non-finite,
    or ``|U*_j| > supervisor_torque_ratio * limit_j`` for
    ``supervisor_samples`` consecutive samples), the running prediction error
    exceeds ``supervisor_error_threshold``, or the estimated position error
    exceeds ``supervisor_position_error``; hand-over again (blended) after
    ``supervisor_hold_time`` once the start-up criterion holds again.

The remaining measures act on the torque or on the law and live in
:mod:`loq_controller.controller`: torque-rate limit, B singular-value floor,
dither.
"""

import math

import numpy as np

STARTUP, BLEND, LOQ, FALLBACK = 'startup', 'blend', 'loq', 'fallback'
PHASES = (STARTUP, BLEND, LOQ, FALLBACK)


class ErrorMonitor:
    """Running RMS of a vector signal, exponentially weighted.

    ``ms(k) = (1 - lam) ms(k-1) + lam |e(k)|^2 / P`` with ``lam = Ts / window``.

    Parameters
    ----------
    Ts, window : float
        Sampling period and averaging time constant [s].
    """

    def __init__(self, Ts, window):
        self.lam = min(1.0, float(Ts) / float(window))
        self.mean_square = None

    def update(self, e):
        """Add e(k) (shape (P,)); return the running RMS."""
        e = np.asarray(e, dtype=float)
        # (method calls and a float division: np.mean's numbers without its Python layers)
        value = float(np.add.reduce(e * e, axis=None)) / e.size if np.isfinite(e).all() \
            else np.inf
        if self.mean_square is None:
            self.mean_square = value
        else:
            # ms(k) = (1 - lam) ms(k-1) + lam |e(k)|^2 / P
            self.mean_square = (1.0 - self.lam) * self.mean_square + self.lam * value
        return self.rms

    @property
    def rms(self):
        """Current running RMS (inf before the first sample)."""
        return np.inf if self.mean_square is None else math.sqrt(self.mean_square)


class Supervisor:
    """Phase machine deciding the weight alpha of the LOQ torque.

    Parameters
    ----------
    config : loq_controller.controller.ControllerConfig
        Uses ``Ts``, ``startup``, ``startup_min_time``,
        ``startup_error_threshold``, ``error_window``, ``blend_time``,
        ``supervisor``, ``supervisor_*``, ``torque_limit``.

    Attributes
    ----------
    phase : str
        One of :data:`PHASES`.
    alpha : float
        Weight of the LOQ torque in [0, 1].
    fallback_count : int
        How many times the supervisor fell back.
    reason : str
        Why the last fallback happened ('' if none).
    """

    def __init__(self, config):
        self.cfg = config
        self.monitor = ErrorMonitor(config.Ts, config.error_window)
        self.phase = STARTUP if config.startup else LOQ
        self.alpha = 0.0 if config.startup else 1.0
        self._phase_start = 0.0
        self._implausible = 0
        self.fallback_count = 0
        self.reason = ''
        self.ready = True    # False while a start-up probe still measures (derived_gains)

    def _enter(self, phase, t):
        self.phase = phase
        self._phase_start = t

    def _healthy(self, t, since):
        """Start-up / re-entry criterion: enough time and a small running error."""
        return (t - since >= 0.0) and self.monitor.rms <= self.cfg.startup_error_threshold

    def step(self, t, E_o, u_loq, position_error):
        """Advance one sample and return alpha.

        Parameters
        ----------
        t : float
            Time of sample k [s].
        E_o : numpy.ndarray, shape (P,)
            The identifier's a priori error at k [rad/s].
        u_loq : numpy.ndarray, shape (M,)
            The LOQ torque U*(k) [N m] (may be non-finite).
        position_error : numpy.ndarray, shape (P,)
            Integrated position minus desired position at k [rad].

        Returns
        -------
        float
            alpha in [0, 1].
        """
        cfg = self.cfg
        self.monitor.update(E_o)
        if cfg.supervisor and self.phase in (BLEND, LOQ):
            reason = self._check(u_loq, position_error)
            if reason:
                self.fallback_count += 1
                self.reason = reason
                self._enter(FALLBACK, t)
        if self.phase == STARTUP:
            if t >= cfg.startup_min_time and self._healthy(t, 0.0) and self.ready:
                self._enter(BLEND, t)
        elif self.phase == FALLBACK:
            if t - self._phase_start >= cfg.supervisor_hold_time and self._healthy(t, 0.0) \
                    and np.isfinite(u_loq).all():
                self._enter(BLEND, t)
        if self.phase == BLEND:
            ramp = (t - self._phase_start) / cfg.blend_time if cfg.blend_time > 0 else 1.0
            if ramp >= 1.0:
                self._enter(LOQ, t)
        # alpha: 0 in startup/fallback, linear ramp in blend, 1 in loq
        if self.phase in (STARTUP, FALLBACK):
            self.alpha = 0.0
        elif self.phase == BLEND:
            self.alpha = min(max((t - self._phase_start) / cfg.blend_time, 0.0), 1.0)
        else:
            self.alpha = 1.0
        return self.alpha

    def _check(self, u_loq, position_error):
        cfg = self.cfg
        if not np.isfinite(u_loq).all():
            return 'non-finite LOQ torque'
        if (np.abs(u_loq) > cfg.supervisor_torque_ratio * np.asarray(cfg.torque_limit)).any():
            self._implausible += 1
        else:
            self._implausible = 0
        if self._implausible >= cfg.supervisor_samples:
            self._implausible = 0
            return 'LOQ torque beyond supervisor_torque_ratio x torque_limit'
        if self.monitor.rms > cfg.supervisor_error_threshold:
            return 'prediction error RMS above supervisor_error_threshold'
        if np.abs(position_error).max() > cfg.supervisor_position_error:
            return 'position error above supervisor_position_error'
        return ''
