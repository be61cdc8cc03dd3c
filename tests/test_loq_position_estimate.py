"""Position from measured velocity: eq. 2.48 (trapezoid) and 7.5 (prediction)."""

import numpy as np
import pytest

from loq_controller.position_estimate import PositionIntegrator, predict_next, trapezoid_step


def test_hand_computed_case():
    # Ts = 0.1, Y(0) = 1, ydot = 0, 2, 4, 2
    integ = PositionIntegrator([1.0], 0.1)
    assert integ.update([0.0])[0] == pytest.approx(1.0)
    # Y(1) = 1 + 0.05 (0 + 2) = 1.1
    assert integ.update([2.0])[0] == pytest.approx(1.1)
    # Y(2) = 1.1 + 0.05 (2 + 4) = 1.4 ; Y(3) predicted = Y(1) + 0.05*2 + 0.15*4 = 1.8
    assert integ.update([4.0])[0] == pytest.approx(1.4)
    assert integ.predict()[0] == pytest.approx(1.8)
    # Y(3) = 1.4 + 0.05 (4 + 2) = 1.7
    assert integ.update([2.0])[0] == pytest.approx(1.7)


def test_prediction_equals_position_plus_Ts_velocity():
    rng = np.random.default_rng(0)
    Yp, yp, y = rng.normal(size=(3, 3))
    Ts = 0.01
    # (7.5): Y(k+1) = Y(k) + Ts ydot(k) with Y(k) from (2.48)
    np.testing.assert_allclose(predict_next(Yp, yp, y, Ts),
                               trapezoid_step(Yp, yp, y, Ts) + Ts * y, atol=1e-15)


def test_trapezoid_is_exact_for_linear_velocity():
    Ts = 0.01
    t = np.arange(0, 1.0 + Ts / 2, Ts)
    qd = 0.3 + 2.0 * t                      # q = 0.3 t + t^2
    integ = PositionIntegrator([0.0], Ts)
    for v in qd:
        Y = integ.update([v])
    assert Y[0] == pytest.approx(0.3 * t[-1] + t[-1] ** 2, abs=1e-12)


def test_predict_before_update_is_an_error():
    with pytest.raises(RuntimeError):
        PositionIntegrator([0.0], 0.01).predict()
