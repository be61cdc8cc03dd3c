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

    Parameters
    ----------
    kp, kd, ki : array_like, shape (P,)
        Gains [N m/rad], [N m s/rad], [N m/(rad s)].
    Ts : float
        Sampling period [s] (integral term).
    integral_limit : float
        Bound on |Ki * integral| per joint [N m] (anti wind-up).
    """

    def __init__(self, kp, kd, ki, Ts, integral_limit=50.0):
        self.kp = np.asarray(kp, dtype=float)
        self.kd = np.asarray(kd, dtype=float)
        self.ki = np.asarray(ki, dtype=float)
        self.Ts = float(Ts)
        self.integral_limit = float(integral_limit)
        self.integral = np.zeros_like(self.kp)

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
        # tau = Kp e + Kd (qd_d - ydot) + Ki I
        return self.kp * e + self.kd * (qd_d - ydot) + self.ki * self.integral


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
