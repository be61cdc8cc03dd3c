"""The LOQ law (docs/method.md 5, thesis 7.3) against a numerical minimiser of J (eq. 7.1)."""

import numpy as np
import pytest
from scipy.optimize import minimize

from loq_controller.control_law import loq_control, loq_cost, loq_target


def _random_problem(rng, P=3):
    A = rng.normal(size=(P, P))
    B = rng.normal(size=(P, P))
    C = rng.normal(size=(P, P))
    L = rng.normal(size=(P, P))
    Q = L @ L.T + 0.5 * np.eye(P)            # Q > 0
    R = np.diag(rng.uniform(0.0, 0.5, P))    # R >= 0
    rho = rng.uniform(0.0, 20.0, P)
    E_o, ydot, v_d, p, p_d = (rng.normal(size=P) for _ in range(5))
    return A, B, C, Q, R, rho, E_o, ydot, v_d, p, p_d


@pytest.mark.parametrize('seed', range(8))
def test_law_is_the_minimiser_of_the_cost(seed):
    rng = np.random.default_rng(seed)
    A, B, C, Q, R, rho, E_o, ydot, v_d, p, p_d = _random_problem(rng)
    r = loq_target(A, C, E_o, ydot, v_d, p, p_d, rho)
    U_star = loq_control(B, Q, R, r)

    def J(U):
        return loq_cost(U, A, B, C, E_o, ydot, v_d, p, p_d, Q, R, rho)

    res = minimize(J, np.zeros(3), method='BFGS', options={'gtol': 1e-10})
    np.testing.assert_allclose(U_star, res.x, rtol=1e-4, atol=1e-5)
    assert J(U_star) <= res.fun + 1e-9
    # and a perturbation never lowers J (convexity)
    for _ in range(5):
        assert J(U_star + 1e-3 * rng.normal(size=3)) >= J(U_star)


def test_exact_model_and_zero_effort_weight_reaches_the_target():
    """R = 0 and invertible B: the predicted v(k+1) + rho (p - p_d) equals v_d."""
    rng = np.random.default_rng(42)
    A, B, C, Q, _, rho, E_o, ydot, v_d, p, p_d = _random_problem(rng)
    r = loq_target(A, C, E_o, ydot, v_d, p, p_d, rho)
    U = loq_control(B, Q, np.zeros((3, 3)), r)
    v_next = A.T @ ydot + B.T @ U + C.T @ E_o
    np.testing.assert_allclose(v_next + rho * (p - p_d), v_d, atol=1e-9)


def test_singular_B_gives_a_finite_least_squares_torque():
    B = np.full((3, 3), 0.1)                # weight set I: rank 1
    U = loq_control(B, np.eye(3), np.zeros((3, 3)), np.array([1.0, 2.0, 3.0]))
    assert np.all(np.isfinite(U))
