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


def test_encoder_reading_replaces_the_integral_and_seeds_the_prediction():
    """position_source measured: Y(k) is the reading; Y(k+1) by eq. 7.5 from readings."""
    from loq_controller.position_estimate import PositionIntegrator
    Ts = 0.01
    integ = PositionIntegrator([0.0, 0.0], Ts)
    integ.update([1.0, 2.0], measured_position=[0.1, 0.2])
    np.testing.assert_array_equal(integ.position, [0.1, 0.2])
    integ.update([3.0, 4.0], measured_position=[0.15, 0.25])
    np.testing.assert_array_equal(integ.position, [0.15, 0.25])
    # Y(k+1) = Y(k-1) + Ts/2 ydot(k-1) + 3 Ts/2 ydot(k), Y(k-1) the previous reading
    expected = np.array([0.1, 0.2]) + 0.5 * Ts * np.array([1.0, 2.0]) \
        + 1.5 * Ts * np.array([3.0, 4.0])
    np.testing.assert_allclose(integ.predict(), expected, rtol=0, atol=1e-15)


def test_measured_position_source_needs_the_reading_and_the_sim_option():
    import pytest
    from loq_controller.controller import ControllerConfig, LoqController
    from loq_controller.references import Reference
    from sernn_experiment.scenario import load_scenario
    cfg = ControllerConfig.from_dict({'position_source': 'measured', 'mode': 'pd'})
    ctrl = LoqController(cfg, Reference.from_dict({'joints': [{'profile': 'hold'}] * 3},
                                                  cfg.q0))
    with pytest.raises(ValueError, match='needs the measured position'):
        ctrl.compute(0, np.zeros(3), None)
    scenario = load_scenario('thesis_7_4_2_encoders')
    with pytest.raises(ValueError, match='publish_position'):
        scenario.with_changes(sim={'publish_position': False})


def test_closed_loop_with_encoders_uses_the_readings():
    from sernn_experiment.closed_loop import run_scenario
    result = run_scenario('thesis_7_4_2_encoders', seed=2, duration=1.0)
    log = result.log
    # Y is the encoder reading: within a few std (1e-4 rad) of the true position
    assert np.max(np.abs(log['Y'] - log['q'])) < 1e-3
    assert result.metrics['dead_reckoning_floor'] < 2e-4
