"""The smooth-law options of issue 17 (loq_controller.smooth_law), against hand derivations."""

import numpy as np
import pytest

from loq_controller.control_law import loq_control, loq_target
from loq_controller.controller import PRESETS, ControllerConfig
from loq_controller.smooth_law import (IdentifierObserver, approach_target, increment_weight,
                                       loq_control_smooth)
from sernn_ident.activation import Activation


def test_increment_weight_is_a_low_pass_of_the_dead_beat_torque():
    # scalar, R = 0: U = (b r + s b^2 u_prev) / (b^2 + s b^2) = (U_db + s u_prev) / (1 + s)
    b, r, u_prev, s = 0.02, 0.3, 40.0, 4.0
    B, Q = np.array([[b]]), np.eye(1)
    S = increment_weight([s], B, Q)
    assert S[0, 0] == pytest.approx(s * b * b)
    U = loq_control_smooth(B, Q, np.zeros((1, 1)), S, np.array([r]), np.array([u_prev]))
    assert U[0] == pytest.approx((r / b + s * u_prev) / (1 + s))


def test_increment_weight_minimises_the_extended_cost_and_zero_is_the_law():
    rng = np.random.default_rng(3)
    B = rng.normal(size=(3, 3)) * 0.01 + np.eye(3) * 0.02
    Q, R = np.diag([1.0, 2.0, 0.5]), np.diag([1e-6, 0.0, 1e-5])
    S, r, u_prev = increment_weight([1.0, 0.5, 2.0], B, Q), rng.normal(size=3), rng.normal(size=3)
    U = loq_control_smooth(B, Q, R, S, r, u_prev)

    def cost(u):
        e = B.T @ u - r
        return e @ Q @ e + u @ R @ u + (u - u_prev) @ S @ (u - u_prev)
    for d in np.vstack([np.eye(3), -np.eye(3)]) * 1e-3:
        assert cost(U + d) > cost(U)
    np.testing.assert_allclose(loq_control_smooth(B, Q, R, 0 * S, r, u_prev),
                               loq_control(B, Q, R, r))


def test_velocity_approach_asks_for_the_fraction_beta():
    """With U = B^-T r_beta the model's v(k+1) = v(k) + beta (v*(k+1) - v(k))."""
    rng = np.random.default_rng(5)
    A, C = np.eye(2) * 0.9 + 0.01, rng.normal(size=(2, 2)) * 0.1
    B = np.array([[0.02, 0.001], [0.0, 0.03]])
    E, y, v_d = rng.normal(size=2) * 0.1, np.array([0.4, -0.2]), np.array([0.6, 0.1])
    p, p_d, rho, beta = np.array([0.1, 0.2]), np.array([0.12, 0.15]), np.array([20.0, 10.0]), 0.3
    v_now = np.array([0.45, -0.25])                   # ginv(y(k)), given
    r = loq_target(A, C, E, y, v_d, p, p_d, rho)
    h = loq_target(A, C, E, y, v_now, p, p, rho)
    U = np.linalg.solve(B.T, approach_target(r, h, beta))
    v_next = A.T @ y + B.T @ U + C.T @ E
    v_star = v_d - rho * (p - p_d)
    np.testing.assert_allclose(v_next, v_now + beta * (v_star - v_now))
    np.testing.assert_allclose(approach_target(r, h, 1.0), r)


def test_observer_on_a_perfect_model_divides_the_noise_variance():
    """Constant velocity, model yhat = g(A^T xhat) = xhat (g = tanh, small signals):
    xhat(k) = (1 - K) xhat(k-1) + K y(k), variance K / (2 - K) sigma^2."""
    act = Activation(2.0, 1.0)                       # g(v) = tanh(v): slope 1 at 0
    K, sigma = 0.5, 1e-3
    obs = IdentifierObserver(K, act)
    rng = np.random.default_rng(7)
    I, Z = np.eye(1), np.zeros((1, 1))
    xs = []
    for _ in range(40000):
        y = sigma * rng.standard_normal(1)
        xhat, innovation = obs.estimate(y, I, Z, Z, np.zeros(1))
        obs.applied(np.zeros(1))
        xs.append(xhat[0])
    assert np.var(xs[100:]) == pytest.approx(K / (2 - K) * sigma ** 2, rel=0.05)


def test_observer_step_by_hand_and_gain_one_is_the_measurement():
    act = Activation(1.0, 3.0)
    A, B, C = np.array([[0.9]]), np.array([[0.05]]), np.array([[0.3]])
    obs = IdentifierObserver(0.25, act)
    x0, _ = obs.estimate(np.array([0.2]), A, B, C, np.array([0.01]))
    assert x0[0] == 0.2                              # first sample: the measurement
    obs.applied(np.array([2.0]))
    x1, innov = obs.estimate(np.array([0.5]), A, B, C, np.array([0.02]))
    yhat = act.g(0.9 * 0.2 + 0.05 * 2.0 + 0.3 * 0.01)
    assert x1[0] == pytest.approx(yhat + 0.25 * (0.5 - yhat))
    assert innov[0] == pytest.approx(0.25 * (0.5 - yhat))
    one = IdentifierObserver(1.0, act)
    one.estimate(np.array([0.2]), A, B, C, np.array([0.01]))
    one.applied(np.array([2.0]))
    assert one.estimate(np.array([0.5]), A, B, C, np.array([0.02]))[0][0] == pytest.approx(0.5)


def test_thesis_preset_keeps_the_thesis_law():
    thesis = ControllerConfig.from_dict({}, preset='thesis')
    assert thesis.velocity_observer_gain == 1.0 and thesis.increment_weight == [0.0] * 3
    assert thesis.velocity_approach == [1.0] * 3
    assert {'velocity_observer_gain', 'increment_weight', 'velocity_approach'} <= set(
        PRESETS['thesis'])
