"""Per-neuron recursive least-squares estimators of one layer, vectorised (thesis 5.3-5.4).

Each neuron ``j`` of a layer owns a weight vector ``w_j`` (n,), a covariance
``P_j`` (n, n), a forgetting factor ``gamma_j`` and, for MRLS, a vector
``Q_j`` (n,). They are stacked: ``W`` (L, n), ``P`` (L, n, n), ``Q`` (L, n),
``gamma`` (L,), and one update of the whole layer is a handful of batched
array operations (no Python loop over neurons).

SRLS, eq. 5.4-5.5, with ``gamma = gamma(k-1)``:

.. math::

    P(k) = \\frac{1}{\\gamma} \\Big[P(k-1) - \\frac{P(k-1) x x^T P(k-1)}
                                           {\\gamma + x^T P(k-1) x}\\Big], \\quad
    e(k) = z(k) - x^T w(k-1), \\quad
    w(k) = w(k-1) + P(k) x e(k)

MRLS, eq. 5.26-5.28, adds

.. math::

    w(k) \\mathrel{+}= P(k) \\gamma(k-1) Q(k-1) e_{prev}, \\qquad
    Q(k) = \\gamma(k-1) Q(k-1) + x(k-1)

with ``e_prev`` the previous step's *a posteriori* error (eq. 5.19,
``z(k-1) - x(k-2)^T w(k-1)``) or *a priori* error (eq. 5.26,
``z(k-1) - x(k-2)^T w(k-2)``). Periodic resetting (5.4.7): ``P_seed = P(r)``
is kept once; at updates ``k = 2r, 3r, ...`` the covariance update starts from
``P_seed`` instead of ``P(k-1)``.
"""

import numpy as np

from sernn_ident.forgetting import averaged_variable, cauchy_forgetting, cauchy_variable


_NUMBA_UPDATE = []


def _numba_update():
    """:func:`sernn_ident.rls_kernel.rls_update`; ValueError without numba."""
    if not _NUMBA_UPDATE:
        from sernn_ident import rls_kernel
        if not rls_kernel.available():
            raise ValueError("kernel='numba' needs the numba package (pip install -r "
                             "requirements/kernel.txt); kernel='numpy' needs nothing more")
        _NUMBA_UPDATE.append(rls_kernel.rls_update)
    return _NUMBA_UPDATE[0]


class LayerEstimator:
    """SRLS / MRLS estimators of the ``L`` neurons of one layer.

    Parameters
    ----------
    n_neurons : int
        L, neurons of the layer.
    n_regressors : int
        n, length of each neuron's regressor.
    config : sernn_ident.config.IdentifierConfig
    weights : numpy.ndarray, shape (L, n), optional
        Initial weights (row j = neuron j); zeros if omitted.
    """

    def __init__(self, n_neurons, n_regressors, config, weights=None):
        self.L = int(n_neurons)
        self.n = int(n_regressors)
        self.cfg = config
        self.W = np.zeros((self.L, self.n)) if weights is None else \
            np.array(weights, dtype=float).reshape(self.L, self.n)
        # P(0) = p0 I
        self.P = np.broadcast_to(config.p0 * np.eye(self.n), (self.L, self.n, self.n)).copy()
        self.Q = np.zeros((self.L, self.n))
        self.gamma = np.full(self.L, config.cff if config.forgetting == 'constant'
                             else config.gamma0)
        self.k = 0                       # number of updates done
        self.P_seed = None               # P(r), taken once
        self.Q_seed = None               # Q(r) (extension mrls_q_reset: seed)
        self.reset_count = 0
        self.x_prev = None               # x(k-2) at the next update
        self.z_prev = None               # z(k-1)
        self.e_prior_prev = np.zeros(self.L)
        self.signal_prev = None          # forgetting signal at k-1
        self.avg_prev = None             # (s, u) at k-1 for eq. 7.6
        self.last_error = np.zeros(self.L)
        self.adapting = True             # False: updates leave W, P, Q, gamma as they are
        if config.kernel == 'numba':
            _numba_update()              # fails here, not at the first update, without numba

    # -- state ---------------------------------------------------------------
    _FIELDS = ('W', 'P', 'Q', 'gamma', 'k', 'P_seed', 'Q_seed', 'reset_count', 'x_prev', 'z_prev',
               'e_prior_prev', 'signal_prev', 'avg_prev', 'last_error')

    def state_dict(self):
        """Deep copy of the full state (arrays copied)."""
        out = {}
        for f in self._FIELDS:
            v = getattr(self, f)
            if isinstance(v, np.ndarray):
                v = v.copy()
            elif isinstance(v, tuple):
                v = tuple(np.array(a, copy=True) for a in v)
            out[f] = v
        return out

    def load_state_dict(self, d):
        """Restore a :meth:`state_dict` (copied in)."""
        for f in self._FIELDS:
            v = d[f]
            if isinstance(v, np.ndarray):
                v = v.copy()
            elif isinstance(v, tuple):
                v = tuple(np.array(a, copy=True) for a in v)
            setattr(self, f, v)

    @property
    def covariance_trace(self):
        """trace(P_j) of every neuron, shape (L,)."""
        return np.trace(self.P, axis1=1, axis2=2).copy()

    @property
    def q_sum(self):
        """Sum of the elements of Q_j (thesis figs. 57, 72), shape (L,)."""
        return self.Q.sum(axis=1)

    def reset_covariance(self):
        """Run-time reset (not in the thesis): ``P = p0 I``, ``Q = 0``, the first
        forgetting factor; the weights and the periodic schedule stay."""
        cfg = self.cfg
        self.P = np.broadcast_to(cfg.p0 * np.eye(self.n), (self.L, self.n, self.n)).copy()
        self.Q = np.zeros((self.L, self.n))
        self.gamma = np.full(self.L, cfg.cff if cfg.forgetting == 'constant' else cfg.gamma0)

    def prime(self, signal=None, avg=None):
        """Store the forgetting signal of the first sample (before any update)."""
        if signal is not None:
            self.signal_prev = np.array(signal, dtype=float).reshape(self.L)
        if avg is not None:
            self.avg_prev = tuple(np.array(a, dtype=float).reshape(self.L) for a in avg)

    # -- one update ----------------------------------------------------------
    def update(self, x, z, signal=None, avg=None):
        """One SRLS/MRLS update of all neurons of the layer (eq. 5.4-5.5 / 5.26-5.28).

        Parameters
        ----------
        x : numpy.ndarray, shape (n,) or (L, n)
            Regressor ``x_j(k-1)``, shared by all neurons or one per neuron
            (Taylor linearisation).
        z : numpy.ndarray, shape (L,)
            Linearised targets ``z_j(k)``.
        signal : numpy.ndarray, shape (L,), optional
            Measurement read by the variable forgetting rule (eq. 5.32).
        avg : tuple of numpy.ndarray (s, u), each shape (L,), optional
            ``s = y_act + y_nn + y_des`` and ``u`` for ``vff_signal: averaged`` (eq. 7.6).

        Returns
        -------
        numpy.ndarray, shape (L,)
            The a priori errors ``e_j(k) = z_j(k) - x_j^T w_j(k-1)``.
        """
        cfg = self.cfg
        # X: (1, n) for a shared regressor (broadcast over the neurons), else (L, n)
        X = np.asarray(x, dtype=float)
        X = X.reshape(1, self.n) if X.ndim == 1 else X.reshape(self.L, self.n)
        z = np.asarray(z, dtype=float).reshape(self.L)
        if not self.adapting:
            # adaptation disabled: the a priori error only; W, P, Q, gamma, k stay
            e = z - np.einsum('li,li->l', X, self.W)
            self._keep_regressor(X)
            self.z_prev = z.copy()
            self.e_prior_prev = self.last_error = e
            return e
        self.k += 1
        k, r = self.k, cfg.reset_period
        gamma = self.gamma                          # gamma(k-1)

        # periodic resetting (5.4.7): at k = 2r, 3r, ... start from P_seed = P(r)
        P_prev = self.P
        if r > 0 and self.P_seed is not None and k % r == 0:
            P_prev = self.P_seed
            self.reset_count += 1
            # extension (off in the thesis): restart Q with P
            if cfg.mrls_q_reset == 'seed':
                self.Q = self.Q_seed.copy()
            elif cfg.mrls_q_reset == 'zero':
                self.Q = np.zeros_like(self.Q)

        e_prev = None
        if cfg.estimator == 'mrls':
            if self.x_prev is None:
                e_prev = np.zeros(self.L)
            elif cfg.mrls_error == 'posterior':
                # eq. 5.19: e_prev = z(k-1) - x(k-2)^T w(k-1)
                e_prev = self.z_prev - np.einsum('li,li->l', self.x_prev, self.W)
            else:
                # eq. 5.26: e_prev = z(k-1) - x(k-2)^T w(k-2), the previous a priori error
                e_prev = self.e_prior_prev
        if cfg.kernel == 'numba':
            lo, hi = cfg.trace_min, cfg.trace_max
            P_new, e, self.W, Q = _numba_update()(
                P_prev, X, z, self.W, gamma, self.Q,
                self.e_prior_prev if e_prev is None else e_prev, e_prev is not None,
                float(cfg.mrls_scale), -1.0 if lo is None else float(lo),
                -1.0 if hi is None else float(hi))
            if e_prev is not None:
                self.Q = Q
        else:
            P_new, e = self._update_numpy(P_prev, X, z, gamma, e_prev)
        self.P = P_new
        if r > 0 and k == r:
            self.P_seed = P_new.copy()              # P_seed = P(r), taken once
            self.Q_seed = self.Q.copy()

        # forgetting factor gamma(k), used by the next update
        self.gamma = self._next_forgetting(signal, avg)
        self._keep_regressor(X)
        self.z_prev = z.copy()
        self.e_prior_prev = e
        self.last_error = e
        return e

    def _update_numpy(self, P_prev, X, z, gamma, e_prev):
        """The numpy arithmetic of :meth:`update`: sets W (and Q for MRLS); returns P(k), e(k)."""
        cfg = self.cfg
        # eq. 5.5: P(k) = [P - P x x^T P / (gamma + x^T P x)] / gamma
        Px = np.matmul(P_prev, X[:, :, None])[:, :, 0]               # (L, n)
        denom = gamma + np.einsum('li,li->l', X, Px)                  # (L,)
        P_new = (P_prev - Px[:, :, None] * Px[:, None, :] / denom[:, None, None]) \
            / gamma[:, None, None]
        # symmetrise
        P_new = 0.5 * (P_new + np.swapaxes(P_new, 1, 2))
        P_new = self._bound_trace(P_new)

        # eq. 5.4: a priori error e(k) = z(k) - x^T w(k-1)
        e = z - np.einsum('li,li->l', X, self.W)
        # eq. 5.4: w(k) = w(k-1) + P(k) x e(k)
        step = X * e[:, None]
        if e_prev is not None:
            # eq. 5.26: + P(k) gamma(k-1) Q(k-1) e_prev
            step = step + cfg.mrls_scale * (gamma[:, None] * self.Q) * e_prev[:, None]
            # eq. 5.27: Q(k) = gamma(k-1) Q(k-1) + x(k-1)
            self.Q = gamma[:, None] * self.Q + X
        self.W = self.W + np.matmul(P_new, step[:, :, None])[:, :, 0]
        return P_new, e

    def _keep_regressor(self, X):
        """``x_prev = X`` (L, n), written into the array kept from the last update."""
        if self.x_prev is None or self.x_prev.shape != (self.L, self.n):
            self.x_prev = np.empty((self.L, self.n))
        self.x_prev[...] = X

    def _bound_trace(self, P):
        """Extension (off in the thesis presets): rescale P_j into [trace_min, trace_max]."""
        lo, hi = self.cfg.trace_min, self.cfg.trace_max
        if lo is None and hi is None:
            return P
        tr = np.trace(P, axis1=1, axis2=2)
        scale = np.ones(self.L)
        if hi is not None:
            scale = np.where(tr > hi, hi / tr, scale)
        if lo is not None:
            scale = np.where((tr < lo) & (tr > 0), lo / np.where(tr > 0, tr, 1.0), scale)
        return P * scale[:, None, None]

    def _next_forgetting(self, signal, avg):
        cfg = self.cfg
        if cfg.forgetting == 'constant':
            # EW-CFF
            return np.full(self.L, cfg.cff)
        if cfg.vff_signal == 'averaged' and avg is not None:
            s, u = (np.asarray(a, dtype=float).reshape(self.L) for a in avg)
            prev, self.avg_prev = self.avg_prev, (s, u)
            if prev is None:
                return np.full(self.L, cfg.gamma0)
            # eq. 7.6: x = (s(k) u(k-1) + eps) / (s(k-1) u(k) + eps)
            x = averaged_variable(s, prev[0], u, prev[1], cfg.vff_eps)
        else:
            if signal is None:
                return self.gamma.copy()
            signal = np.asarray(signal, dtype=float).reshape(self.L)
            prev, self.signal_prev = self.signal_prev, signal
            if prev is None:
                return np.full(self.L, cfg.gamma0)
            # figs. 35-40: x = ratio of y(k) and y(k-1)
            x = cauchy_variable(signal, prev, cfg.vff_rule)
        # eq. 5.31: gamma = max(gamma_min, c / (c + x^2))
        return cauchy_forgetting(x, cfg.vff_c, cfg.vff_gamma_min)
