"""puma_sim models: Pinocchio against the Appendix A closed form, the printed C,
and the six-joint PUMA 600 against hand-derived values.

Identities, not golden numbers, except for the hand-derived six-joint values
(derivations in the comments) and the q = 0 values printed in docs/arm_model.md.
"""

import numpy as np
import pytest

from puma_sim import closed_form as cf
from puma_sim.arm_model import build_arm_model, make_arm
from puma_sim.arm_parameters import APPENDIX_A, M6, PUMA600_GRAVITY
from puma_sim.puma600 import build_puma600_model, link_inertia, link_masses

N_CONFIGS = 200


@pytest.fixture(scope='module')
def configurations():
    rng = np.random.default_rng(4)
    q = rng.uniform(-np.pi, np.pi, (N_CONFIGS, 3))
    v = rng.uniform(-3.0, 3.0, (N_CONFIGS, 3))
    return q, v


def fd_christoffel(q, v, payload, h=1e-5):
    """Christoffel C from central finite differences of the closed-form D."""
    dD = np.zeros((3, 3, 3))
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        dD[:, :, k] = (cf.inertia(q + e, payload) - cf.inertia(q - e, payload)) / (2 * h)
    return cf.christoffel(dD, v)


def test_closed_form_matches_puma_md_values_at_zero():
    D = cf.inertia(np.zeros(3))
    np.testing.assert_allclose(D, [[7.4617, 0, 0], [0, 5.5570, 0.2093], [0, 0.2093, 0.0462]],
                               atol=5e-5)
    np.testing.assert_allclose(cf.gravity(np.zeros(3)), [0, -83.1375, -4.1844], atol=5e-5)


@pytest.mark.parametrize('payload', [0.0, 2.3], ids=['unloaded', 'payload2.3'])
def test_pinocchio_inertia_and_gravity_match_closed_form(configurations, payload):
    arm = make_arm('puma3', payload)
    q_all, _ = configurations
    rel_D, rel_G = 0.0, 0.0
    for q in q_all:
        D_ref, G_ref = cf.inertia(q, payload), cf.gravity(q, payload)
        rel_D = max(rel_D, np.abs(arm.inertia(q) - D_ref).max() / np.abs(D_ref).max())
        rel_G = max(rel_G, np.abs(arm.gravity(q) - G_ref).max() / np.abs(G_ref).max())
    print(f'\n[puma3 payload={payload}] max relative error over {N_CONFIGS} configurations: '
          f'D {rel_D:.2e}, G {rel_G:.2e}')
    assert rel_D < 1e-9
    assert rel_G < 1e-9


def test_build_arm_model_factory_carries_payload():
    """build_arm_model(payload) and ArmModel.set_payload give the same model."""
    import pinocchio as pin
    q = np.array([0.3, -0.7, 1.1])
    model = build_arm_model(2.3)
    data = model.createData()
    np.testing.assert_allclose(pin.computeGeneralizedGravity(model, data, q),
                               cf.gravity(q, 2.3), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(make_arm('puma3', 2.3).inertia(q), cf.inertia(q, 2.3),
                               rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize('payload', [0.0, 2.3], ids=['unloaded', 'payload2.3'])
def test_coriolis_matches_christoffel_of_closed_form_inertia(configurations, payload):
    """Pinocchio's C (and the analytic closed-form C) vs finite-difference Christoffel."""
    arm = make_arm('puma3', payload)
    rel_pin, rel_cf = 0.0, 0.0
    for q, v in zip(*configurations):
        C_fd = fd_christoffel(q, v, payload)
        scale = max(np.abs(C_fd).max(), 1.0)
        rel_pin = max(rel_pin, np.abs(arm.coriolis(q, v) - C_fd).max() / scale)
        rel_cf = max(rel_cf, np.abs(cf.coriolis(q, v, payload) - C_fd).max() / scale)
    print(f'\n[puma3 payload={payload}] C vs FD Christoffel: pinocchio {rel_pin:.2e}, '
          f'closed form {rel_cf:.2e}')
    assert rel_pin < 1e-6
    assert rel_cf < 1e-6


def test_gravity_is_gradient_of_potential(configurations):
    h = 1e-6
    for q in configurations[0][:50]:
        grad = np.array([(cf.potential(q + h * e) - cf.potential(q - h * e)) / (2 * h)
                         for e in np.eye(3)])
        np.testing.assert_allclose(cf.gravity(q), grad, atol=1e-6)


def _monomial_coefficients(C_of_v):
    """Coefficients of v_j v_k (j <= k) in each row of a quadratic C(v)."""
    E = np.eye(3)
    coeff = {}
    for j in range(3):
        coeff[(j, j)] = C_of_v(E[j])
    for j in range(3):
        for k in range(j + 1, 3):
            coeff[(j, k)] = C_of_v(E[j] + E[k]) - coeff[(j, j)] - coeff[(k, k)]
    return coeff


def test_printed_coriolis_terms_against_christoffel(configurations):
    """Which printed c3x1 term groups disagree with the Christoffel form of D?

    Only the two terms with OCR-illegible factors (``\\cos(p^2)*\\sin(p^2)``,
    C1's v1*v3 group) do under the literal reading ``p2``; with
    ``cos(p2) sin(p23)`` and ``cos(p23) sin(p23)`` every group agrees.
    """
    disagreeing = set()
    for q in configurations[0][:50]:
        ref = _monomial_coefficients(lambda v: cf.coriolis(q, v))
        for reading in ('literal', 'christoffel'):
            printed = _monomial_coefficients(lambda v: cf.printed_coriolis(q, v, reading=reading))
            for (j, k), row_values in printed.items():
                for row in range(3):
                    if abs(row_values[row] - ref[(j, k)][row]) > 1e-9:
                        disagreeing.add((reading, f'C{row + 1}', f'v{j + 1}*v{k + 1}'))
    print(f'\nprinted C term groups disagreeing with Christoffel(D): {sorted(disagreeing)}')
    assert disagreeing == {('literal', 'C1', 'v1*v3')}
    labels = {label for label, _, _ in cf.printed_coriolis_terms(np.zeros(3), np.ones(3))}
    assert set(cf.ILLEGIBLE_READINGS['literal']) <= labels


def test_forward_dynamics_pinocchio_equals_closed_form(configurations):
    arm = make_arm('puma3', 0.0)
    rng = np.random.default_rng(9)
    for q, v in zip(*configurations):
        tau = rng.uniform(-50, 50, 3)
        np.testing.assert_allclose(arm.forward_dynamics(q, v, tau),
                                   cf.forward_dynamics(q, v, tau), rtol=1e-9, atol=1e-9)


# --- six-joint PUMA 600 -----------------------------------------------------

def test_puma600_mass_and_gravity_at_zero_pose():
    """Hand-derived at q = 0 (thesis DH, table 2.2):

    World centres of mass: link 2 (0.216, 0.2175, 0); links 3..6 at
    x = 0.451 m.  Joint 2 turns about y0 through the origin, joint 3 about y0
    through (0.432, 0, 0), so ``G2 = -g (0.216 m2 + 0.451 m3..6)``,
    ``G3 = -g 0.019 m3..6``; joints 1, 4, 6 turn about z0 (no gravity torque),
    joint 5 about y0 through x = 0.451 (lever arm 0).
    """
    m = link_masses()
    assert m.sum() == pytest.approx(159.44 * M6)            # 27.18 kg, "about 60 lb"
    assert m.sum() / 0.45359237 == pytest.approx(60.0, abs=0.1)
    g = PUMA600_GRAVITY
    m36 = m[2:].sum()
    expected = [0.0, -g * (0.216 * m[1] + 0.451 * m36), -g * 0.019 * m36, 0.0, 0.0, 0.0]
    # gravity does not depend on the radii of gyration: both readings agree
    np.testing.assert_allclose(make_arm('puma600').gravity(np.zeros(6)), expected, atol=1e-12)
    np.testing.assert_allclose(_gravity(build_puma600_model(0.0, 'frame'), np.zeros(6)),
                               expected, atol=1e-12)


def _gravity(model, q):
    import pinocchio as pin
    return pin.computeGeneralizedGravity(model, model.createData(), q)


def test_puma600_gravity_with_upper_arm_down():
    """q2 = +pi/2 turns the arm about y0: (x, y, z) -> (z, y, -x).

    CoM x: link 3 0.216, link 4 0.412, link 5 0.452, link 6 0.442 m; joints 2
    and 3 both turn about y0 through x = 0, so G2 = G3; joint 5's axis passes
    x = 0.432, so G5 = -g (0.02 m5 + 0.01 m6); joints 1, 4, 6 carry none.
    """
    m, g = link_masses(), PUMA600_GRAVITY
    G23 = -g * (0.216 * m[2] + 0.412 * m[3] + 0.452 * m[4] + 0.442 * m[5])
    expected = [0.0, G23, G23, 0.0, -g * (0.02 * m[4] + 0.01 * m[5]), 0.0]
    q = np.array([0.0, np.pi / 2, 0.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(make_arm('puma600').gravity(q), expected, atol=1e-12)


def test_puma600_wrist_inertia_entries_at_zero_pose():
    """Hand-derived (radii about the centre of mass, the default):

    D66 = m6 k6zz (link 6's CoM lies on joint 6's axis);
    D55 = m5 (k5yy + 0.02^2) + m6 (k6yy + 0.01^2) (joint 5 turns about y0,
    CoMs 0.02 and 0.01 m from its axis, link axes parallel to the world's).
    """
    m = link_masses()
    D = make_arm('puma600').inertia(np.zeros(6))
    assert D[5, 5] == pytest.approx(m[5] * 0.911e-4, rel=1e-12)
    assert D[4, 4] == pytest.approx(m[4] * (11.2e-4 + 0.02 ** 2) + m[5] * (33.8e-4 + 0.01 ** 2),
                                    rel=1e-12)


def test_puma600_inertia_is_positive_definite_and_frame_reading_is_not_physical():
    rng = np.random.default_rng(3)
    arm = make_arm('puma600')
    for q in rng.uniform(-np.pi, np.pi, (50, 6)):
        D = arm.inertia(q)
        np.testing.assert_allclose(D, D.T, atol=0)
        assert np.linalg.eigvalsh(D).min() > 0
    # the thesis-literal reading (radii about the link-frame origin) makes link 2's
    # inertia about its centre of mass indefinite: why 'com' is the default
    assert np.linalg.eigvalsh(link_inertia(2, 'frame').inertia).min() < 0
    assert np.linalg.eigvalsh(link_inertia(2, 'com').inertia).min() > 0


def test_puma600_forward_dynamics_inverts_rnea():
    import pinocchio as pin
    model = build_puma600_model(1.0)
    data = model.createData()
    rng = np.random.default_rng(5)
    for _ in range(20):
        q, v, a = rng.uniform(-2, 2, (3, 6))
        tau = pin.rnea(model, data, q, v, a)
        np.testing.assert_allclose(pin.aba(model, data, q, v, tau), a, atol=1e-8)


def test_appendix_a_parameters_are_the_listing():
    p = APPENDIX_A
    assert p.m1 == pytest.approx(33.5 * 0.17047)
    assert p.M3x == pytest.approx(36.3 * 0.17047 * 0.03)
    J = p.pseudo_inertia(2)
    assert J[0] == pytest.approx(0.5 * p.m2 * (-0.05657 + 0.18470 + 0.1408))
