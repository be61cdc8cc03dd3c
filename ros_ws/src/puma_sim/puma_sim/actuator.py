"""Actuator model: a per-joint first-order torque lag with a rate (slew) limit.

Beyond the thesis (whose motors follow any torque step at once); off unless
``actuator_model`` is set.  Per joint, with the (saturated) command ``u`` held
over a sample (zero-order hold), the torque ``x`` the joint receives obeys::

    dx/dt = clip((u - x) / T, -r, r),     T = 1 / (2 pi f_b)

``f_b`` the torque bandwidth [Hz] (``f_b = 0``: no lag, ``x`` moves at the
rate limit ``r`` straight to ``u``), ``r`` the rate limit [N m/s] (``inf``:
none).  :meth:`Actuator.advance` integrates this *exactly* over an interval:
a linear slew at ``r`` while ``|u - x| > r T``, then the exponential
``x = u - (u - x1) exp(-(t - t1) / T)``.  It returns the end value and the
mean over the interval (the torque the dynamics integrate with).

So the step response of a small step (never rate limited) is
``x(t) = u (1 - exp(-t / T))``, and a large one rises at ``r``.
"""

import numpy as np

__all__ = ['Actuator', 'rate_limits']


def rate_limits(rate_limit, slew_time, effort_limit):
    """Per-joint rate limit [N m/s]: ``rate_limit`` where > 0, else ``effort_limit / slew_time``.

    ``slew_time`` [s] is the time from 0 to the full limit at the rate limit;
    where both are 0 there is no rate limit (``inf``).
    """
    rate = np.broadcast_to(np.asarray(rate_limit, dtype=float), np.shape(effort_limit))
    limit = np.asarray(effort_limit, dtype=float)
    derived = limit / slew_time if slew_time > 0 else np.full_like(limit, np.inf)
    return np.where(rate > 0, rate, derived)


class Actuator:
    """Torque state of the joints' actuators.

    Parameters
    ----------
    bandwidth : array_like, shape (n,)
        Torque bandwidth f_b [Hz] per joint; 0 = no lag.
    rate_limit : array_like, shape (n,)
        |dx/dt| bound [N m/s] per joint; ``inf`` = none.
    initial : array_like, shape (n,), optional
        Torque at t = 0 [N m] (default 0).

    Attributes
    ----------
    torque : numpy.ndarray, shape (n,)
        The torque x the joints receive now [N m] (copy).
    """

    def __init__(self, bandwidth, rate_limit, initial=None):
        bandwidth = np.asarray(bandwidth, dtype=float)
        with np.errstate(divide='ignore'):
            # T = 1 / (2 pi f_b); 0 where f_b = 0 (no lag)
            self.time_constant = np.where(bandwidth > 0, 1.0 / (2 * np.pi * bandwidth), 0.0)
        self.rate_limit = np.broadcast_to(np.asarray(rate_limit, dtype=float),
                                          bandwidth.shape).copy()
        self._x = (np.zeros(bandwidth.shape) if initial is None
                   else np.array(initial, dtype=float))

    @property
    def torque(self):
        return self._x.copy()

    def reset(self, torque=0.0):
        """Set the torque state (default 0)."""
        self._x = np.broadcast_to(np.asarray(torque, dtype=float), self._x.shape).copy()

    def advance(self, u, h):
        """Hold ``u`` for ``h`` seconds; return (torque at the end, mean torque over h)."""
        u = np.asarray(u, dtype=float)
        end = np.empty_like(self._x)
        mean = np.empty_like(self._x)
        for j in range(len(self._x)):
            end[j], mean[j] = self._advance_joint(self._x[j], u[j], h, self.time_constant[j],
                                                  self.rate_limit[j])
        self._x = end
        return end.copy(), mean

    @staticmethod
    def _advance_joint(x, u, h, T, r):
        e = u - x
        if e == 0.0:
            return x, x
        s = np.sign(e)
        # slew at r while |u - x| > r T: for t1 = (|e| - r T) / r
        t1 = (abs(e) - r * T) / r if np.isfinite(r) else 0.0
        t1 = max(t1, 0.0)
        if t1 >= h:
            return x + s * r * h, x + s * r * h / 2.0
        x1 = x + s * r * t1 if t1 > 0 else x
        area = (x + x1) / 2.0 * t1
        rest = h - t1
        if T == 0.0:
            # no lag: at u from t1 on
            return u, (area + u * rest) / h
        # x(t) = u - (u - x1) exp(-(t - t1) / T)
        decay = np.exp(-rest / T)
        end = u - (u - x1) * decay
        area += u * rest - (u - x1) * T * (1.0 - decay)
        return end, area / h
