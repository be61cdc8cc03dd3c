"""Joint position from measured velocity: eq. 2.48 / 7.5 of the thesis.

Only joint velocity is measured; the controller integrates it from the known
initial (rest) position.  Trapezoidal rule (2.48)::

    Y(k) = Y(k-1) + (Ts/2) (ydot(k-1) + ydot(k))

and the one-step prediction used by the LOQ law (7.5)::

    Y(k+1) ~= Y(k) + Ts ydot(k) = Y(k-1) + (Ts/2) ydot(k-1) + (3 Ts/2) ydot(k)
"""

import numpy as np


def trapezoid_step(Y_prev, ydot_prev, ydot, Ts):
    """One step of eq. 2.48.

    Parameters
    ----------
    Y_prev : numpy.ndarray, shape (P,)
        Y(k-1) [rad].
    ydot_prev, ydot : numpy.ndarray, shape (P,)
        Measured velocities ydot(k-1), ydot(k) [rad/s].
    Ts : float
        Sampling period [s].

    Returns
    -------
    numpy.ndarray, shape (P,)
        Y(k) [rad].
    """
    # Y(k) = Y(k-1) + (Ts/2) (ydot(k-1) + ydot(k))                  (2.48)
    return Y_prev + 0.5 * Ts * (ydot_prev + ydot)


def predict_next(Y_prev, ydot_prev, ydot, Ts):
    """One-step position prediction of eq. 7.5.

    Returns
    -------
    numpy.ndarray, shape (P,)
        Y(k+1) [rad].
    """
    # Y(k+1) = Y(k-1) + (Ts/2) ydot(k-1) + (3 Ts/2) ydot(k)          (7.5)
    return Y_prev + 0.5 * Ts * ydot_prev + 1.5 * Ts * ydot


class PositionIntegrator:
    """Integrates measured joint velocity into a position estimate.

    Parameters
    ----------
    q0 : array_like, shape (P,)
        Known initial (rest) position Y(0) [rad].
    Ts : float
        Sampling period [s].

    Attributes
    ----------
    position : numpy.ndarray, shape (P,)
        Y(k) after the last :meth:`update` [rad].
    k : int
        Number of velocity samples consumed minus one (-1 before the first).
    """

    def __init__(self, q0, Ts):
        if not Ts > 0:
            raise ValueError(f'Ts must be > 0, got {Ts}')
        self._q0 = np.array(q0, dtype=float)
        self.Ts = float(Ts)
        self.reset()

    def reset(self):
        """Back to Y(0) = q0 and no velocity seen."""
        self.position = self._q0.copy()
        self._Y_prev = self._q0.copy()
        self._ydot_prev = None
        self._ydot = None
        self.k = -1

    def update(self, ydot, measured_position=None):
        """Consume ydot(k); return Y(k).

        The first sample is ydot(0) at the known position Y(0) = q0.  With
        ``measured_position`` (an encoder, shape (P,)), Y(k) is that
        measurement instead of the integral, and the prediction (7.5) starts
        from the measured Y(k-1).
        """
        ydot = np.asarray(ydot, dtype=float)
        if measured_position is not None:
            self._Y_prev = self.position if self._ydot is not None else self._q0.copy()
            self.position = np.asarray(measured_position, dtype=float).copy()
        elif self._ydot is None:
            # Y(0) = q0 (known rest position)
            self._Y_prev = self._q0.copy()
            self.position = self._q0.copy()
        else:
            self._Y_prev = self.position
            self.position = trapezoid_step(self.position, self._ydot, ydot, self.Ts)
        self._ydot_prev = self._ydot
        self._ydot = ydot.copy()
        self.k += 1
        return self.position

    def predict(self):
        """Y(k+1) by eq. 7.5 (at k = 0, where ydot(-1) is unknown: Y(0) + Ts ydot(0))."""
        if self._ydot is None:
            raise RuntimeError('predict() before the first update()')
        if self._ydot_prev is None:
            # Y(1) ~= Y(0) + Ts ydot(0)
            return self.position + self.Ts * self._ydot
        return predict_next(self._Y_prev, self._ydot_prev, self._ydot, self.Ts)
