"""Baseline joint controllers the LOQ controller is measured against.

* :class:`PDController`: fixed-gain PD (optionally PID) on the integrated
  position and the measured velocity; no model.  Also the safe law of the
  LOQ start-up phase and of its supervisor's fallback.
* :class:`ComputedTorqueController`: computed torque with the *true* model
  (an oracle: it reads the simulator's model object, never ground-truth
  topics); eq. 2.44 inverted, ``tau = D(q) a + n(q, qd)``.

Both take the controller's own estimates (integrated position, measured
velocity), exactly as the LOQ law does.
"""

import numpy as np


class PDController:
    """``tau = Kp (q_d - Y) + Kd (qd_d - ydot) + Ki sum(q_d - Y) Ts``.

    With ``position_torque_bound`` the proportional term is clipped,
    ``clip(Kp e, -b, b)``: beyond ``|e| = b / Kp`` the law approaches the
    reference at the speed where the damping balances ``b`` instead of
    demanding ``Kp e`` (a bang-bang law at a torque limit; behind an actuator's
    rate limit it cycles, docs/results/chatter.md).

    Parameters
    ----------
    kp, kd, ki : array_like, shape (P,)
        Gains [N m/rad], [N m s/rad], [N m/(rad s)].
    Ts : float
        Sampling period [s] (integral term).
    integral_limit : float
        Bound on |Ki * integral| per joint [N m] (anti wind-up).
    position_torque_bound : array_like, shape (P,), optional
        b: bound on |Kp e| per joint [N m]; None = none.
    """

    def __init__(self, kp, kd, ki, Ts, integral_limit=50.0, position_torque_bound=None):
        self.kp = np.asarray(kp, dtype=float)
        self.kd = np.asarray(kd, dtype=float)
        self.ki = np.asarray(ki, dtype=float)
        self.Ts = float(Ts)
        self.integral_limit = float(integral_limit)
        self.integral = np.zeros_like(self.kp)
        self.position_torque_bound = (None if position_torque_bound is None
                                      else np.asarray(position_torque_bound, dtype=float))

    def reset(self):
        """Clear the integral state."""
        self.integral[:] = 0.0

    def compute(self, q_d, qd_d, Y, ydot):
        """Torque for one sample.

        Parameters
        ----------
        q_d, qd_d : numpy.ndarray, shape (P,)
            Desired position [rad] and velocity [rad/s] at k.
        Y, ydot : numpy.ndarray, shape (P,)
            Integrated position [rad] and measured velocity [rad/s] at k.

        Returns
        -------
        numpy.ndarray, shape (P,) [N m]
        """
        e = q_d - Y
        # I(k) = I(k-1) + e(k) Ts  (clamped so that |Ki I| <= integral_limit)
        self.integral += e * self.Ts
        # bound = integral_limit / ki where ki > 0, else inf (minimum/maximum: np.clip's
        # numbers without its Python layers)
        bound = np.divide(self.integral_limit, self.ki, out=np.full(self.ki.shape, np.inf),
                          where=self.ki > 0)
        self.integral = np.minimum(np.maximum(self.integral, -bound), bound)
        p_term = self.kp * e
        if self.position_torque_bound is not None:
            # |Kp e| <= b
            p_term = np.clip(p_term, -self.position_torque_bound, self.position_torque_bound)
        # tau = Kp e + Kd (qd_d - ydot) + Ki I
        return p_term + self.kd * (qd_d - ydot) + self.ki * self.integral


class ComputedTorqueController:
    """Computed torque with the true arm model (oracle baseline).

    ``a = qdd_d + Kd (qd_d - ydot) + Kp (q_d - Y)``, ``tau = D(Y) a + n(Y, ydot)``
    where ``n`` is Coriolis/centrifugal plus gravity (eq. 2.44).

    Parameters
    ----------
    model : object
        The simulator's model, with ``inertia(q) -> (P, P)`` and
        ``nonlinear_effects(q, qd) -> (P,)`` (C(q, qd) + G(q)).
    kp, kd : array_like, shape (P,)
        Outer-loop gains [1/s^2], [1/s].
    """

    def __init__(self, model, kp, kd):
        self.model = model
        self.kp = np.asarray(kp, dtype=float)
        self.kd = np.asarray(kd, dtype=float)

    def compute(self, q_d, qd_d, qdd_d, Y, ydot):
        """Torque for one sample; arguments as :meth:`PDController.compute`
        plus ``qdd_d`` (P,) the desired acceleration [rad/s^2]."""
        # a = qdd_d + Kd (qd_d - ydot) + Kp (q_d - Y)
        a = qdd_d + self.kd * (qd_d - ydot) + self.kp * (q_d - Y)
        # tau = D(q) a + C(q, qd) + G(q)                               (2.44)
        return self.model.inertia(Y) @ a + self.model.nonlinear_effects(Y, ydot)
