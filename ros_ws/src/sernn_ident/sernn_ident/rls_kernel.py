"""The SRLS/MRLS arithmetic of one layer update as compiled loops (``kernel: numba``).

:func:`rls_update` does what the numpy path of
:meth:`sernn_ident.estimator.LayerEstimator.update` does between the reset
schedule and the forgetting rule (eq. 5.4-5.5, 5.26-5.27, the symmetrisation
and the optional trace bounds), neuron by neuron in plain loops, compiled by
numba (``cache=True``: compiled once per machine, then loaded).  Sums run in
index order, so results can differ from numpy's (BLAS / SIMD order) in the
last bits: the tests bound the difference (``tests/test_rls_kernel.py``).
Importing this module needs numba; :func:`available` says whether it is there.
"""

import numpy as np

try:
    import numba
except ImportError:         # the numpy kernel needs nothing more
    numba = None


def available():
    """True when numba can be imported."""
    return numba is not None


def _rls_update(P_prev, X, z, W, gamma, Q, e_prev, mrls, mrls_scale, trace_lo, trace_hi):
    """One update of the ``L`` neurons; returns ``(P(k), e(k), w(k), Q(k))``.

    ``X`` (1, n) shared or (L, n) per neuron; ``e_prev`` (L,) the MRLS error
    (ignored unless ``mrls``); ``trace_lo``/``trace_hi`` < 0: bound off.
    """
    L, n = W.shape
    P_new = np.empty((L, n, n))
    e = np.empty(L)
    W_new = W.copy()
    Q_new = Q.copy()
    Px = np.empty(n)
    step = np.empty(n)
    for j in range(L):
        x = X[0] if X.shape[0] == 1 else X[j]
        g = gamma[j]
        # eq. 5.5: P(k) = [P - P x x^T P / (gamma + x^T P x)] / gamma
        for a in range(n):
            s = 0.0
            for b in range(n):
                s += P_prev[j, a, b] * x[b]
            Px[a] = s
        d = 0.0
        for a in range(n):
            d += x[a] * Px[a]
        d = g + d
        for a in range(n):
            for b in range(n):
                P_new[j, a, b] = (P_prev[j, a, b] - Px[a] * Px[b] / d) / g
        # symmetrise
        for a in range(n):
            for b in range(a, n):
                v = 0.5 * (P_new[j, a, b] + P_new[j, b, a])
                P_new[j, a, b] = v
                P_new[j, b, a] = v
        if trace_lo >= 0.0 or trace_hi >= 0.0:
            tr = 0.0
            for a in range(n):
                tr += P_new[j, a, a]
            scale = 1.0
            if trace_hi >= 0.0 and tr > trace_hi:
                scale = trace_hi / tr
            if trace_lo >= 0.0 and tr < trace_lo and tr > 0.0:
                scale = trace_lo / tr
            for a in range(n):
                for b in range(n):
                    P_new[j, a, b] = P_new[j, a, b] * scale
        # eq. 5.4: e(k) = z(k) - x^T w(k-1); w(k) = w(k-1) + P(k) x e(k)
        s = 0.0
        for a in range(n):
            s += x[a] * W[j, a]
        e[j] = z[j] - s
        for a in range(n):
            step[a] = x[a] * e[j]
        if mrls:
            for a in range(n):
                # eq. 5.26: + P(k) gamma(k-1) Q(k-1) e_prev; eq. 5.27: Q(k) = gamma Q + x
                step[a] = step[a] + mrls_scale * (g * Q[j, a]) * e_prev[j]
                Q_new[j, a] = g * Q[j, a] + x[a]
        for a in range(n):
            s = 0.0
            for b in range(n):
                s += P_new[j, a, b] * step[b]
            W_new[j, a] = W[j, a] + s
    return P_new, e, W_new, Q_new


rls_update = numba.njit(cache=True)(_rls_update) if numba is not None else None
