"""The safe law's rejoin reference: back to the desired trajectory from where the arm is.

Beyond the thesis (issue 17).  A PD that takes over with a large error, or
starts on a reference already moving, demands ``kp e`` at once: at a torque
limit and behind an actuator's rate limit that is a bang-bang law whose
switching lags by the slew time, and it cycles with a growing amplitude
(``docs/results/chatter.md``, "A safe law that holds behind the rate limit").
With ``safe_rejoin_bandwidth`` f > 0 the safe law instead tracks a reference
``(q_r, v_r)`` that starts at the arm's own state when the safe law takes
over (the first sample; each supervisor fallback) and converges to the
desired one as a critically damped second-order system of natural frequency
``w = 2 pi f``::

    a_r(k) = qdd_d(k) + w^2 (q_d(k) - q_r(k)) + 2 w (qd_d(k) - v_r(k))
    v_r(k+1) = v_r(k) + Ts a_r(k)
    q_r(k+1) = q_r(k) + Ts (v_r(k) + v_r(k+1)) / 2

(the position by the trapezoidal rule, as the controller's own, eq. 2.48).
The controller starts the path bumplessly: at the arm's velocity, and offset
in position by ``U(k-1) / kp`` so that the PD's torque continues the last
command.  The error the PD sees is then what the arm cannot follow of a
smooth path, not the whole jump.  No model and no per-arm number: a
frequency, the same on every joint.
"""

import math

import numpy as np

__all__ = ['RejoinReference']


class RejoinReference:
    """Critically damped path from the arm's state to the reference (module docstring).

    Parameters
    ----------
    bandwidth : float
        Natural frequency f [Hz] of the rejoin; > 0.
    Ts : float
        Sampling period [s].
    """

    def __init__(self, bandwidth, Ts):
        self.omega = 2.0 * math.pi * float(bandwidth)
        self.Ts = float(Ts)
        self.q = None
        self.v = None

    def start(self, q, v):
        """Start the rejoin path at position ``q`` and velocity ``v`` (P,)."""
        self.q = np.array(q, dtype=float)
        self.v = np.array(v, dtype=float)

    def step(self, q_d, qd_d, qdd_d):
        """The rejoin reference of this sample, then advance it one sample.

        Parameters
        ----------
        q_d, qd_d, qdd_d : numpy.ndarray, shape (P,)
            Desired position, velocity, acceleration at k.

        Returns
        -------
        (q_r, v_r) : numpy.ndarray, shape (P,) each (copies)
        """
        q_r, v_r = self.q.copy(), self.v.copy()
        w = self.omega
        a = qdd_d + w * w * (q_d - self.q) + 2.0 * w * (qd_d - self.v)
        v_next = self.v + self.Ts * a
        self.q = self.q + 0.5 * self.Ts * (self.v + v_next)
        self.v = v_next
        return q_r, v_r
