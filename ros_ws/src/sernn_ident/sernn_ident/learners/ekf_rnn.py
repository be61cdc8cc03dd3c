"""Recurrent net trained by the node-decoupled extended Kalman filter (Puskorius & Feldkamp).

G. V. Puskorius, L. A. Feldkamp, "Neurocontrol of nonlinear dynamical
systems with Kalman filter trained recurrent networks", IEEE Trans. Neural
Networks 5(2), 1994, eq. 6-9 (also Haykin (ed.), "Kalman filtering and
neural networks", 2001, ch. 2, eq. 2.12-2.15). Network (one hidden layer of
N fully recurrent tanh units, linear outputs), driven by s(k) = [y(k); u(k)]::

    h(k) = tanh(W_h [s(k); h(k-1); 1]),   yhat(k+1) = W_o [h(k); 1]

The weights are split into groups g, one per neuron (node decoupling: the
incoming weights of each hidden and each output neuron); with H_g =
d yhat / d w_g (n_g x P) and xi = y(k+1) - yhat(k+1)::

    A = (R + sum_g H_g^T P_g H_g)^-1
    K_g = P_g H_g A,   w_g <- w_g + K_g xi,   P_g <- P_g - K_g H_g^T P_g + Q

The derivatives of h with respect to W_h follow h through time by real-time
recurrent learning (Williams & Zipser 1989), as in the paper's dynamic
derivatives: Lambda[i, j, l] = d h_i / d W_h[j, l],

    Lambda(k) = diag(1 - h(k)^2) (e_j x_h(k)^T  +  W_hh Lambda(k-1)),

the measured y(k) in s(k) carrying no derivative (teacher forcing).
"""

import numpy as np

from sernn_ident.learners.api import OnlineLearner, upper_triangle


class EkfRnn(OnlineLearner):
    """Recurrent net (``n_hidden`` tanh units) trained by NDEKF.

    Parameters
    ----------
    n_outputs, n_inputs : int
        P and M.
    n_hidden : int
        N recurrent hidden units.
    p0 : float
        Initial covariance of every group, P_g(0) = p0 I.
    r : float
        Measurement noise covariance R = r I (1 / r acts as a learning rate).
    q : float
        Process noise Q = q I added to each P_g (keeps the filter adaptive).
    weight_scale : float
        Standard deviation of the initial weights, divided by sqrt(fan-in).
    seed : int
        Seed of the initial weights.
    initial_weights : dict, optional
        ``W_h`` (N, P + M + N + 1) and ``W_o`` (P, N + 1) instead of random ones.
    """

    def __init__(self, n_outputs, n_inputs, n_hidden=8, p0=100.0, r=0.1, q=1e-5,
                 weight_scale=1.0, seed=0, initial_weights=None):
        self.P = int(n_outputs)
        self.M = int(n_inputs)
        self.N = int(n_hidden)
        if self.N < 1 or p0 <= 0 or r <= 0 or q < 0:
            raise ValueError(f'need n_hidden >= 1, p0 > 0, r > 0, q >= 0; got {n_hidden}, '
                             f'{p0}, {r}, {q}')
        self.d = self.P + self.M
        self.n_h = self.d + self.N + 1                 # fan-in of a hidden neuron
        rng = np.random.default_rng(seed)
        if initial_weights is not None:
            self.W_h = np.array(initial_weights['W_h'], dtype=float).reshape(self.N, self.n_h)
            self.W_o = np.array(initial_weights['W_o'], dtype=float).reshape(self.P, self.N + 1)
        else:
            self.W_h = rng.normal(0.0, weight_scale / np.sqrt(self.n_h), (self.N, self.n_h))
            self.W_o = rng.normal(0.0, weight_scale / np.sqrt(self.N + 1), (self.P, self.N + 1))
        self.P_h = np.broadcast_to(p0 * np.eye(self.n_h), (self.N, self.n_h, self.n_h)).copy()
        self.P_o = np.broadcast_to(p0 * np.eye(self.N + 1),
                                   (self.P, self.N + 1, self.N + 1)).copy()
        self.r = float(r)
        self.q = float(q)
        self.h = np.zeros(self.N)
        self.Lambda = np.zeros((self.N, self.N, self.n_h))   # d h_i / d W_h[j, l]
        self._y = np.zeros(self.P)
        self._z = None                                       # [h(k); 1] of the prediction
        self._yhat = None

    def update(self, y):
        """NDEKF step (eq. 6-9 of the paper) on y(k) and the prediction made at k-1."""
        y = np.asarray(y, dtype=float).reshape(self.P)
        if self._z is not None:
            self._filter(y)
        self._y = y

    def _filter(self, y):
        z = self._z
        xi = y - self._yhat
        H_h = np.transpose(self.jacobian_hidden(), (1, 2, 0))               # (N, n_h, P)
        PH_h = np.matmul(self.P_h, H_h)                                     # (N, n_h, P)
        # output group p: H_p = z e_p^T, so H_p^T P_p H_p = (z^T P_p z) e_p e_p^T
        Pz = self.P_o @ z                                                   # (P, N + 1)
        S = self.r * np.eye(self.P) + np.einsum('jlp,jlq->pq', H_h, PH_h)
        S[np.diag_indices(self.P)] += Pz @ z
        A = np.linalg.inv(S)
        K_h = np.matmul(PH_h, A)                                            # (N, n_h, P)
        self.W_h += K_h @ xi
        self.P_h -= np.matmul(K_h, np.transpose(PH_h, (0, 2, 1)))
        K_o = Pz[:, :, None] * A[:, None, :]                                # (P, N + 1, P)
        self.W_o += K_o @ xi
        self.P_o -= _output_downdate(Pz, A)
        if self.q:
            self.P_h += self.q * np.eye(self.n_h)
            self.P_o += self.q * np.eye(self.N + 1)

    def predict(self, u):
        """h(k) from s(k) = [y(k); u(k)] and h(k-1), its RTRL derivatives; yhat(k+1)."""
        s = np.concatenate([self._y, np.asarray(u, dtype=float).reshape(self.M)])
        x_h = np.concatenate([s, self.h, [1.0]])
        h = np.tanh(self.W_h @ x_h)
        W_hh = self.W_h[:, self.d:self.d + self.N]
        # Lambda(k) = diag(1 - h^2) (e_j x_h^T + W_hh Lambda(k-1))
        lam = np.einsum('im,mjl->ijl', W_hh, self.Lambda)
        lam[np.arange(self.N), np.arange(self.N), :] += x_h
        self.Lambda = (1.0 - h ** 2)[:, None, None] * lam
        self.h = h
        self._z = np.concatenate([h, [1.0]])
        self._yhat = self.W_o @ self._z
        return self._yhat.copy()

    def jacobian_hidden(self):
        """d yhat_p(k+1) / d W_h[j, l] = sum_i W_o[p, i] Lambda[i, j, l], shape (P, N, n_h)."""
        return np.einsum('pi,ijl->pjl', self.W_o[:, :self.N], self.Lambda)

    def _arrays(self):
        return (self.W_h, self.W_o, self.P_h, self.P_o, self.Lambda)

    @property
    def n_parameters(self):
        """Weights, the upper triangles of the group covariances and the RTRL derivatives."""
        return (self.W_h.size + self.W_o.size + self.N * upper_triangle(self.n_h)
                + self.P * upper_triangle(self.N + 1) + self.Lambda.size)


def _output_downdate(Pz, A):
    """K_p H_p^T P_p of output group p: (P_p z) A[p, p] (P_p z)^T, shape (P, N+1, N+1)."""
    return np.diagonal(A)[:, None, None] * Pz[:, :, None] * Pz[:, None, :]
