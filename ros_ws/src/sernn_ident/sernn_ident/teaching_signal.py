"""Explicit teaching signal of the hidden layer (thesis 5.5.2, eq. 5.46-5.50).

After the output layer is updated with ``y(k)``, the hidden output that would
have made the output layer exact solves

.. math:: Y_h^*(k-1) = \\arg\\min_{Y_h} \\| r(k) - B^T Y_h \\|_2^2 + \\delta \\| Y_h \\|_2^2

with ``r(k) = ginv(y(k)) - (all output-layer terms except B^T Y_h)``.
``delta = 0`` is the Moore-Penrose pseudo-inverse of ``B^T``, which is the
unique solution for N = P and invertible B (eq. 5.47), the least-squares
solution for N < P (eq. 5.48) and the minimum-norm solution for N > P
(eq. 5.49). Early in training ``B`` is often ill-conditioned, so the solve is
done through the SVD of ``B^T`` with Tikhonov damping
``s / (s^2 + delta)`` (``delta = teaching_damping``; singular values below
``1e-12 s_max`` dropped when ``delta = 0``), and the result is clipped inside
``+-teaching_clip * b`` so that ``ginv`` of it stays finite.
"""

import numpy as np


def hidden_teaching_signal(B, r, damping=0.0, limit=None):
    """Solve ``min ||r - B^T Yh||^2 + damping ||Yh||^2`` (eq. 5.47-5.49), then clip.

    Parameters
    ----------
    B : numpy.ndarray, shape (N, P)
        Hidden-to-output weights (thesis ``B``: output neuron j's weights on
        the hidden outputs are column j).
    r : numpy.ndarray, shape (P,)
        Residual ``ginv(y(k))`` minus the other output-layer terms.
    damping : float
        Tikhonov damping ``delta >= 0``; 0 gives the pseudo-inverse.
    limit : float, optional
        Clip the result to ``[-limit, limit]``.

    Returns
    -------
    Yh : numpy.ndarray, shape (N,)
    clipped : int
        Number of entries clipped.
    """
    Bt = np.asarray(B, dtype=float).T                     # (P, N)
    r = np.asarray(r, dtype=float)
    # B^T = U diag(s) V^T ; Yh = V diag(s / (s^2 + delta)) U^T r
    U, s, Vt = np.linalg.svd(Bt, full_matrices=False)
    if damping > 0:
        f = s / (s * s + damping)
    else:
        cut = 1e-12 * (s[0] if s.size else 0.0)
        f = np.where(s > cut, 1.0 / np.where(s > cut, s, 1.0), 0.0)
    Yh = Vt.T @ (f * (U.T @ r))
    clipped = 0
    if limit is not None:
        out = ~(np.abs(Yh) <= limit)
        clipped = int(np.count_nonzero(out))
        if clipped:
            Yh = np.clip(np.nan_to_num(Yh, nan=0.0), -limit, limit)
    return Yh, clipped
