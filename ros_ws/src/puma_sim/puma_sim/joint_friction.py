"""Joint damping and Coulomb friction over one integration step, implicitly.

``friction_integration: implicit`` (the default) splits each integration step
of length h: the rigid-body dynamics with the applied torque are integrated
as before (RK4 or Euler, :mod:`.integrators`), then the joints' dissipative
torques ``-B qd - F sign(qd)`` act as a backward-Euler velocity update in
which Coulomb friction is set-valued (a sticking joint's friction torque is
anywhere in ``[-F, F]``), as physics engines treat joint damping and dry
friction (MuJoCo's implicit damping and friction loss)::

    M(q) (v+ - v) = -h B v+ - p,    p_j = h F_j sign(v+_j)  where v+_j != 0,
                                   |p_j| <= h F_j          where v+_j  = 0.

It is stable for any B, F >= 0 and never adds energy. The explicit form
(``friction_integration: explicit``, the friction inside the integrator's
acceleration) is unstable once ``h`` times the largest eigenvalue of
``M^-1 B`` exceeds RK4's 2.8: the example-robot-data xArm7 (damping 2-10 N m
s/rad on a 1e-4 kg m^2 wrist) needs about 36 at Ts / 4, the Unitree Z1 3.3.

The friction impulse p is the minimiser of ``(b - p)^T A^-1 (b - p) / 2``
over the box ``|p| <= h F`` (``A = M + h B``, ``b = M v``; its optimality
conditions are the two lines above), a bounded least-squares problem in
``L^-1 p`` with ``A = L L^T``, solved by scipy's BVLS.
"""

import numpy as np
from scipy.linalg import cho_factor, cho_solve, solve_triangular
from scipy.optimize import lsq_linear

__all__ = ['FRICTION_INTEGRATIONS', 'dissipate']

#: Values of ``friction_integration``.
FRICTION_INTEGRATIONS = ('implicit', 'explicit')


def dissipate(M, v, h, damping, coulomb):
    """The velocity after damping and Coulomb friction act over ``h`` (module docstring).

    Parameters
    ----------
    M : numpy.ndarray, shape (n, n)
        Joint-space inertia at the step's end [kg m^2].
    v : numpy.ndarray, shape (n,)
        Velocity before [rad/s].
    h : float
        Step [s].
    damping, coulomb : numpy.ndarray, shape (n,)
        B [N m s/rad] and F [N m], >= 0.

    Returns
    -------
    numpy.ndarray, shape (n,)
        v+ [rad/s].
    """
    A = M + h * np.diag(damping)
    b = M @ v
    bound = h * np.asarray(coulomb, dtype=float)
    if not bound.any():
        return cho_solve(cho_factor(A, lower=True), b)
    solved = _active_set(A, b, bound, v)
    return solved if solved is not None else _bounded_least_squares(A, b, bound)


def _active_set(A, b, bound, v, iterations=20):
    """The exact impulse by guessing which joints stick (from v) and correcting the guess.

    Each pass solves the linear system of one guess (sticking joints: v+ = 0, the others:
    p = bound sign); a sticking joint whose impulse leaves its box slips in that
    direction, a slipping joint whose velocity reverses sticks. Returns v+, or None if
    the guesses cycle (then the caller solves the bounded least squares).
    """
    rubbing = bound > 0
    stuck = rubbing & (v == 0)
    sign = np.sign(v)
    for _ in range(iterations):
        free = ~stuck
        p = np.where(rubbing & free, bound * sign, 0.0)
        v_next = np.zeros_like(b)
        if free.any():
            v_next[free] = np.linalg.solve(A[np.ix_(free, free)], (b - p)[free])
        p[stuck] = b[stuck] - A[np.ix_(stuck, free)] @ v_next[free]
        slips = stuck & (np.abs(p) > bound)
        reverses = rubbing & free & (np.sign(v_next) != sign)
        if not slips.any() and not reverses.any():
            return v_next
        sign = np.where(slips, np.sign(p), sign)
        stuck = (stuck & ~slips) | reverses
    return None


def _bounded_least_squares(A, b, bound):
    """The impulse as BVLS over ``|p| <= bound`` in ``L^-1 p`` (module docstring)."""
    factor = cho_factor(A, lower=True)
    rubbing = bound > 0
    G = solve_triangular(np.tril(factor[0]), np.eye(len(b)), lower=True)      # L^-1
    p = np.zeros_like(b)                                     # 0 where there is no friction
    p[rubbing] = lsq_linear(G[:, rubbing], G @ b, bounds=(-bound[rubbing], bound[rubbing]),
                            method='bvls', tol=1e-14).x
    v_next = cho_solve(factor, b - p)
    # a joint whose impulse is inside its box sticks: its velocity is 0 up to round-off
    v_next[rubbing & (np.abs(p) < bound * (1.0 - 1e-9))] = 0.0
    return v_next
