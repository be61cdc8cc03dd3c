"""Persistence and ARX-RLS baselines against independent computations."""

import numpy as np

from sernn_ident.linear_baselines import ArxRls, Persistence
from sernn_ident.online import run_online


def _arx_data(seed, n=400):
    rng = np.random.default_rng(seed)
    u = rng.uniform(-1, 1, size=(n, 2))
    y = np.zeros((n, 2))
    for k in range(1, n):
        y[k, 0] = 0.6 * y[k - 1, 0] - 0.2 * y[k - 1, 1] + 0.5 * u[k - 1, 0] + 0.1
        y[k, 1] = 0.3 * y[k - 1, 0] + 0.4 * y[k - 1, 1] - 0.7 * u[k - 1, 1]
    return u, y + 0.01 * rng.standard_normal(y.shape)


def test_arx_rls_with_forgetting_one_equals_batch_least_squares():
    u, y = _arx_data(seed=3)
    model = ArxRls(2, 2, order_y=2, order_u=2, forgetting=1.0, p0=1e8)
    for k in range(len(y)):
        model.step(y[k], u[k])
    # Regressors phi(k) = [y(k), y(k-1), u(k), u(k-1), 1], targets y(k+1); the
    # taps before k = 0 hold y(0) (first-sample fill) and u = 0.
    y_pad = np.vstack([y[:1], y])
    u_pad = np.vstack([np.zeros((1, 2)), u])
    phi = np.hstack([y_pad[1:-1], y_pad[:-2], u_pad[1:-1], u_pad[:-2],
                     np.ones((len(y) - 1, 1))])
    theta_ls, *_ = np.linalg.lstsq(phi, y[1:], rcond=None)
    np.testing.assert_allclose(model.theta, theta_ls, atol=1e-5)


def test_arx_rls_tracks_a_parameter_change_only_with_forgetting():
    rng = np.random.default_rng(7)
    n = 600
    u = rng.uniform(-1, 1, size=(n, 1))
    y = np.zeros((n, 1))
    for k in range(1, n):
        gain = 0.5 if k < n // 2 else -0.5
        y[k] = 0.5 * y[k - 1] + gain * u[k - 1]
    errors = {}
    for lam in (1.0, 0.95):
        run = run_online(ArxRls(1, 1, 1, 1, forgetting=lam), u, y)
        errors[lam] = np.sqrt(np.nanmean(run['error'][-100:] ** 2))
    assert errors[0.95] < 1e-4
    assert errors[1.0] > 100 * errors[0.95]


def test_persistence_predicts_the_last_sample():
    y = np.arange(10.0).reshape(-1, 1)
    run = run_online(Persistence(1, 1), np.zeros((10, 1)), y)
    np.testing.assert_array_equal(run['error'][1:], np.ones((9, 1)))
