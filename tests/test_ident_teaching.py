"""Hidden teaching signal (eq. 5.47-5.49) against numpy.linalg."""

import numpy as np

from sernn_ident.teaching_signal import hidden_teaching_signal


def test_square_invertible_is_exact():
    rng = np.random.default_rng(0)
    B = rng.normal(size=(3, 3)) + 3 * np.eye(3)      # (N, P), invertible
    Yh_true = rng.normal(size=3)
    r = B.T @ Yh_true
    Yh, nclip = hidden_teaching_signal(B, r)
    np.testing.assert_allclose(Yh, Yh_true, rtol=1e-12)
    np.testing.assert_allclose(Yh, np.linalg.solve(B.T, r), rtol=1e-12)
    assert nclip == 0


def test_more_outputs_is_least_squares():
    rng = np.random.default_rng(1)
    B = rng.normal(size=(2, 5))                       # N = 2 < P = 5
    r = rng.normal(size=5)
    Yh, _ = hidden_teaching_signal(B, r)
    np.testing.assert_allclose(Yh, np.linalg.lstsq(B.T, r, rcond=None)[0], rtol=1e-10)
    # eq. 5.48: (B B^T)^-1 B r
    np.testing.assert_allclose(Yh, np.linalg.solve(B @ B.T, B @ r), rtol=1e-10)


def test_more_hidden_is_minimum_norm():
    rng = np.random.default_rng(2)
    B = rng.normal(size=(5, 2))                       # N = 5 > P = 2
    r = rng.normal(size=2)
    Yh, _ = hidden_teaching_signal(B, r)
    np.testing.assert_allclose(B.T @ Yh, r, atol=1e-12)
    # eq. 5.49: B (B^T B)^-1 r
    np.testing.assert_allclose(Yh, B @ np.linalg.solve(B.T @ B, r), rtol=1e-10)
    np.testing.assert_allclose(Yh, np.linalg.lstsq(B.T, r, rcond=None)[0], rtol=1e-10)


def test_damping_is_tikhonov_and_clip_counts():
    rng = np.random.default_rng(3)
    B = rng.normal(size=(3, 2))
    r = rng.normal(size=2)
    d = 0.1
    Yh, _ = hidden_teaching_signal(B, r, damping=d)
    np.testing.assert_allclose(Yh, np.linalg.solve(B @ B.T + d * np.eye(3), B @ r), rtol=1e-10)
    Yh, nclip = hidden_teaching_signal(1e-9 * np.eye(2), np.array([1.0, -1.0]), limit=2.5)
    np.testing.assert_allclose(Yh, [2.5, -2.5])
    assert nclip == 2
    Yh, _ = hidden_teaching_signal(np.zeros((2, 2)), np.array([1.0, 1.0]))
    np.testing.assert_array_equal(Yh, [0.0, 0.0])
