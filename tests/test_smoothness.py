"""Torque smoothness metrics (issue 17) against hand-computed values on a synthetic log."""

import numpy as np
import pytest

from sernn_experiment.metrics import compute_metrics
from sernn_experiment.smoothness import power_above, smoothness_metrics

Ts = 0.01


def _torque_log():
    """200 samples; after 0.5 s (150 samples = 1.5 s): ramp, Nyquist square, sine + square."""
    K = 200
    t = np.arange(K) * Ts
    k = np.arange(K)
    u = np.zeros((K, 3))
    u[:, 0] = 3.0 * t                                   # dU = 0.03 N m every sample
    u[50:, 1] = 1.5 * (-1.0) ** k[50:]                  # +-1.5 (its limit) from 0.5 s on
    # 2 Hz sine, amplitude 2 (3 periods in the window, variance 2) + 50 Hz square, +-1
    u[:, 2] = 2.0 * np.sin(2 * np.pi * 2.0 * t) + (-1.0) ** k
    return t, u


def test_hand_computed_values():
    t, u = _torque_log()
    m = smoothness_metrics(t, u, Ts, [100.0, 1.5, 100.0])
    du1, du2 = m['du_rms_per_joint'][:2]
    assert du1 == pytest.approx(0.03)
    assert du2 == pytest.approx(3.0)                     # |+1.5 - -1.5|
    assert m['torque_rate_rms_per_joint'][1] == pytest.approx(300.0)
    # joint 2 all at 50 Hz; joint 3: variance 1 of the square over 1 + 2 in total
    assert m['power_above_per_joint'][1] == pytest.approx(1.0)
    assert m['power_above_per_joint'][2] == pytest.approx(1.0 / 3.0)
    assert m['power_above'] == pytest.approx(1.0)        # worst joint
    # joint 2 at +-1.5 for 150 of 200 samples; no other joint at its limit
    assert m['limit_fraction_per_joint'] == pytest.approx([0.0, 0.75, 0.0])
    assert m['limit_fraction'] == pytest.approx(0.75)
    # summary: RMS over joints and samples
    du3 = np.diff(u[50:, 2])
    expected = np.sqrt((0.03 ** 2 + 3.0 ** 2 + np.mean(du3 ** 2)) / 3.0)
    assert m['du_rms'] == pytest.approx(expected)
    assert m['torque_rate_rms'] == pytest.approx(expected / Ts)


def test_cutoff_and_constant_torque():
    t = np.arange(100) * Ts
    x = np.column_stack([np.full(100, 7.0), np.sin(2 * np.pi * 20.0 * t)])
    # a constant torque has no power to share; a 20 Hz sine is above 10 Hz, not above 30 Hz
    assert power_above(x, Ts, 10.0) == pytest.approx([0.0, 1.0])
    assert power_above(x, Ts, 30.0) == pytest.approx([0.0, 0.0], abs=1e-12)


def test_in_compute_metrics_and_nonfinite():
    t, u = _torque_log()
    z = np.zeros_like(u)
    log = {'t': t, 'q': z, 'qd': z, 'Y': z, 'q_d': z, 'qd_d': z, 'u': u}
    m = compute_metrics(log, Ts, [100.0, 1.5, 100.0])
    assert m['du_rms_j2'] == pytest.approx(3.0) and m['power_above_j3'] == pytest.approx(1 / 3)
    assert m['power_cutoff'] == 10.0
    u[10, 0] = np.nan
    assert smoothness_metrics(t, u, Ts, 1.0)['du_rms'] == float('inf')
