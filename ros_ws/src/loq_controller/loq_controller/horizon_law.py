"""The LOQ law over a horizon of several samples (issues 10, 17).  Beyond the thesis.

Plain numpy.  The thesis's law (7.4) minimises the cost (7.1) of one sample,
``J = ||s(k+1)||_Q^2 + ||U(k)||_R^2`` with the sliding error
``s = (v - v_d) + rho (p - p_d)`` in the linearly observed units
(``v = ginv(ydot)``, ``p = ginv(Y)`` or ``Y``): a dead-beat law that puts the
whole correction into the next torque.  Over ``N`` samples (``horizon``) the
cost is ::

    J_N = sum_{i=1..N} ||s(k+i)||_Q^2 + ||U_i||_R^2 + ||U_i - U_{i-1}||_S^2,
          U_{-1} = U(k-1) (the command sent last), S = diag(s_j (B Q B^T)_jj)

over the plan ``U_0 .. U_{N-1}``; ``U_0`` is sent (receding horizon).  The
identifier's one-step model (7.3) is iterated with ``g`` linearised at the
present velocity, ``D = g'(ginv(ydot(k)))``, and the mean ``E_o = 0`` after
the first sample::

    v(k+1)   = A^T ydot(k) + B^T U_0 + C^T E_o(k)                   (7.3)
    ydot(k+i) ~= ydot(k) + D (v(k+i) - ginv(ydot(k)))
    v(k+i+1) = A^T ydot(k+i) + B^T U_i                               (7.3, E_o = 0)
    Y(k+1)   from (7.5);  Y(k+i+1) = Y(k+i) + Ts ydot(k+i)

(``p = ginv(Y)`` linearised at ``Y(k+1)`` likewise).  Every term is affine in
the plan, so ``J_N`` is a linear least-squares problem of ``N M`` unknowns.
``N = 1`` is the one-sample law, with the torque-change weight of
:mod:`loq_controller.smooth_law` if ``S != 0``.  With ``S = 0`` (and ``R``
small) every ``s(k+i)`` can be zeroed and ``U_0`` is the dead-beat torque
again: the horizon matters through ``S``, which it lets the law spread over
the samples ahead instead of only low-passing the dead-beat torque.
"""

import numpy as np

from .control_law import position_slope

__all__ = ['horizon_control']


def horizon_control(A, B, free, x0, Y1, v_d, p_d, rho, Q, R, S, u_prev, Ts, activation,
                    position_observation='ginv', first=None):
    """``U_0`` of the plan that minimises ``J_N`` (module docstring).

    Parameters
    ----------
    A : numpy.ndarray, shape (P, P)
    B : numpy.ndarray, shape (M, P)
        Input weights acting on the torque in the user's units.
    free : numpy.ndarray, shape (P,)
        The part of the net input that does not depend on the state or the
        torque (tapped delays, the input scaling's offset), held over the horizon.
    x0 : numpy.ndarray, shape (P,)
        ydot(k) in the identifier's units (measured, estimated or predicted).
    Y1 : numpy.ndarray, shape (P,)
        Y(k+1) of (7.5), identifier units.
    v_d : numpy.ndarray, shape (N, P)
        ginv(ydot_d(k+i)), i = 1..N.
    p_d : numpy.ndarray, shape (N, P)
        Desired positions Y_d(k+i), observed as ``position_observation``.
    rho : numpy.ndarray, shape (P, P)
    Q, R, S : numpy.ndarray, shape (P, P), (M, M), (M, M)
        Diagonal weights.
    u_prev : numpy.ndarray, shape (M,)
        U(k-1), user units.
    Ts : float
    activation : sernn_ident.activation.Activation
    position_observation : str
        ``ginv`` (p = ginv(Y), eq. 7.1), ``linearised`` or ``linear``
        (:func:`~loq_controller.control_law.position_slope`).
    first : numpy.ndarray, shape (P,), optional
        ``C^T E_o(k)``, added to the first sample's net input only.

    Returns
    -------
    numpy.ndarray, shape (M,)
    """
    N, P = v_d.shape
    M = B.shape[0]
    n = N * M
    act = activation
    v0 = act.ginv(x0, count=False)
    D = act.g_prime(v0)
    c_first = free if first is None else free + first
    # affine forms: value = const + mat @ plan,  plan = [U_0; ...; U_{N-1}]
    v_c = A.T @ x0 + c_first
    v_m = np.zeros((P, n))
    v_m[:, 0:M] = B.T
    y_c, y_m = np.array(Y1, dtype=float), np.zeros((P, n))
    if position_observation == 'ginv':
        p1 = act.ginv(Y1, count=False)
        dp = 1.0 / act.g_prime(p1)                 # d ginv / dY at Y(k+1)
    else:
        slope = position_slope(act, position_observation)
    rows_c, rows_m = [], []
    for i in range(N):
        if position_observation == 'ginv':
            p_c, p_m = p1 + dp * (y_c - Y1), dp[:, None] * y_m
        else:
            p_c, p_m = slope * y_c, slope * y_m
        # s(k+i+1) = (v - v_d) + rho (p - p_d)
        rows_c.append(v_c - v_d[i] + rho @ (p_c - p_d[i]))
        rows_m.append(v_m + rho @ p_m)
        if i == N - 1:
            break
        # ydot(k+i+1) ~= x0 + D (v(k+i+1) - v0);  Y(k+i+2) = Y(k+i+1) + Ts ydot(k+i+1)
        x_c, x_m = x0 + D * (v_c - v0), D[:, None] * v_m
        y_c, y_m = y_c + Ts * x_c, y_m + Ts * x_m
        # v(k+i+2) = A^T ydot(k+i+1) + B^T U_{i+1} + free
        v_c, v_m = A.T @ x_c + free, A.T @ x_m
        v_m[:, (i + 1) * M:(i + 2) * M] += B.T
    F = np.vstack(rows_m)                           # (N P, N M)
    f = np.concatenate(rows_c)
    q = np.tile(np.diag(Q), N)
    # U_i - U_{i-1} = Delta @ plan - [u_prev; 0 ...]
    Delta = np.eye(n) - np.eye(n, k=-M)
    d0 = np.zeros(n)
    d0[:M] = u_prev
    s_w = np.tile(np.diag(S), N)
    r_w = np.tile(np.diag(R), N)
    # normal equations of sum q (F x + f)^2 + r x^2 + s (Delta x - d0)^2
    H = F.T @ (q[:, None] * F) + np.diag(r_w) + Delta.T @ (s_w[:, None] * Delta)
    rhs = -F.T @ (q * f) + Delta.T @ (s_w * d0)
    try:
        plan = np.linalg.solve(H, rhs)
    except np.linalg.LinAlgError:
        plan = np.linalg.lstsq(H, rhs, rcond=None)[0]
    return plan[:M]
