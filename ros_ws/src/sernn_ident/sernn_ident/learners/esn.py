"""Echo state network with an online RLS readout (Jaeger 2001; Jaeger & Haas 2004).

Reservoir of N leaky-integrator tanh units driven by s(k) = [y(k); u(k)]
(Jaeger, Lukosevicius, Popovici & Siewert 2007, eq. 2.2; Lukosevicius 2012,
"A practical guide to applying echo state networks", eq. 2-3)::

    x~(k) = tanh(W_in [1; s(k)] + W x(k-1))
    x(k)  = (1 - a) x(k-1) + a x~(k)
    yhat(k+1) = W_out^T z(k),   z(k) = [1; s(k); x(k)]

W is sparse with uniform nonzeros, rescaled to spectral radius rho (< 1 for
the echo state property, Jaeger 2001 prop. 3); W_in uniform in
[-input_scaling, input_scaling]. Only W_out is trained, by exponentially
weighted RLS (Jaeger 2002, "Tutorial on training recurrent neural
networks", GMD report 159, sec. 8; the equations of Ljung eq. 11.12)::

    g = P z / (lambda + z^T P z);  W_out += g e^T;  P = (P - g z^T P) / lambda
"""

import numpy as np

from sernn_ident.learners.api import OnlineLearner, upper_triangle


class EchoStateNetwork(OnlineLearner):
    """ESN with RLS readout.

    Parameters
    ----------
    n_outputs, n_inputs : int
        P and M.
    n_reservoir : int
        N reservoir units.
    spectral_radius : float
        rho, largest |eigenvalue| of W after rescaling.
    leak : float
        Leak rate a in (0, 1] (1: no leaky integration).
    input_scaling : float
        Half-width of the uniform distribution of W_in (bias column included).
    connectivity : float
        Fraction of nonzero entries of W.
    forgetting : float
        RLS forgetting factor lambda in (0, 1].
    p0 : float
        Initial readout covariance P(0) = p0 I (1 / p0 acts as ridge).
    seed : int
        Seed of the reservoir and input weights.
    """

    def __init__(self, n_outputs, n_inputs, n_reservoir=100, spectral_radius=0.9, leak=1.0,
                 input_scaling=0.5, connectivity=0.1, forgetting=0.999, p0=100.0, seed=0):
        self.P = int(n_outputs)
        self.M = int(n_inputs)
        self.N = int(n_reservoir)
        if not 0.0 < leak <= 1.0:
            raise ValueError(f'leak must be in (0, 1], got {leak}')
        if not 0.0 < forgetting <= 1.0:
            raise ValueError(f'forgetting must be in (0, 1], got {forgetting}')
        if self.N < 1 or spectral_radius <= 0 or not 0 < connectivity <= 1:
            raise ValueError('need n_reservoir >= 1, spectral_radius > 0, connectivity in (0, 1]'
                             f'; got {n_reservoir}, {spectral_radius}, {connectivity}')
        self.spectral_radius = float(spectral_radius)
        self.leak = float(leak)
        self.forgetting = float(forgetting)
        rng = np.random.default_rng(seed)
        d = self.P + self.M
        self.W_in = rng.uniform(-input_scaling, input_scaling, size=(self.N, 1 + d))
        mask = rng.random((self.N, self.N)) < connectivity
        W = np.where(mask, rng.uniform(-1.0, 1.0, size=(self.N, self.N)), 0.0)
        radius = np.max(np.abs(np.linalg.eigvals(W))) if mask.any() else 0.0
        self.W = W * (self.spectral_radius / radius) if radius > 0 else W
        self.n_z = 1 + d + self.N
        self.W_out = np.zeros((self.n_z, self.P))
        self.covariance = np.eye(self.n_z) * float(p0)
        self.x = np.zeros(self.N)
        self._y = np.zeros(self.P)
        self._z = None                      # z(k-1), the regressor of the pending prediction

    def update(self, y):
        """RLS step of the readout on (z(k-1), y(k)); remember y(k)."""
        y = np.asarray(y, dtype=float).reshape(self.P)
        if self._z is not None:
            z = self._z
            Pz = self.covariance @ z
            gain = Pz / (self.forgetting + z @ Pz)
            self.W_out += np.outer(gain, y - self.W_out.T @ z)
            self.covariance = (self.covariance - np.outer(gain, Pz)) / self.forgetting
            self.covariance = 0.5 * (self.covariance + self.covariance.T)
        self._y = y

    def predict(self, u):
        """Advance the reservoir with s(k) = [y(k); u(k)]; return yhat(k+1) = W_out^T z(k)."""
        s = np.concatenate([self._y, np.asarray(u, dtype=float).reshape(self.M)])
        pre = self.W_in[:, 0] + self.W_in[:, 1:] @ s + self.W @ self.x
        self.x = (1.0 - self.leak) * self.x + self.leak * np.tanh(pre)
        self._z = np.concatenate([[1.0], s, self.x])
        return self.W_out.T @ self._z

    def _arrays(self):
        return (self.W_out, self.covariance, self.x)

    @property
    def n_parameters(self):
        """W_in, the nonzeros of W, W_out and the upper triangle of P."""
        return (self.W_in.size + int(np.count_nonzero(self.W)) + self.W_out.size
                + upper_triangle(self.n_z))
