"""The batched arms' integration as compiled loops over the runs (``kernel='numba'``).

:func:`integrate` does what :meth:`puma_sim.batched.BatchedArms.step` does
with numpy between the saturation and the events: ``substeps`` RK4 (or
Euler, eq. 2.45-2.46) steps of ``a = D^-1 (tau - b qd - F sign(qd) - C - G)``
(eq. 2.43-2.44, the closed form of :func:`puma_sim.batched.forward_dynamics`,
the same formulas), run by run in plain loops compiled by numba
(``cache=True``).  The operations are the numpy path's per element, but the
compiler may order and fuse them differently, so results can differ from it
in the last bits: ``tests/test_batched_loop.py`` bounds the difference.
Importing this module needs numba; :func:`available` says whether it is there.
"""

import numpy as np

try:
    import numba
except ImportError:         # the numpy path needs nothing more
    numba = None

#: Order of the grouped constants in a row of :func:`constants_table`.
CONSTANTS = ('c0', 'alpha', 'beta', 'gamma', 'delta', 'eps', 'P', 'R', 'd33', 'd22', 'g3', 'g2')


def available():
    """True when numba can be imported."""
    return numba is not None


def constants_table(c):
    """The grouped constants (dict of (S,) arrays) as one array (S, 12), :data:`CONSTANTS`
    order."""
    return np.ascontiguousarray(np.stack([c[name] for name in CONSTANTS], axis=1))


def _accel(q2, q3, v1, v2, v3, t1, t2, t3, c, GR):
    """One arm's acceleration (eq. 2.44); ``c`` one row of :func:`constants_table`."""
    c0, alpha, beta, gam, delta, eps, P, R, d33, d22, g3, g2 = (
        c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9], c[10], c[11])
    c2, c3, s2, s3 = np.cos(q2), np.cos(q3), np.sin(q2), np.sin(q3)
    c23 = c2 * c3 - s2 * s3
    s23 = s2 * c3 + c2 * s3
    ab, de = alpha - beta, delta - eps
    # D(q), eq. 2.43
    d00 = c0 + alpha * c23 * c23 + beta * s23 * s23 + gam * c2 * c23 + delta * c2 * c2 \
        + eps * s2 * s2
    d02 = P * s23
    d01 = d02 + R * s2
    d11 = d22 + gam * c3
    d12 = d33 + 0.5 * gam * c3
    dd22 = d33
    # partials of D (see puma_sim.batched.forward_dynamics)
    s2p23 = 2.0 * s23 * c23
    e = -ab * s2p23 - gam * c2 * s23
    a = e - de * (2.0 * s2 * c2) - gam * (s2 * c23)
    p = P * c23
    b = p + R * c2
    f = -gam * s3
    h = 0.5 * f
    pv = p * (v2 + v3)
    w = b * v2 + p * v3
    C1 = (a * v2 + e * v3) * v1 + w * v2 + pv * v3
    C2 = w * v1 + f * v3 * v2 + h * v3 * v3 - (0.5 * a * v1 + b * v2 + p * v3) * v1
    C3 = pv * v1 + h * v3 * v2 - (0.5 * e * v1 + p * v2 + p * v3) * v1 \
        - (0.5 * f * v2 + h * v3) * v2
    G3 = -GR * g3 * c23
    G2 = G3 - GR * g2 * c2
    r0, r1, r2 = t1 - C1, t2 - C2 - G2, t3 - C3 - G3
    m00 = d11 * dd22 - d12 * d12
    m01 = d02 * d12 - d01 * dd22
    m02 = d01 * d12 - d02 * d11
    m11 = d00 * dd22 - d02 * d02
    m12 = d01 * d02 - d00 * d12
    m22 = d00 * d11 - d01 * d01
    inv_det = 1.0 / (d00 * m00 + d01 * m01 + d02 * m02)
    return ((m00 * r0 + m01 * r1 + m02 * r2) * inv_det,
            (m01 * r0 + m11 * r1 + m12 * r2) * inv_det,
            (m02 * r0 + m12 * r1 + m22 * r2) * inv_det)


def _sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0 * x)


def _integrate(q, qd, tau, b, F, consts, dt, substeps, rk4, GR):
    """``substeps`` steps of RK4 (``rk4``) or Euler for every run; arrays (3, S)."""
    S = q.shape[1]
    q_out, v_out = np.empty_like(q), np.empty_like(qd)
    x = np.empty(3)
    v = np.empty(3)
    kq = np.empty((4, 3))
    kv = np.empty((4, 3))
    xs = np.empty(3)
    vs = np.empty(3)
    for s in range(S):
        c = consts[s]
        for j in range(3):
            x[j], v[j] = q[j, s], qd[j, s]
        for _ in range(substeps):
            n_stages = 4 if rk4 else 1
            for i in range(n_stages):
                if i == 0:
                    for j in range(3):
                        xs[j], vs[j] = x[j], v[j]
                else:
                    h = dt if i == 3 else 0.5 * dt
                    for j in range(3):
                        xs[j] = x[j] + h * kq[i - 1, j]
                        vs[j] = v[j] + h * kv[i - 1, j]
                # tau - b qd - F sign(qd) at the stage's velocity
                t1 = tau[0, s] - b[0, s] * vs[0] - F[0, s] * _sign(vs[0])
                t2 = tau[1, s] - b[1, s] * vs[1] - F[1, s] * _sign(vs[1])
                t3 = tau[2, s] - b[2, s] * vs[2] - F[2, s] * _sign(vs[2])
                a1, a2, a3 = _accel(xs[1], xs[2], vs[0], vs[1], vs[2], t1, t2, t3, c, GR)
                kv[i, 0], kv[i, 1], kv[i, 2] = a1, a2, a3
                for j in range(3):
                    kq[i, j] = vs[j]
            if rk4:
                for j in range(3):
                    x[j] = x[j] + dt / 6.0 * (kq[0, j] + 2.0 * kq[1, j] + 2.0 * kq[2, j]
                                              + kq[3, j])
                    v[j] = v[j] + dt / 6.0 * (kv[0, j] + 2.0 * kv[1, j] + 2.0 * kv[2, j]
                                              + kv[3, j])
            else:
                for j in range(3):
                    # eq. 2.46, 2.45
                    x[j] = x[j] + v[j] * dt + 0.5 * kv[0, j] * dt * dt
                    v[j] = v[j] + kv[0, j] * dt
        for j in range(3):
            q_out[j, s], v_out[j, s] = x[j], v[j]
    return q_out, v_out


if numba is not None:
    _accel = numba.njit(cache=True)(_accel)
    _sign = numba.njit(cache=True)(_sign)
    integrate = numba.njit(cache=True)(_integrate)
else:
    integrate = None
