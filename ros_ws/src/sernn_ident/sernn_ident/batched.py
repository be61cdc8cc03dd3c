"""S single-layer SERNN identifiers stepped at once, with the node's divergence guard.

:class:`BatchedSERNN` does for S runs of equal shape what
:class:`sernn_ident.guarded_step.GuardedIdentifier` around a
:class:`sernn_ident.network.SingleLayerSERNN` does for one, every array with
a leading run axis S (neuron axis L = P, regressor length n = 2P + M)::

    yhat(k) = g(A^T y(k-1) + B^T u(k-1) + C^T E_o(k-1))        (eq. 7.2; k > 0)
    z(k) = ginv(y(k))                                           (linear observation, 5.5.1)
    P(k) = [P - P x x^T P / (gamma + x^T P x)] / gamma          (eq. 5.5; symmetrised)
    e(k) = z(k) - x^T w(k-1);  w(k) = w(k-1) + P(k) x e(k)      (eq. 5.4)
    MRLS: w(k) += P(k) gamma Q(k-1) e_prev;  Q(k) = gamma Q(k-1) + x   (eq. 5.26-5.28)
    periodic resetting: at k = 2r, 3r, ... start from P(r)      (5.4.7)
    gamma(k): EW-CFF, or eq. 5.31 on the variable of figs. 35-40 / eq. 7.6
    E_o(k) = y(k) - yhat(k)
    guard: a run whose update leaves |w| or trace(P_j) beyond the limits (or
    non-finite) gets the state of its last good sample back (counted)

The arithmetic is that of :class:`sernn_ident.estimator.LayerEstimator`'s
numpy kernel, operation for operation, on stacks (``np.matmul`` broadcast
over the runs, ``np.einsum`` with the run axis added), so each run's numbers
are the single identifier's bit for bit (tests/test_batched_loop.py).

Supported: ``network: single_layer``, ``linearisation: linear_observation``,
``scaling: none``, ``order_y = order_u = 1``, ``kernel: numpy``; every
estimator, forgetting and reset option.  :func:`check_supported` refuses the
rest by name.
"""

import numpy as np

from .forgetting import averaged_variable, cauchy_forgetting, cauchy_variable

__all__ = ['BatchedSERNN', 'check_supported']

#: Identifier options the batched identifier implements only with these values.
REQUIRED = {'network': ('single_layer',), 'linearisation': ('linear_observation',),
            'scaling': ('none',), 'order_y': (1,), 'order_u': (1,), 'kernel': ('numpy',)}

#: The state arrays of one run (leading axis S), restored together by the guard.
STATE = ('W', 'P', 'Q', 'gamma', 'k', 'P_seed', 'Q_seed', 'has_seed', 'reset_count',
         'x_prev', 'has_x_prev', 'z_prev', 'e_prior_prev', 'signal_prev', 'avg_s_prev',
         'avg_u_prev', 'y', 'yhat', 'yhat_next', 'prediction_error')


def check_supported(config):
    """Raise ValueError naming the first option of ``config`` (IdentifierConfig) not supported."""
    for key, allowed in REQUIRED.items():
        value = getattr(config, key)
        if value not in allowed:
            raise ValueError(f'batched identifier: identifier.{key}={value!r} is not '
                             f'supported; supported: {", ".join(map(repr, allowed))}')


class BatchedSERNN:
    """S guarded single-layer SERNNs of one configuration.

    Parameters
    ----------
    nets : sequence of sernn_ident.network.SingleLayerSERNN
        Freshly built (initial weights set, no sample seen), one per run, all
        with equal configuration and sizes: their initial states are stacked.
    weight_limit, covariance_trace_limit : float
        The guard's limits (:class:`sernn_ident.guarded_step.GuardedIdentifier`).

    Attributes
    ----------
    recoveries : numpy.ndarray, shape (S,)
        Updates undone per run.
    """

    def __init__(self, nets, weight_limit, covariance_trace_limit):
        nets = list(nets)
        cfg = nets[0].cfg
        for net in nets:
            if type(net).__name__ != 'SingleLayerSERNN':
                raise ValueError(f'batched identifier: {type(net).__name__} is not '
                                 'supported; supported: SingleLayerSERNN')
            check_supported(net.cfg)
            if net.cfg != cfg or (net.P, net.M) != (nets[0].P, nets[0].M):
                raise ValueError('batched identifier: the identifier options differ between '
                                 'runs; a batch needs one identifier configuration')
        self.cfg = cfg
        self.act = nets[0].act
        self.S, self.L, self.M = len(nets), nets[0].P, nets[0].M
        S, L, n = self.S, self.L, nets[0]._output.n
        self.n = n
        self.weight_limit = float(weight_limit)
        self.covariance_trace_limit = float(covariance_trace_limit)
        est = [net._output.est for net in nets]
        self.W = np.stack([e.W for e in est])                     # (S, L, n)
        self.P = np.stack([e.P for e in est])                     # (S, L, n, n)
        self.Q = np.stack([e.Q for e in est])                     # (S, L, n)
        self.gamma = np.stack([e.gamma for e in est])             # (S, L)
        self.k = np.zeros(S, dtype=int)
        self.P_seed = np.zeros((S, L, n, n))
        self.Q_seed = np.zeros((S, L, n))
        self.has_seed = np.zeros(S, dtype=bool)
        self.reset_count = np.zeros(S, dtype=int)
        self.x_prev = np.zeros((S, L, n))
        self.has_x_prev = np.zeros(S, dtype=bool)
        self.z_prev = np.zeros((S, L))
        self.e_prior_prev = np.zeros((S, L))
        self.signal_prev = np.zeros((S, L))
        self.avg_s_prev = np.zeros((S, L))
        self.avg_u_prev = np.zeros((S, L))
        self.y = np.zeros((S, L))
        self.yhat = np.zeros((S, L))
        self.yhat_next = np.zeros((S, L))
        self.prediction_error = np.zeros((S, L))
        self.recoveries = np.zeros(S, dtype=int)
        self.samples = 0
        self._x_o = None
        self._pool = []                  # buffers of P's shape (see _buffers)
        self._averaged = cfg.vff_signal == 'averaged' and cfg.forgetting == 'variable'

    # -- one sample ------------------------------------------------------------
    def step(self, y, u_previous=None, y_des=None):
        """Sample k for every run: ``yhat(k)`` from ``u(k-1)`` (None at k = 0), then the
        guarded update on ``y(k)``; arrays (S, P) / (S, M).  ``y_des``: the desired
        output of eq. 7.6 (default y).  Returns ``yhat(k)`` (S, P) or None."""
        old = {name: getattr(self, name) for name in STATE}
        yhat = None
        if u_previous is not None:
            yhat = self._predict(np.asarray(u_previous, dtype=float))
        self._update(np.asarray(y, dtype=float), y_des)
        self.samples += 1
        bad = self._diverged()
        if bad.any():
            self.recoveries += bad
            for name in STATE:
                new = getattr(self, name)
                if new is old[name]:
                    continue
                new = new.copy()
                new[bad] = old[name][bad]
                setattr(self, name, new)
        return yhat

    def _predict(self, u):
        """Form ``x_o(k) = [y(k); u(k); E_o(k)]``; ``yhat(k+1) = g(W x_o(k))``."""
        self._u = u
        self._x_o = np.concatenate([self.y, u, self.prediction_error], axis=1)   # (S, n)
        # as NeuronLayer.output: g(W @ x) per run
        self.yhat_next = self.act.g(np.matmul(self.W, self._x_o[:, :, None])[:, :, 0])
        return self.yhat_next.copy()

    def _update(self, y, y_des):
        avg = None
        if self._averaged:
            u = self._u if self._x_o is not None else np.zeros((self.S, self.M))
            # eq. 7.6: s = y_act + y_nn + y_des (y_nn: the last prediction yhat)
            avg = (y + self.yhat + (y if y_des is None else y_des), u)
        if self._x_o is None:
            # the first sample only fills the state: the forgetting rule is primed
            self.signal_prev = y
            if avg is not None:
                self.avg_s_prev, self.avg_u_prev = avg
            self.y = y
            self.prediction_error = np.zeros_like(y)
            return
        self.yhat = self.yhat_next
        self._train(self._x_o, self.act.ginv(y, count=False), y, avg)
        # E_o(k) = y(k) - yhat(k)   (a priori prediction error)
        self.prediction_error = y - self.yhat
        self.y = y
        self._x_o = None

    def _train(self, x, z, signal, avg):
        """One SRLS/MRLS update of every run's neurons (LayerEstimator.update)."""
        cfg = self.cfg
        S, L, n = self.S, self.L, self.n
        X = x[:, None, :]                                   # (S, 1, n): shared by the neurons
        self.k = self.k + 1
        k, r = self.k, cfg.reset_period
        gamma = self.gamma                                  # gamma(k-1)
        P_prev = self.P
        if r > 0:
            # periodic resetting (5.4.7): at k = 2r, 3r, ... start from P_seed = P(r)
            reset = self.has_seed & (k % r == 0)
            if reset.any():
                P_prev = np.where(reset[:, None, None, None], self.P_seed, self.P)
                self.reset_count = self.reset_count + reset
                if cfg.mrls_q_reset == 'seed':
                    self.Q = np.where(reset[:, None, None], self.Q_seed, self.Q)
                elif cfg.mrls_q_reset == 'zero':
                    self.Q = np.where(reset[:, None, None], 0.0, self.Q)
        e_prev = None
        if cfg.estimator == 'mrls':
            if cfg.mrls_error == 'posterior':
                # eq. 5.19: e_prev = z(k-1) - x(k-2)^T w(k-1)
                e_prev = self.z_prev - np.einsum('sli,sli->sl', self.x_prev, self.W)
            else:
                # eq. 5.26: the previous a priori error
                e_prev = self.e_prior_prev
            e_prev = np.where(self.has_x_prev[:, None], e_prev, 0.0)
        # eq. 5.5: P(k) = [P - P x x^T P / (gamma + x^T P x)] / gamma
        Px = np.matmul(P_prev, X[:, :, :, None])[:, :, :, 0]               # (S, L, n)
        denom = gamma + np.einsum('sli,sli->sl', X, Px)
        # the single estimator's expression, operation by operation, into two buffers
        # that no state refers to (a fresh 4-d temporary per operation costs more than
        # the arithmetic): t = (P - Px Px^T / denom) / gamma; P(k) = 0.5 (t + t^T)
        t, P_new = self._buffers()
        np.einsum('sli,slj->slij', Px, Px, out=t)             # Px_i Px_j: the same products
        np.divide(t, denom[:, :, None, None], out=t)
        np.subtract(P_prev, t, out=t)
        np.divide(t, gamma[:, :, None, None], out=t)
        np.add(t, np.swapaxes(t, 2, 3), out=P_new)
        np.multiply(0.5, P_new, out=P_new)
        P_new = self._bound_trace(P_new)
        # eq. 5.4: e(k) = z(k) - x^T w(k-1);  w(k) = w(k-1) + P(k) x e(k)
        e = z - np.einsum('sli,sli->sl', X, self.W)
        step = X * e[:, :, None]
        if e_prev is not None:
            # eq. 5.26: + P(k) gamma(k-1) Q(k-1) e_prev;  eq. 5.27: Q(k) = gamma Q(k-1) + x
            step = step + cfg.mrls_scale * (gamma[:, :, None] * self.Q) * e_prev[:, :, None]
            self.Q = gamma[:, :, None] * self.Q + X
        self.W = self.W + np.matmul(P_new, step[:, :, :, None])[:, :, :, 0]
        self.P = P_new
        if r > 0:
            seed = k == r                                   # P_seed = P(r), taken once
            if seed.any():
                self.P_seed = np.where(seed[:, None, None, None], P_new, self.P_seed)
                self.Q_seed = np.where(seed[:, None, None], self.Q, self.Q_seed)
                self.has_seed = self.has_seed | seed
        self.gamma = self._next_forgetting(signal, avg)
        self.x_prev = np.broadcast_to(X, (S, L, n)).copy()
        self.has_x_prev = np.ones(S, dtype=bool)
        self.z_prev = z
        self.e_prior_prev = e

    def _buffers(self):
        """Two arrays of P's shape that no state (P, P_seed) refers to."""
        taken = {id(self.P), id(self.P_seed)}
        free = [b for b in self._pool if id(b) not in taken]
        while len(free) < 2:
            free.append(np.empty_like(self.P))
            self._pool.append(free[-1])
        return free[0], free[1]

    def _bound_trace(self, P):
        """Extension (off in the thesis presets): rescale P_j into [trace_min, trace_max]."""
        lo, hi = self.cfg.trace_min, self.cfg.trace_max
        if lo is None and hi is None:
            return P
        tr = np.trace(P, axis1=2, axis2=3)
        scale = np.ones(tr.shape)
        if hi is not None:
            scale = np.where(tr > hi, hi / tr, scale)
        if lo is not None:
            scale = np.where((tr < lo) & (tr > 0), lo / np.where(tr > 0, tr, 1.0), scale)
        return P * scale[:, :, None, None]

    def _next_forgetting(self, signal, avg):
        """gamma(k) of every run (LayerEstimator._next_forgetting; the prior values are
        always set here: the first sample primed them)."""
        cfg = self.cfg
        if cfg.forgetting == 'constant':
            return np.full(self.gamma.shape, cfg.cff)       # EW-CFF
        if avg is not None:
            s, u = avg
            # eq. 7.6: x = (s(k) u(k-1) + eps) / (s(k-1) u(k) + eps)
            x = averaged_variable(s, self.avg_s_prev, u, self.avg_u_prev, cfg.vff_eps)
            self.avg_s_prev, self.avg_u_prev = s, u
        else:
            # figs. 35-40: x = ratio of y(k) and y(k-1)
            x = cauchy_variable(signal, self.signal_prev, cfg.vff_rule)
            self.signal_prev = signal
        # eq. 5.31: gamma = max(gamma_min, c / (c + x^2))
        return cauchy_forgetting(x, cfg.vff_c, cfg.vff_gamma_min)

    def _diverged(self):
        """Per run: any weight or trace(P_j) non-finite or beyond its limit (divergence.py)."""
        W, tr = self.W, np.trace(self.P, axis1=2, axis2=3)
        finite = np.isfinite(W).all(axis=(1, 2)) & np.isfinite(tr).all(axis=1)
        with np.errstate(invalid='ignore'):
            beyond = (np.abs(W).max(axis=(1, 2)) > self.weight_limit) | \
                (tr.max(axis=1) > self.covariance_trace_limit)
        return ~finite | beyond

    # -- what /sernn/weights carries ------------------------------------------------
    def snapshot(self):
        """Per run the snapshot's ``A`` (S, P, P), ``B`` (S, M, P), ``C`` (S, P, P) (contiguous,
        as the single snapshot's copies), ``E_o`` (S, P), ``forgetting`` (S, P) and
        ``covariance_trace`` (S, P)."""
        P, M = self.L, self.M
        Wt = np.swapaxes(self.W, 1, 2)
        return {'A': np.ascontiguousarray(Wt[:, :P]),
                'B': np.ascontiguousarray(Wt[:, P:P + M]),
                'C': np.ascontiguousarray(Wt[:, P + M:]),
                'E_o': self.prediction_error.copy(), 'forgetting': self.gamma.copy(),
                'covariance_trace': np.trace(self.P, axis1=2, axis2=3)}
