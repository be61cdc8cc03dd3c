"""One-sample integrators for ``a = f(q, v)`` under a zero-order-hold torque.

* :func:`euler_step`: the thesis's scheme (eq. 2.45-2.46),
  ``v+ = v + a dt``, ``q+ = q + v dt + a dt^2 / 2``.
* :func:`rk4_step`: classical 4th-order Runge-Kutta on the state (q, v).

:func:`integrate` applies ``substeps`` equal steps over one sample period.
All q, v have shape (n,) [rad, rad/s] (or (n, S): S runs at once, :mod:`.batched`);
``accel(q, v)`` returns their shape [rad/s^2].
"""

import numpy as np

INTEGRATORS = ('rk4', 'euler')


def euler_step(accel, q, v, dt):
    """Thesis Euler step (eq. 2.45-2.46); returns ``(q+, v+)``."""
    a = accel(q, v)
    # eq. 2.46: q(k+1) = q(k) + qd(k) Ts + qdd(k) Ts^2 / 2
    q_next = q + v * dt + 0.5 * a * dt * dt
    # eq. 2.45: qd(k+1) = qd(k) + qdd(k) Ts
    v_next = v + a * dt
    return q_next, v_next


def rk4_step(accel, q, v, dt):
    """Classical RK4 step on ``d/dt (q, v) = (v, accel(q, v))``; returns ``(q+, v+)``."""
    k1q, k1v = v, accel(q, v)
    k2q = v + 0.5 * dt * k1v
    k2v = accel(q + 0.5 * dt * k1q, k2q)
    k3q = v + 0.5 * dt * k2v
    k3v = accel(q + 0.5 * dt * k2q, k3q)
    k4q = v + dt * k3v
    k4v = accel(q + dt * k3q, k4q)
    q_next = q + dt / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q)
    v_next = v + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
    return q_next, v_next


_STEPS = {'rk4': rk4_step, 'euler': euler_step}


def integrate(accel, q, v, period, method='rk4', substeps=1):
    """Advance (q, v) by ``period`` [s] in ``substeps`` steps of ``method``.

    Parameters
    ----------
    accel : callable
        ``accel(q, v) -> a``, shapes (n,) -> (n,).
    q, v : numpy.ndarray, shape (n,)
    period : float
        Sample period Ts [s].
    method : {'rk4', 'euler'}
    substeps : int
        >= 1; ``method='euler', substeps=1`` is exactly eq. 2.45-2.46.

    Returns
    -------
    q, v : numpy.ndarray, shape (n,)
    """
    step = _STEPS[method]
    dt = period / substeps
    q = np.array(q, dtype=float)
    v = np.array(v, dtype=float)
    for _ in range(substeps):
        q, v = step(accel, q, v, dt)
    return q, v
