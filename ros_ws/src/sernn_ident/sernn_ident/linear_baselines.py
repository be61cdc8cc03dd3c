"""What a user would pick instead of SERNN: persistence and linear ARX-RLS.

Both follow the networks' online API (:mod:`sernn_ident.network`)::

    model.update(y)          # y(k): train on the regressor formed at k-1
    yhat = model.predict(u)  # u(k): return yhat(k+1), shape (P,)
    yhat = model.step(y, u)

so that :func:`sernn_ident.online.run_online` scores them on the same data
with the same criteria.

``ArxRls`` is the multi-output ARX model with a bias,

    yhat(k+1) = Theta^T phi(k),
    phi(k) = [y(k), ..., y(k-n_y+1), u(k), ..., u(k-n_u+1), 1],

fitted by exponentially weighted recursive least squares (Ljung,
*System Identification*, 2nd ed., eq. 11.12 with lambda the forgetting
factor), one covariance shared by all outputs since they share phi:

    K = P phi / (lambda + phi^T P phi)
    Theta <- Theta + K (y(k+1) - Theta^T phi)^T
    P <- (P - K phi^T P) / lambda
"""

import numpy as np

from sernn_ident.learners.taps import TappedRegressor


class Persistence:
    """The naive predictor ``yhat(k+1) = y(k)``."""

    layer_names = ()
    clip_count = 0

    def __init__(self, n_outputs, n_inputs=0):
        self.P = int(n_outputs)
        self.M = int(n_inputs)
        self._y = np.zeros(self.P)

    def update(self, y):
        """Remember y(k)."""
        self._y = np.asarray(y, dtype=float).reshape(self.P).copy()

    def predict(self, u=None):
        """yhat(k+1) = y(k)."""
        return self._y.copy()

    def step(self, y, u=None):
        """``update(y)`` then ``predict(u)``."""
        self.update(y)
        return self.predict(u)

    def is_finite(self):
        """Always True (nothing is estimated)."""
        return True

    @property
    def n_parameters(self):
        """Stored parameters: none."""
        return 0


class ArxRls:
    """Linear ARX model of orders (n_y, n_u) with bias, by RLS with forgetting.

    Parameters
    ----------
    n_outputs, n_inputs : int
        P outputs and M inputs.
    order_y, order_u : int
        Tapped delays of the outputs (>= 1) and the inputs (>= 0) in phi.
    forgetting : float
        lambda in (0, 1]; 1 is ordinary least squares.
    p0 : float
        Initial covariance P(0) = p0 I (large: little trust in Theta(0) = 0).
    """

    layer_names = ()
    clip_count = 0

    def __init__(self, n_outputs, n_inputs, order_y=1, order_u=1, forgetting=0.98,
                 p0=1e4):
        self.taps = TappedRegressor(n_outputs, n_inputs, order_y, order_u)
        self.P, self.M = self.taps.P, self.taps.M
        self.order_y, self.order_u = self.taps.order_y, self.taps.order_u
        if not 0.0 < float(forgetting) <= 1.0:
            raise ValueError(f'forgetting must be in (0, 1], got {forgetting}')
        if not (np.isfinite(p0) and p0 > 0):
            raise ValueError(f'p0 must be finite and > 0, got {p0}')
        self.forgetting = float(forgetting)
        self.n_phi = self.taps.size + 1
        self.theta = np.zeros((self.n_phi, self.P))
        self.covariance = np.eye(self.n_phi) * float(p0)
        self._phi = None            # phi(k-1), the regressor of the pending prediction

    def update(self, y):
        """Train on (phi(k-1), y(k)) (Ljung eq. 11.12) and shift y(k) into the taps."""
        y = np.asarray(y, dtype=float).reshape(self.P)
        if self._phi is not None:
            phi = self._phi
            Pphi = self.covariance @ phi
            gain = Pphi / (self.forgetting + phi @ Pphi)
            err = y - self.theta.T @ phi
            self.theta += np.outer(gain, err)
            self.covariance = (self.covariance - np.outer(gain, Pphi)) / self.forgetting
            self.covariance = 0.5 * (self.covariance + self.covariance.T)
        self.taps.push_output(y)

    def predict(self, u):
        """Form phi(k) from the taps and u(k); return yhat(k+1) = Theta^T phi(k)."""
        self._phi = np.append(self.taps.push_input(u), 1.0)
        return self.theta.T @ self._phi

    def step(self, y, u):
        """``update(y)`` then ``predict(u)``."""
        self.update(y)
        return self.predict(u)

    def is_finite(self):
        """True when Theta and the covariance are finite."""
        return bool(np.all(np.isfinite(self.theta)) and np.all(np.isfinite(self.covariance)))

    @property
    def n_parameters(self):
        """Stored parameters: Theta and the upper triangle of the covariance."""
        return self.theta.size + self.n_phi * (self.n_phi + 1) // 2
