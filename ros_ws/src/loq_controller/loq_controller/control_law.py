"""The LOQ (linearly-observed quadratic) control law, thesis section 7.3.

Plain numpy, no ROS.  The identifier is the single-layer SERNN of eq. 7.2 on
the measured joint velocities ``ydot`` (P outputs) with the applied torques
``U`` (M inputs)::

    ginv(ydot(k+1)) ~= A^T ydot(k) + B^T U(k) + C^T E_o(k)          (7.3)

which is exactly the linear part of the identifier's one-step prediction
``yhat(k+1) = g(A^T y(k) + B^T u(k) + C^T E_o(k))`` with regressor
``x_o(k) = [y(k); u(k); E_o(k)]`` (docs/method.md section 4): the model is
linear in the *linearly observed* velocity ``v = ginv(ydot)``, so the target
it must match is ``v_d(k+1) = ginv(ydot_d(k+1))``.  ``y(k)`` in that
regressor is the plant's measured velocity (supervision feedback), so the law
uses the measured ``ydot(k)`` in the ``A^T`` term.

Cost (7.1), with ``v = ginv(velocity)`` and ``p = ginv(position)`` (the thesis;
by default ginv linearised at 0, :func:`position_slope`)::

    J(U) = || (v(k+1) - v_d(k+1)) + rho (p(k+1) - p_d(k+1)) ||_Q^2 + || U ||_R^2

Minimiser (docs/method.md section 5; the printed eq. 7.4 has ``B^T`` where
``C^T`` belongs and drops ``ginv`` on ``v_d``)::

    U*(k) = (R + B Q B^T)^-1 B Q [ v_d(k+1) - A^T ydot(k) - C^T E_o(k)
                                   - rho (p(k+1) - p_d(k+1)) ]
"""

import numpy as np

# g and ginv are the identifier's: sernn_ident.activation.Activation
# (the weights are only meaningful with the a, b they were trained with).

#: Values of ``position_observation``: how the law observes a position p (eq. 7.1).
POSITION_OBSERVATIONS = ('linearised', 'ginv', 'linear')


def position_slope(activation, position_observation):
    """The factor of p = factor * position for the observations that are linear in it.

    ``linearised``: ginv'(0) = 2 / (a b), the weight eq. 7.1's ``p = ginv(position)``
    gives a small angle (relative to the velocity's ``ginv``), for any angle; ginv
    itself weighs an error at angle y by ``ginv'(y)``, growing without bound towards
    ``|y| = b`` (so with where the joint's zero lies). ``linear``: 1.
    """
    if position_observation == 'linearised':
        # d ginv / dy at 0 = 1 / g'(0) = 2 / (a b)
        return 2.0 / (activation.a * activation.b)
    if position_observation == 'linear':
        return 1.0
    raise ValueError(f"position_observation={position_observation!r} is not linear in the "
                     "position; expected 'linearised' or 'linear'")


def loq_target(A, C, E_o, ydot, v_d_next, p_next, p_d_next, rho, free=None):
    """The bracket r of the LOQ law: what ``B^T U`` should equal in v-space.

    Parameters
    ----------
    A : numpy.ndarray, shape (P, P)
    C : numpy.ndarray, shape (P, P)
    E_o : numpy.ndarray, shape (P,)
        A priori prediction error E_o(k) of the identifier [rad/s].
    ydot : numpy.ndarray, shape (P,)
        Measured joint velocity ydot(k) [rad/s].
    v_d_next : numpy.ndarray, shape (P,)
        ginv of the desired velocity at k+1.
    p_next, p_d_next : numpy.ndarray, shape (P,)
        ginv (or the linear reading) of predicted and desired position at k+1.
    rho : numpy.ndarray, shape (P,) or (P, P)
        Position weight (diagonal).
    free : numpy.ndarray, shape (P,), optional
        ``B_d^T d(k)``: the net input of the identifier's tapped delays
        (past inputs and outputs, known at k; :mod:`sernn_ident.scaling`),
        subtracted as well; None: order 1 (eq. 7.2).

    Returns
    -------
    numpy.ndarray, shape (P,)
    """
    rho = np.diag(rho) if np.ndim(rho) == 1 else np.asarray(rho)
    # r = v_d(k+1) - A^T ydot(k) - C^T E_o(k) - rho (p(k+1) - p_d(k+1))
    r = v_d_next - A.T @ ydot - C.T @ E_o - rho @ (p_next - p_d_next)
    if free is not None:
        # tapped delays: ginv(ydot(k+1)) = A^T ydot + B_u^T U + B_d^T d + C^T E_o
        r = r - free
    return r


def loq_control(B, Q, R, target):
    """Minimiser of J over U: ``U* = (R + B Q B^T)^-1 B Q r`` (eq. 7.4 corrected).

    Parameters
    ----------
    B : numpy.ndarray, shape (M, P)
        Input weights of the identifier (output neuron j is column j).
    Q : numpy.ndarray, shape (P, P)
        Tracking weight, symmetric positive definite.
    R : numpy.ndarray, shape (M, M)
        Effort weight, symmetric positive semi-definite.
    target : numpy.ndarray, shape (P,)
        The bracket r of :func:`loq_target`.

    Returns
    -------
    U : numpy.ndarray, shape (M,)
        Optimal torque [N m].  Least-squares solution where ``R + B Q B^T``
        is singular.
    """
    # H = R + B Q B^T ;  U* = H^-1 B Q r
    H = R + B @ Q @ B.T
    rhs = B @ Q @ target
    try:
        return np.linalg.solve(H, rhs)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(H, rhs, rcond=None)[0]


def loq_cost(U, A, B, C, E_o, ydot, v_d_next, p_next, p_d_next, Q, R, rho):
    """The LOQ cost J of eq. 7.1 with the model prediction 7.3 substituted.

    Parameters are those of :func:`loq_target` and :func:`loq_control`;
    ``U`` has shape (M,).

    Returns
    -------
    float
    """
    rho = np.diag(rho) if np.ndim(rho) == 1 else np.asarray(rho)
    # v(k+1) = A^T ydot(k) + B^T U + C^T E_o(k)                    (7.3)
    v_next = A.T @ ydot + B.T @ U + C.T @ E_o
    # e = (v(k+1) - v_d(k+1)) + rho (p(k+1) - p_d(k+1))
    e = (v_next - v_d_next) + rho @ (p_next - p_d_next)
    # J = e^T Q e + U^T R U                                          (7.1)
    return float(e @ Q @ e + U @ R @ U)
