"""Closed-form Lagrange-Euler dynamics of the 3-joint arm (thesis Appendix A).

An implementation independent of Pinocchio, used as the oracle for
:func:`puma_sim.arm_model.build_arm_model`:

.. math::

    \\tau = D(q)\\,\\ddot q + C(q, \\dot q) + G(q)      \\qquad (2.43)

* :func:`inertia` is the listing's ``d3x3`` (with the OCR damage of the
  printed D22 repaired: ``a3^2*m3`` and ``2*M2x*a2 + a2^2*m2``, see docs/arm_model.md).
* :func:`coriolis` is *not* the printed ``c3x1``: it is the Christoffel form
  of :func:`inertia`, from the analytic partials :func:`inertia_partials`,
  ``C_i = sum_jk 1/2 (dD_ij/dq_k + dD_ik/dq_j - dD_jk/dq_i) v_j v_k``.
* :func:`printed_coriolis` transcribes the printed ``c3x1`` term by term, so
  that tests can say which printed terms disagree with the Christoffel form.
* :func:`gravity` is the listing's ``g3x1``, the gradient of :func:`potential`.

The payload (kg) is added to ``m3`` only, after ``M3x`` and the ``J``'s were
computed from the unloaded ``m3`` (as the MATLAB does): a point mass at the
origin of link frame 3.

All functions take ``q`` and ``v`` of shape (3,) [rad, rad/s].
"""

import numpy as np

from .arm_parameters import APPENDIX_A


def _constants(params, payload):
    """Grouped constants of D(q); names follow the derivation in the docstrings."""
    p = params
    m3 = p.m3 + payload                       # MATLAB: m3 = m3 + payload (after J, M3x)
    J1xx, _, J1zz = p.pseudo_inertia(1)
    J2xx, J2yy, J2zz = p.pseudo_inertia(2)
    J3xx, J3yy, J3zz = p.pseudo_inertia(3)
    M2x, M3x = p.M2x, p.M3x
    c = {}
    # D11 = c0 + alpha cos^2 p23 + beta sin^2 p23 + gamma cos q2 cos p23
    #           + delta cos^2 q2 + eps sin^2 q2
    c['c0'] = (J3zz + p.d3 ** 2 * m3 + 2 * p.d2 * p.d3 * m3 + p.d2 ** 2 * m3 + J2zz
               + p.d2 ** 2 * p.m2 + J1xx + J1zz)
    c['alpha'] = J3xx + 2 * M3x * p.a3 + p.a3 ** 2 * m3
    c['beta'] = J3yy
    c['gamma'] = 2 * p.a2 * (M3x + p.a3 * m3)
    c['delta'] = J2xx + 2 * M2x * p.a2 + p.a2 ** 2 * p.m2 + p.a2 ** 2 * m3
    c['eps'] = J2yy
    # D12 = P sin p23 + R sin q2,  D13 = P sin p23
    c['P'] = (M3x + p.a3 * m3) * (p.d2 + p.d3)
    c['R'] = p.a2 * m3 * (p.d2 + p.d3) + (M2x + p.a2 * p.m2) * p.d2
    # D22 = d22 + gamma cos q3, D23 = d33 + gamma/2 cos q3, D33 = d33
    c['d33'] = J3xx + J3yy + 2 * M3x * p.a3 + p.a3 ** 2 * m3
    c['d22'] = c['d33'] + p.a2 ** 2 * m3 + J2xx + J2yy + 2 * M2x * p.a2 + p.a2 ** 2 * p.m2
    # G2 = -GR (g3 cos p23 + g2 cos q2), G3 = -GR g3 cos p23
    c['g3'] = p.a3 * m3 + M3x
    c['g2'] = p.a2 * (p.m2 + m3) + M2x
    c['GR'] = p.gravity
    c['m3'] = m3
    return c


def inertia(q, payload=0.0, params=APPENDIX_A):
    """Inertia matrix D(q) of the listing (``d3x3``).

    Parameters
    ----------
    q : array_like, shape (3,)
        Joint positions [rad].
    payload : float
        Payload mass [kg] added to m3.
    params : AppendixAParameters

    Returns
    -------
    D : numpy.ndarray, shape (3, 3)
        Symmetric inertia matrix [kg m^2].
    """
    p, m3 = params, params.m3 + payload
    J1xx, _, J1zz = p.pseudo_inertia(1)
    J2xx, J2yy, J2zz = p.pseudo_inertia(2)
    J3xx, J3yy, J3zz = p.pseudo_inertia(3)
    M2x, M3x = p.M2x, p.M3x
    a2, a3, d2, d3, m2 = p.a2, p.a3, p.d2, p.d3, p.m2
    q2, q3 = q[1], q[2]
    p23 = q2 + q3
    c2, s2, c3 = np.cos(q2), np.sin(q2), np.cos(q3)
    c23, s23 = np.cos(p23), np.sin(p23)
    D = np.empty((3, 3))
    # term order of the listing's d3x3(1,1)
    D[0, 0] = (J3xx * c23 ** 2 + J3yy * s23 ** 2 + J3zz + d3 ** 2 * m3 + 2 * M3x * a2 * c2 * c23
               + a2 ** 2 * m3 * c2 ** 2 + 2 * d2 * d3 * m3 + d2 ** 2 * m3 + 2 * M3x * a3 * c23 ** 2
               + 2 * a2 * a3 * m3 * c2 * c23 + a3 ** 2 * m3 * c23 ** 2 + J2xx * c2 ** 2
               + J2yy * s2 ** 2 + J2zz + 2 * M2x * a2 * c2 ** 2 + a2 ** 2 * m2 * c2 ** 2
               + d2 ** 2 * m2 + J1xx + J1zz)
    D[0, 1] = (M3x * d3 * s23 + a2 * d3 * m3 * s2 + a3 * d3 * m3 * s23 + M3x * d2 * s23
               + a2 * d2 * m3 * s2 + a3 * d2 * m3 * s23 + M2x * d2 * s2 + a2 * d2 * m2 * s2)
    # printed "(a3)^2+m3 ... 2+M2x+a2+(a2)^2+m2" read as a3^2*m3, 2*M2x*a2 + a2^2*m2
    D[1, 1] = (J3xx + J3yy + 2 * M3x * a2 * c3 + a2 ** 2 * m3 + 2 * M3x * a3
               + 2 * a2 * a3 * m3 * c3 + a3 ** 2 * m3 + J2xx + J2yy + 2 * M2x * a2 + a2 ** 2 * m2)
    D[0, 2] = M3x * d3 * s23 + a3 * d3 * m3 * s23 + M3x * d2 * s23 + a3 * d2 * m3 * s23
    D[1, 2] = J3xx + J3yy + M3x * a2 * c3 + a2 * a3 * m3 * c3 + 2 * M3x * a3 + a3 ** 2 * m3
    D[2, 2] = J3xx + J3yy + 2 * M3x * a3 + a3 ** 2 * m3
    D[1, 0], D[2, 0], D[2, 1] = D[0, 1], D[0, 2], D[1, 2]
    return D


def inertia_partials(q, payload=0.0, params=APPENDIX_A):
    """Analytic partial derivatives of D(q).

    Returns
    -------
    dD : numpy.ndarray, shape (3, 3, 3)
        ``dD[i, j, k] = dD_ij / dq_k`` [kg m^2 / rad].  D does not depend on q1.
    """
    c = _constants(params, payload)
    q2, q3 = q[1], q[2]
    p23 = q2 + q3
    c2, s3 = np.cos(q2), np.sin(q3)
    c23, s23 = np.cos(p23), np.sin(p23)
    ab, de = c['alpha'] - c['beta'], c['delta'] - c['eps']
    dD = np.zeros((3, 3, 3))
    # d/dq2 of D11 = c0 + alpha c23^2 + beta s23^2 + gamma c2 c23 + delta c2^2 + eps s2^2
    dD[0, 0, 1] = -ab * np.sin(2 * p23) - de * np.sin(2 * q2) - c['gamma'] * np.sin(2 * q2 + q3)
    dD[0, 0, 2] = -ab * np.sin(2 * p23) - c['gamma'] * c2 * s23
    # D12 = P s23 + R s2 ; D13 = P s23
    dD[0, 1, 1] = c['P'] * c23 + c['R'] * c2
    dD[0, 1, 2] = c['P'] * c23
    dD[0, 2, 1] = dD[0, 2, 2] = c['P'] * c23
    # D22 = d22 + gamma c3 ; D23 = d33 + gamma/2 c3
    dD[1, 1, 2] = -c['gamma'] * s3
    dD[1, 2, 2] = -0.5 * c['gamma'] * s3
    for i, j in ((1, 0), (2, 0), (2, 1)):
        dD[i, j] = dD[j, i]
    return dD


def christoffel(dD, v):
    """Coriolis/centrifugal vector from the partials of D (Christoffel symbols).

    Parameters
    ----------
    dD : numpy.ndarray, shape (n, n, n)
        ``dD[i, j, k] = dD_ij / dq_k``.
    v : array_like, shape (n,)
        Joint velocities [rad/s].

    Returns
    -------
    C : numpy.ndarray, shape (n,)
        ``C_i = sum_jk 1/2 (dD_ij/dq_k + dD_ik/dq_j - dD_jk/dq_i) v_j v_k`` [N m].
    """
    v = np.asarray(v, dtype=float)
    # Gamma_ijk = 1/2 (dD_ij/dq_k + dD_ik/dq_j - dD_jk/dq_i)
    gamma = 0.5 * (dD + np.einsum('ikj->ijk', dD) - np.einsum('jki->ijk', dD))
    return np.einsum('ijk,j,k->i', gamma, v, v)


def coriolis(q, v, payload=0.0, params=APPENDIX_A):
    """C(q, v) as the Christoffel form of :func:`inertia`, shape (3,) [N m]."""
    return christoffel(inertia_partials(q, payload, params), v)


def gravity(q, payload=0.0, params=APPENDIX_A):
    """Gravity torque G(q) of the listing (``g3x1``), shape (3,) [N m]."""
    c = _constants(params, payload)
    q2, p23 = q[1], q[1] + q[2]
    G3 = -c['GR'] * c['g3'] * np.cos(p23)
    G2 = G3 - c['GR'] * c['g2'] * np.cos(q2)
    return np.array([0.0, G2, G3])


def potential(q, payload=0.0, params=APPENDIX_A):
    """Potential energy V(q) [J], with gravity = dV/dq (docs/arm_model.md).

    ``V = -GR [ (a3 m3 + M3x) sin p23 + (a2 (m2 + m3) + M2x) sin q2 ]``
    (zero reference: q2 = q3 = 0).
    """
    c = _constants(params, payload)
    return -c['GR'] * (c['g3'] * np.sin(q[1] + q[2]) + c['g2'] * np.sin(q[1]))


def kinetic_energy(q, v, payload=0.0, params=APPENDIX_A):
    """Kinetic energy ``v' D(q) v / 2`` [J]."""
    v = np.asarray(v, dtype=float)
    return 0.5 * v @ inertia(q, payload, params) @ v


def forward_dynamics(q, v, tau, payload=0.0, params=APPENDIX_A):
    """Joint acceleration ``a = D^-1 (tau - C - G)`` (eq. 2.44), shape (3,) [rad/s^2]."""
    rhs = np.asarray(tau, float) - coriolis(q, v, payload, params) - gravity(q, payload, params)
    return np.linalg.solve(inertia(q, payload, params), rhs)


# --- the printed c3x1, term by term -----------------------------------------

#: Readings of the OCR-illegible trig factors in the printed C[1] v1*v3 terms
#: (the listing prints ``\cos(p^2)*\sin(p^2)`` for both).  'literal' reads
#: ``p^2`` as ``p2``; 'christoffel' is the only reading that agrees with D.
ILLEGIBLE_READINGS = {
    'literal': {'C1.a2a3m3.v1v3': 'c2s2', 'C1.a3a3m3.v1v3': 'c2s2'},
    'christoffel': {'C1.a2a3m3.v1v3': 'c2s23', 'C1.a3a3m3.v1v3': 'c23s23'},
}


def printed_coriolis_terms(q, v, payload=0.0, params=APPENDIX_A, reading='literal'):
    """The printed ``c3x1`` of Appendix A as a list of named terms.

    Parameters
    ----------
    reading : {'literal', 'christoffel'}
        How to read the two illegible factors (see :data:`ILLEGIBLE_READINGS`).
        ``m^3x*d^3`` is read as ``M3x*d3`` in both.

    Returns
    -------
    terms : list of (str, int, float)
        ``(label, row, value)``: row 0..2 of C, value of the term [N m].
    """
    p, m3 = params, params.m3 + payload
    J3xx, J3yy, _ = p.pseudo_inertia(3)
    J2xx, J2yy, _ = p.pseudo_inertia(2)
    M2x, M3x = p.M2x, p.M3x
    a2, a3, d2, d3, m2 = p.a2, p.a3, p.d2, p.d3, p.m2
    q2, q3 = q[1], q[2]
    v1, v2, v3 = v
    p23 = q2 + q3
    c2, s2, s3 = np.cos(q2), np.sin(q2), np.sin(q3)
    c23, s23 = np.cos(p23), np.sin(p23)
    s2p = np.sin(2 * q2 + q3)
    trig = {'c2s2': c2 * s2, 'c2s23': c2 * s23, 'c23s23': c23 * s23}
    ill = ILLEGIBLE_READINGS[reading]
    t = []

    def add(label, row, value):
        t.append((label, row, value))

    # C[1,1], in the printed order
    add('C1.M3x*d3.v3v3', 0, M3x * d3 * c23 * v3 ** 2)
    add('C1.M3x*d2.v3v3', 0, M3x * d2 * c23 * v3 ** 2)
    add('C1.a3d3m3.v3v3', 0, a3 * d3 * m3 * c23 * v3 ** 2)
    add('C1.a3d2m3.v3v3', 0, a3 * d2 * m3 * c23 * v3 ** 2)
    add('C1.M3x*d3.v2v3', 0, 2 * M3x * d3 * c23 * v2 * v3)
    add('C1.M3x*d2.v2v3', 0, 2 * M3x * d2 * c23 * v2 * v3)
    add('C1.a3d3m3.v2v3', 0, 2 * a3 * d3 * m3 * c23 * v2 * v3)
    add('C1.a3d2m3.v2v3', 0, 2 * a3 * d2 * m3 * c23 * v2 * v3)
    add('C1.J3xx.v1v3', 0, -2 * J3xx * c23 * s23 * v1 * v3)
    add('C1.M3x*a2.v1v3', 0, -2 * M3x * a2 * c2 * s23 * v1 * v3)
    add('C1.J3yy.v1v3', 0, 2 * J3yy * c23 * s23 * v1 * v3)
    add('C1.M3x*a3.v1v3', 0, -4 * M3x * a3 * c23 * s23 * v1 * v3)
    add('C1.a2a3m3.v1v3', 0, -2 * a2 * a3 * m3 * trig[ill['C1.a2a3m3.v1v3']] * v1 * v3)
    add('C1.a3a3m3.v1v3', 0, -2 * a3 ** 2 * m3 * trig[ill['C1.a3a3m3.v1v3']] * v1 * v3)
    add('C1.M3x*d3.v2v2', 0, M3x * d3 * c23 * v2 ** 2)     # printed "m^3x*d^3"
    add('C1.M3x*d2.v2v2', 0, M3x * d2 * c23 * v2 ** 2)
    add('C1.a2d3m3.v2v2', 0, a2 * d3 * m3 * c2 * v2 ** 2)
    add('C1.a2d2m3.v2v2', 0, a2 * d2 * m3 * c2 * v2 ** 2)
    add('C1.a3d3m3.v2v2', 0, a3 * d3 * m3 * c23 * v2 ** 2)
    add('C1.a3d2m3.v2v2', 0, a3 * d2 * m3 * c23 * v2 ** 2)
    add('C1.M2x*d2.v2v2', 0, M2x * d2 * c2 * v2 ** 2)
    add('C1.a2d2m2.v2v2', 0, a2 * d2 * m2 * c2 * v2 ** 2)
    add('C1.a2a3m3.v1v2', 0, -2 * a2 * a3 * m3 * s2p * v1 * v2)
    add('C1.M3x*a2.v1v2', 0, -2 * M3x * a2 * s2p * v1 * v2)
    add('C1.J3xx.v1v2', 0, -2 * J3xx * c23 * s23 * v1 * v2)
    add('C1.J3yy.v1v2', 0, 2 * J3yy * c23 * s23 * v1 * v2)
    add('C1.a2a2m3.v1v2', 0, -2 * a2 ** 2 * m3 * c2 * s2 * v1 * v2)
    add('C1.M3x*a3.v1v2', 0, -4 * M3x * a3 * c23 * s23 * v1 * v2)
    add('C1.a3a3m3.v1v2', 0, -2 * a3 ** 2 * m3 * c23 * s23 * v1 * v2)
    add('C1.J2xx.v1v2', 0, -2 * J2xx * c2 * s2 * v1 * v2)
    add('C1.J2yy.v1v2', 0, 2 * J2yy * c2 * s2 * v1 * v2)
    add('C1.M2x*a2.v1v2', 0, -4 * M2x * a2 * c2 * s2 * v1 * v2)
    add('C1.a2a2m2.v1v2', 0, -2 * a2 ** 2 * m2 * c2 * s2 * v1 * v2)
    # C[2,1]
    add('C2.M3x*a2.v3v3', 1, -M3x * a2 * s3 * v3 ** 2)
    add('C2.a2a3m3.v3v3', 1, -a2 * a3 * m3 * s3 * v3 ** 2)
    add('C2.M3x*a2.v2v3', 1, -2 * M3x * a2 * s3 * v2 * v3)
    add('C2.a2a3m3.v2v3', 1, -2 * a2 * a3 * m3 * s3 * v2 * v3)
    add('C2.a2a3m3.v1v1', 1, a2 * a3 * m3 * s2p * v1 ** 2)
    add('C2.M3x*a2.v1v1', 1, M3x * a2 * s2p * v1 ** 2)
    add('C2.J3xx.v1v1', 1, J3xx * c23 * s23 * v1 ** 2)
    add('C2.J3yy.v1v1', 1, -J3yy * c23 * s23 * v1 ** 2)
    add('C2.a2a2m3.v1v1', 1, a2 ** 2 * m3 * c2 * s2 * v1 ** 2)
    add('C2.M3x*a3.v1v1', 1, 2 * M3x * a3 * c23 * s23 * v1 ** 2)
    add('C2.a3a3m3.v1v1', 1, a3 ** 2 * m3 * c23 * s23 * v1 ** 2)
    add('C2.J2xx.v1v1', 1, J2xx * c2 * s2 * v1 ** 2)
    add('C2.J2yy.v1v1', 1, -J2yy * c2 * s2 * v1 ** 2)
    add('C2.M2x*a2.v1v1', 1, 2 * M2x * a2 * c2 * s2 * v1 ** 2)
    add('C2.a2a2m2.v1v1', 1, a2 ** 2 * m2 * c2 * s2 * v1 ** 2)
    # C[3,1]
    add('C3.M3x*a2.v2v2', 2, M3x * a2 * s3 * v2 ** 2)
    add('C3.a2a3m3.v2v2', 2, a2 * a3 * m3 * s3 * v2 ** 2)
    add('C3.J3xx.v1v1', 2, J3xx * c23 * s23 * v1 ** 2)
    add('C3.M3x*a2.v1v1', 2, M3x * a2 * c2 * s23 * v1 ** 2)
    add('C3.J3yy.v1v1', 2, -J3yy * c23 * s23 * v1 ** 2)
    add('C3.M3x*a3.v1v1', 2, 2 * M3x * a3 * c23 * s23 * v1 ** 2)
    add('C3.a2a3m3.v1v1', 2, a2 * a3 * m3 * c2 * s23 * v1 ** 2)
    add('C3.a3a3m3.v1v1', 2, a3 ** 2 * m3 * c23 * s23 * v1 ** 2)
    return t


def printed_coriolis(q, v, payload=0.0, params=APPENDIX_A, reading='literal'):
    """The printed ``c3x1`` summed, shape (3,) [N m]; see :func:`printed_coriolis_terms`."""
    C = np.zeros(3)
    for _, row, value in printed_coriolis_terms(q, v, payload, params, reading):
        C[row] += value
    return C
