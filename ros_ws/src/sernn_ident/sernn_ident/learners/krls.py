"""Kernel RLS with approximate-linear-dependence sparsification (Engel, Mannor & Meir 2004).

Y. Engel, S. Mannor, R. Meir, "The kernel recursive least-squares
algorithm", IEEE Trans. Signal Processing 52(8), 2004, Table 1. The model is
``f(x) = sum_j alpha_j k(d_j, x)`` over a dictionary {d_j}; for each sample
(x_t, y_t), with k~ = [k(d_j, x_t)]_j and K~^-1 the inverse dictionary Gram::

    a = K~^-1 k~,   delta = k(x_t, x_t) - k~^T a            (ALD test, eq. 3.3)
    e = y_t - k~^T alpha
    delta > nu (and room in the budget): add x_t,
        K~^-1 <- [delta K~^-1 + a a^T, -a; -a^T, 1] / delta   (eq. 3.14)
        P <- [P, 0; 0, 1],  alpha <- [alpha - a e / delta; e / delta]
    else:
        q = P a / (1 + a^T P a);  P <- P - q a^T P;  alpha <- alpha + K~^-1 q e

The dictionary budget (an extension of the paper) caps its size: once full,
every sample takes the second branch (its projection on the dictionary's
span). The regressor is the tapped delay line of
:class:`sernn_ident.learners.taps.TappedRegressor`. Kernels: Gaussian
``exp(-|x - x'|^2 / (2 sigma^2))`` or polynomial ``(x^T x' + c)^degree``.
"""

import numpy as np

from sernn_ident.learners.api import OnlineLearner, upper_triangle
from sernn_ident.learners.taps import TappedRegressor

KERNELS = ('gaussian', 'polynomial')


class KernelRls(OnlineLearner):
    """KRLS-ALD on phi(k) -> y(k+1), all P outputs sharing the dictionary.

    Parameters
    ----------
    n_outputs, n_inputs : int
        P and M.
    order_y, order_u : int
        Taps of outputs and inputs in phi (see ``TappedRegressor``).
    kernel : str
        ``gaussian`` (width ``sigma``) or ``polynomial`` (``degree``, offset ``c``).
    nu : float
        ALD threshold: a sample joins the dictionary when delta > nu.
    budget : int
        Largest dictionary size.
    """

    def __init__(self, n_outputs, n_inputs, order_y=2, order_u=2, kernel='gaussian',
                 sigma=1.0, degree=2, c=1.0, nu=1e-3, budget=200):
        if kernel not in KERNELS:
            raise ValueError(f'kernel={kernel!r} is not allowed; expected one of '
                             f'{", ".join(KERNELS)}')
        if not (sigma > 0 and nu >= 0 and int(budget) >= 1):
            raise ValueError(f'need sigma > 0, nu >= 0, budget >= 1; got {sigma}, {nu}, '
                             f'{budget}')
        self.P = int(n_outputs)
        self.M = int(n_inputs)
        self.taps = TappedRegressor(self.P, self.M, order_y, order_u)
        self.kernel = kernel
        self.sigma = float(sigma)
        self.degree = int(degree)
        self.c = float(c)
        self.nu = float(nu)
        self.budget = int(budget)
        d = self.taps.size
        self.dictionary = np.zeros((0, d))
        self.K_inv = np.zeros((0, 0))
        self.covariance = np.zeros((0, 0))
        self.alpha = np.zeros((0, self.P))
        self._phi = None
        self._k = None                    # k~(phi(k-1)) computed at the prediction

    def _kernel_vector(self, x):
        D = self.dictionary
        if self.kernel == 'gaussian':
            return np.exp(-np.sum((D - x) ** 2, axis=1) / (2.0 * self.sigma ** 2))
        return (D @ x + self.c) ** self.degree

    def _kernel_self(self, x):
        if self.kernel == 'gaussian':
            return 1.0
        return float((x @ x + self.c) ** self.degree)

    def update(self, y):
        """One KRLS-ALD step on (phi(k-1), y(k)) (Engel et al. 2004, Table 1)."""
        y = np.asarray(y, dtype=float).reshape(self.P)
        if self._phi is not None:
            self._learn(self._phi, self._k, y)
        self.taps.push_output(y)

    def _learn(self, x, kt, y):
        m = self.dictionary.shape[0]
        a = self.K_inv @ kt
        delta = self._kernel_self(x) - kt @ a
        err = y - kt @ self.alpha
        if m == 0 or (delta > self.nu and m < self.budget):
            if m == 0:
                delta = self._kernel_self(x)
                if delta <= 0:
                    return
            # eq. 3.14: grow K~^-1 by one row and column
            K_inv = np.empty((m + 1, m + 1))
            K_inv[:m, :m] = delta * self.K_inv + np.outer(a, a)
            K_inv[:m, m] = -a
            K_inv[m, :m] = -a
            K_inv[m, m] = 1.0
            self.K_inv = K_inv / delta
            P = np.zeros((m + 1, m + 1))
            P[:m, :m] = self.covariance
            P[m, m] = 1.0
            self.covariance = P
            self.alpha = np.vstack([self.alpha - np.outer(a, err) / delta, err / delta])
            self.dictionary = np.vstack([self.dictionary, x])
            return
        Pa = self.covariance @ a
        q = Pa / (1.0 + a @ Pa)
        self.covariance = self.covariance - np.outer(q, Pa)
        self.alpha = self.alpha + np.outer(self.K_inv @ q, err)

    def predict(self, u):
        """Form phi(k) with u(k); return yhat(k+1) = k~(phi(k))^T alpha."""
        self._phi = self.taps.push_input(u)
        self._k = self._kernel_vector(self._phi)
        return self._k @ self.alpha

    def _arrays(self):
        return (self.alpha, self.K_inv, self.covariance)

    @property
    def dictionary_size(self):
        """m, number of dictionary samples."""
        return self.dictionary.shape[0]

    @property
    def n_parameters(self):
        """Dictionary, alpha and the upper triangles of K~^-1 and P."""
        m = self.dictionary_size
        return self.dictionary.size + self.alpha.size + 2 * upper_triangle(m)
