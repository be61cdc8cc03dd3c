"""SRLS/MRLS layer estimator against batch least squares and hand-computed steps."""

import numpy as np
import pytest

from sernn_ident.config import IdentifierConfig
from sernn_ident.estimator import LayerEstimator


def _cfg(**kw):
    base = dict(estimator='srls', forgetting='constant', cff=0.95, reset_period=0, p0=10.0)
    base.update(kw)
    return IdentifierConfig(**base)


@pytest.mark.parametrize('per_neuron', [False, True], ids=['shared-x', 'per-neuron-x'])
def test_srls_equals_regularised_batch_weighted_least_squares(per_neuron):
    rng = np.random.default_rng(1)
    L, n, K, gamma, p0 = 3, 4, 60, 0.95, 10.0
    w0 = rng.normal(size=(L, n))
    est = LayerEstimator(L, n, _cfg(cff=gamma, p0=p0), w0)
    X = rng.normal(size=(K, L, n)) if per_neuron else np.repeat(
        rng.normal(size=(K, 1, n)), L, axis=1)
    Z = rng.normal(size=(K, L))
    for k in range(K):
        est.update(X[k] if per_neuron else X[k, 0], Z[k])
    # eq. 5.8 with the prior of P(0) = p0 I, w(0) = w0:
    # w(K) = [g^K/p0 I + sum g^(K-k) x x^T]^-1 [g^K/p0 w0 + sum g^(K-k) x z]
    for j in range(L):
        R = gamma ** K / p0 * np.eye(n)
        b = gamma ** K / p0 * w0[j]
        for k in range(K):
            wk = gamma ** (K - 1 - k)
            R += wk * np.outer(X[k, j], X[k, j])
            b += wk * X[k, j] * Z[k, j]
        np.testing.assert_allclose(est.W[j], np.linalg.solve(R, b), rtol=0, atol=1e-9)
        np.testing.assert_allclose(est.P[j], np.linalg.inv(R), rtol=1e-9, atol=1e-12)
        np.testing.assert_array_equal(est.P[j], est.P[j].T)


@pytest.mark.parametrize('reading, w2_expected', [('posterior', [0.75, 1.0]),
                                                  ('prior', [1.0, 1.0])])
def test_mrls_two_steps_match_hand_computation(reading, w2_expected):
    # P0 = I, gamma = 1, w0 = 0.  Step 1: x0 = [1, 0], z1 = 1:
    #   P1 = inv(I + x0 x0^T) = diag(1/2, 1); e1 = 1; w1 = [1/2, 0]; Q1 = x0.
    # Step 2: x1 = [0, 1], z2 = 2: P2 = inv(diag(2, 1) + x1 x1^T) = diag(1/2, 1/2); e2 = 2;
    #   posterior e_prev = z1 - x0^T w1 = 1/2, prior e_prev = e1 = 1;
    #   w2 = w1 + P2 x1 e2 + P2 Q1 e_prev = [1/2 + e_prev/2, 1].
    est = LayerEstimator(1, 2, _cfg(estimator='mrls', mrls_error=reading, cff=1.0, p0=1.0))
    est.update(np.array([1.0, 0.0]), np.array([1.0]))
    np.testing.assert_allclose(est.W[0], [0.5, 0.0], atol=1e-15)
    np.testing.assert_allclose(est.Q[0], [1.0, 0.0])
    est.update(np.array([0.0, 1.0]), np.array([2.0]))
    np.testing.assert_allclose(est.P[0], np.diag([0.5, 0.5]), atol=1e-15)
    np.testing.assert_allclose(est.W[0], w2_expected, atol=1e-15)
    np.testing.assert_allclose(est.Q[0], [1.0, 1.0])


def test_mrls_matches_independent_implementation_with_variable_forgetting():
    rng = np.random.default_rng(3)
    L, n, K = 2, 3, 25
    cfg = _cfg(estimator='mrls', mrls_error='posterior', forgetting='variable', p0=5.0)
    est = LayerEstimator(L, n, cfg)
    est.prime(signal=np.array([0.3, -0.2]))
    W = np.zeros((L, n))
    P = np.stack([5.0 * np.eye(n)] * L)
    Q = np.zeros((L, n))
    gam = np.ones(L)
    x_prev = z_prev = None
    for _ in range(K):
        x = rng.normal(size=n)
        z = rng.normal(size=L)
        sig = rng.normal(size=L)
        gam_before = est.gamma.copy()
        est.update(x, z, signal=sig)
        for j in range(L):
            Pn = np.linalg.inv(gam[j] * np.linalg.inv(P[j]) + np.outer(x, x))
            e = z[j] - x @ W[j]
            ep = 0.0 if x_prev is None else z_prev[j] - x_prev @ W[j]
            W[j] = W[j] + Pn @ x * e + Pn @ (gam[j] * Q[j]) * ep
            Q[j] = gam[j] * Q[j] + x
            P[j] = Pn
        np.testing.assert_allclose(gam, gam_before)
        gam = est.gamma.copy()
        x_prev, z_prev = x, z
    np.testing.assert_allclose(est.W, W, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(est.Q, Q, rtol=1e-12)


def test_q_recursion_is_discounted_sum_of_regressors():
    rng = np.random.default_rng(4)
    est = LayerEstimator(1, 3, _cfg(estimator='mrls', cff=0.9))
    xs = rng.normal(size=(12, 3))
    for x in xs:
        est.update(x, np.array([0.1]))
    # Q(k) = sum_i gamma^(k-i) x(i-1)
    expected = sum(0.9 ** (len(xs) - 1 - i) * xs[i] for i in range(len(xs)))
    np.testing.assert_allclose(est.Q[0], expected, rtol=1e-12)
    assert est.q_sum[0] == pytest.approx(expected.sum())


def test_reset_uses_p_seed_exactly_at_multiples_of_r():
    rng = np.random.default_rng(5)
    r, L, n = 3, 2, 3
    est = LayerEstimator(L, n, _cfg(reset_period=r, cff=0.9, p0=2.0))
    P_seed = None
    for k in range(1, 11):
        x = rng.normal(size=n)
        P_before = est.P.copy()
        est.update(x, rng.normal(size=L))
        base = P_seed if (k % r == 0 and k >= 2 * r) else P_before
        for j in range(L):
            expected = np.linalg.inv(0.9 * np.linalg.inv(base[j]) + np.outer(x, x))
            np.testing.assert_allclose(est.P[j], expected, rtol=1e-10)
        if k == r:
            P_seed = est.P.copy()
            np.testing.assert_array_equal(est.P_seed, P_seed)
        if k > r:
            np.testing.assert_array_equal(est.P_seed, P_seed)   # taken once
    assert est.reset_count == 2                                # k = 6, 9


def test_reset_zero_disables():
    est = LayerEstimator(1, 2, _cfg(reset_period=0))
    for _ in range(10):
        est.update(np.array([1.0, 0.5]), np.array([0.2]))
    assert est.P_seed is None and est.reset_count == 0


def test_trace_bound_extension_keeps_trace_in_band():
    est = LayerEstimator(1, 2, _cfg(cff=0.7, trace_max=50.0))
    for _ in range(30):
        est.update(np.array([1e-6, 0.0]), np.array([0.0]))     # no excitation: P / gamma
    assert est.covariance_trace[0] <= 50.0 + 1e-9


def test_state_dict_round_trip():
    rng = np.random.default_rng(6)
    est = LayerEstimator(2, 3, _cfg(estimator='mrls', reset_period=4))
    for _ in range(6):
        est.update(rng.normal(size=3), rng.normal(size=2))
    snap = est.state_dict()
    xs, zs = rng.normal(size=(5, 3)), rng.normal(size=(5, 2))
    for x, z in zip(xs, zs):
        est.update(x, z)
    W1 = est.W.copy()
    est.load_state_dict(snap)
    for x, z in zip(xs, zs):
        est.update(x, z)
    np.testing.assert_array_equal(est.W, W1)


def test_q_reset_extension_restarts_q_at_reset_updates():
    r = 3
    est = LayerEstimator(1, 2, _cfg(estimator='mrls', reset_period=r, mrls_q_reset='zero'))
    xs = np.random.default_rng(7).normal(size=(7, 2))
    for k, x in enumerate(xs, start=1):
        est.update(x, np.array([0.1]))
        if k == 2 * r:
            np.testing.assert_allclose(est.Q[0], x)       # Q = gamma * 0 + x(k-1)
    thesis = LayerEstimator(1, 2, _cfg(estimator='mrls', reset_period=r))
    for x in xs:
        thesis.update(x, np.array([0.1]))
    assert not np.allclose(thesis.Q, est.Q)
