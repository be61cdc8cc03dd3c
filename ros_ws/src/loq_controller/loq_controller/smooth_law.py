"""Smooth LOQ torques (issue 17): gentler one-step target, torque-change weight, state estimate.

Beyond the thesis; both off in the ``thesis`` preset.  Plain numpy.

**Velocity approach.**  The law (7.4) asks the model to reach the target
``v*(k+1) = v_d(k+1) - rho (p(k+1) - p_d(k+1))`` in one sample (dead-beat), a
velocity-loop gain of about inertia / Ts that passes the measurement noise to
the motors.  With ``beta`` in (0, 1] (``velocity_approach``) it asks for the
fraction ``beta`` of the way from the present ``v(k) = ginv(ydot(k))``::

    v(k+1) = v(k) + beta (v*(k+1) - v(k))
    r_beta = beta r + (1 - beta) h,    h = v(k) - A^T ydot(k) - C^T E_o(k)

``h`` is the target that holds the present velocity (what the model needs to
hold it: gravity, friction, coupling), so unlike a larger R there is no
steady-state offset; the velocity error decays by ``1 - beta`` per sample.
This is the cost (7.1) with an effort weight on ``U - U_h`` (the torque that
holds the present velocity) relative to ``B Q B^T``: ``S = (1 - beta) / beta
B Q B^T``.  ``beta = 1``: the thesis law.

**Torque-change weight.**  The cost (7.1) plus a penalty on the change of the
torque from the last command ``U(k-1)``::

    J_s(U) = J(U) + || U - U(k-1) ||_S^2,     S = diag(s_j (B Q B^T)_jj)

whose minimiser is ::

    U*(k) = (R + S + B Q B^T)^-1 (B Q r + S U(k-1))

``s_j`` (``increment_weight``) is relative to the identified input matrix, so
it means the same whatever the joint's inertia: with ``R = 0`` and a diagonal
``B Q B^T``, ``U* = (U_db + s U(k-1)) / (1 + s)`` with ``U_db`` the
one-step (dead-beat) torque, a first-order low-pass of pole ``s / (1 + s)``
on it, and no steady-state offset (unlike a larger R, which pulls U to 0).

**State estimate from the identifier's own prediction.**  The law's
``ydot(k)`` (and ``E_o(k)``) carry the full measurement noise, which the
dead-beat law multiplies by ``B^-T``, roughly inertia / Ts.  A fixed-gain
observer on the identifier's model replaces them::

    yhat_o(k) = g(A^T xhat(k-1) + B^T U(k-1) + C^T E_o(k-1))    (weights of k-1)
    xhat(k)   = yhat_o(k) + K (ydot(k) - yhat_o(k))

i.e. the identifier's one-step prediction (eq. 7.2) evaluated on the previous
*estimate* instead of the noisy measurement; the law then uses ``xhat(k)``
for ``ydot(k)`` and ``xhat(k) - yhat_o(k)`` for ``E_o(k)``.  ``K = 1`` is the
measured velocity (thesis).  Signals are in the identifier's (scaled) units.
"""

import numpy as np

__all__ = ['IdentifierObserver', 'approach_target', 'increment_weight', 'loq_control_smooth']


def approach_target(r, h, beta):
    """``r_beta = beta r + (1 - beta) h``: the fraction beta of the one-step correction.

    ``r`` the bracket of :func:`loq_controller.control_law.loq_target`; ``h``
    the same bracket with the target velocity ``v(k)`` and no position term.
    """
    return beta * np.asarray(r) + (1.0 - beta) * np.asarray(h)


def increment_weight(weight, B, Q):
    """``S = diag(s_j (B Q B^T)_jj)`` for the relative weights ``s`` (M,)."""
    return np.diag(np.asarray(weight, dtype=float) * np.diag(B @ Q @ B.T))


def loq_control_smooth(B, Q, R, S, target, u_prev):
    """Minimiser of J + ||U - u_prev||_S^2: ``(R + S + B Q B^T)^-1 (B Q r + S u_prev)``.

    ``S = 0`` gives :func:`loq_controller.control_law.loq_control`.
    Least-squares solution where the matrix is singular.
    """
    H = R + S + B @ Q @ B.T
    rhs = B @ Q @ target + S @ u_prev
    try:
        return np.linalg.solve(H, rhs)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(H, rhs, rcond=None)[0]


class IdentifierObserver:
    """Fixed-gain observer of the joint velocity on the identifier's one-step model.

    Parameters
    ----------
    gain : float
        K in (0, 1]; 1 = the measured velocity.
    activation : sernn_ident.activation.Activation
        g of the identifier.
    """

    def __init__(self, gain, activation):
        self.gain = float(gain)
        self.activation = activation
        self._xhat = None          # xhat(k-1), identifier units
        self._model = None         # A, B, C, E_o of k-1 (identifier units)
        self._free = None          # B_d^T d(k-1) of the tapped delays (None: order 1)

    def estimate(self, ydot, A, B, C, E_o, free=None):
        """``(xhat(k), xhat(k) - yhat_o(k))`` from ``ydot(k)`` and the snapshot of k.

        All in the identifier's units (``B`` the one that multiplies its scaled
        current input, ``B_u``; ``free`` = ``B_d^T d(k)`` of its tapped delays,
        added to the net input of the next prediction; None: order 1).  The
        snapshot is stored for the next prediction; call :meth:`applied` with
        the command ``U(k)`` (in the identifier's units) before the next call.
        """
        ydot = np.asarray(ydot, dtype=float)
        if self._xhat is None or self._model is None or self._model[4] is None:
            xhat = ydot.copy()
            innovation = np.asarray(E_o, dtype=float)
        else:
            A1, B1, C1, E1, u1 = self._model
            # yhat_o(k) = g(A^T xhat(k-1) + B^T U(k-1) + C^T E_o(k-1))
            v = A1.T @ self._xhat + B1.T @ u1 + C1.T @ E1
            if self._free is not None:
                v = v + self._free          # + B_d^T d(k-1) (tapped delays)
            yhat = self.activation.g(v)
            xhat = yhat + self.gain * (ydot - yhat)
            innovation = xhat - yhat
        if not np.isfinite(xhat).all():
            xhat, innovation = ydot.copy(), np.asarray(E_o, dtype=float)
        self._xhat = xhat
        # copies: the weights of k must still be those of k at the next sample
        self._model = [np.array(A, dtype=float), np.array(B, dtype=float),
                       np.array(C, dtype=float), np.array(E_o, dtype=float), None]
        self._free = None if free is None else np.array(free, dtype=float)
        return xhat, innovation

    def applied(self, u):
        """The command U(k) (identifier units) that goes with the last estimate."""
        if self._model is not None:
            self._model[4] = np.asarray(u, dtype=float)
            if not np.isfinite(self._model[4]).all():
                self._model = None

    def reset(self):
        """Forget the estimate (e.g. no snapshot): the next one is the measurement."""
        self._xhat = None
        self._model = None
