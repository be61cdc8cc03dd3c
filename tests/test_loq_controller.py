"""LoqController: configuration, the law's wiring, baselines, start-up supervision."""

import numpy as np
import pytest
from sernn_ident.activation import Activation

from loq_controller.control_law import loq_control, loq_target
from loq_controller.controller import ControllerConfig, LoqController
from loq_controller.references import Reference


def _hold_reference(q0=(0.0, 0.0, 0.0)):
    return Reference.from_dict({'joints': [{'profile': 'hold'}] * 3}, list(q0))


def _sine_reference():
    return Reference.from_dict({'joints': [
        {'profile': 'sinusoid', 'amplitude': 0.2, 'frequency': 0.5}] * 3}, [0.0, 0.0, 0.0])


def _snapshot(rng):
    return {'A': np.eye(3) + 0.1 * rng.normal(size=(3, 3)),
            'B': 0.01 * np.eye(3) + 0.001 * rng.normal(size=(3, 3)),
            'C': 0.1 * rng.normal(size=(3, 3)),
            'E_o': 0.01 * rng.normal(size=(3, 1))}


# -- configuration -------------------------------------------------------------

@pytest.mark.parametrize('key, value, allowed', [
    ('mode', 'mpc', "'loq', 'pd', 'computed_torque'"),
    ('Q', [1.0, 0.0, 1.0], 'Q > 0'),
    ('R', -1.0, 'R >= 0'),
    ('rho', [1.0, 2.0], 'list of 3'),
    ('velocity_blend', 0.0, r'\(0, 1\]'),
    ('startup', 'yes', 'true or false'),
    ('b_min_singular_ratio', 1.0, r'\[0, 1\)'),
    ('bogus', 1, 'unknown parameter'),
])
def test_invalid_parameter_names_key_value_and_allowed(key, value, allowed):
    with pytest.raises(ValueError, match=key) as err:
        ControllerConfig.from_dict({key: value})
    assert repr(value) in str(err.value)
    assert pytest.importorskip('re').search(allowed, str(err.value))


def test_scalars_are_broadcast_and_presets_apply():
    cfg = ControllerConfig.from_dict({'rho': 5, 'R': 0})
    assert cfg.rho == [5.0, 5.0, 5.0] and cfg.R == [0.0, 0.0, 0.0]
    thesis = ControllerConfig.from_dict({'preset': 'thesis'})
    assert not thesis.startup and not thesis.supervisor and not thesis.clip_torque
    assert thesis.b_min_singular_ratio == 0.0 and thesis.reference_prediction == 'euler'
    with pytest.raises(ValueError, match='preset'):
        ControllerConfig.from_dict({'preset': 'fancy'})


def test_weights_change_at_run_time_and_bad_values_change_nothing():
    ctrl = LoqController(ControllerConfig.from_dict({}), _hold_reference())
    ctrl.set_weights(Q=2.0, rho=[1.0, 2.0, 3.0])
    np.testing.assert_allclose(np.diag(ctrl.Q), 2.0)
    np.testing.assert_allclose(ctrl.rho, [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match='R'):
        ctrl.set_weights(R=-1.0)
    np.testing.assert_allclose(np.diag(ctrl.R), 1e-6)


# -- the law's wiring ------------------------------------------------------------

def test_loq_mode_applies_the_law_with_linearly_observed_targets():
    """Pure law: U(k) = (R + B Q B^T)^-1 B Q r with v_d = ginv(qd_d(k+1)),
    p = ginv(Y(k+1)) by eq. 7.5, p_d = ginv(q_d(k+1))."""
    rng = np.random.default_rng(3)
    cfg = ControllerConfig.from_dict({'preset': 'thesis', 'reference_prediction': 'exact',
                                      'R': 0.0})
    ref = _sine_reference()
    ctrl = LoqController(cfg, ref)
    act = Activation(cfg.activation_a, cfg.activation_b)
    ydots = [rng.normal(size=3) * 0.3 for _ in range(3)]
    Y = np.zeros(3)
    Y_prev_pos = Y
    for k, ydot in enumerate(ydots):
        snap = _snapshot(rng)
        u = ctrl.compute(k, ydot, snap)
        Ts = cfg.Ts
        if k == 0:
            Y_next = Y + Ts * ydot
        else:
            Y = Y_prev_pos + 0.5 * Ts * (ydots[k - 1] + ydot)
            Y_next = Y_prev_pos + 0.5 * Ts * ydots[k - 1] + 1.5 * Ts * ydot
        Y_prev_pos = Y
        q_d_next, qd_d_next = ref((k + 1) * Ts)
        r = loq_target(snap['A'], snap['C'], snap['E_o'].ravel(), ydot, act.ginv(qd_d_next),
                       act.ginv(Y_next), act.ginv(q_d_next), np.asarray(cfg.rho))
        expected = loq_control(snap['B'], np.diag(cfg.Q), np.zeros((3, 3)), r)
        np.testing.assert_allclose(u, expected, rtol=1e-10, atol=1e-10)
        # R = 0: the model's v(k+1) meets the target exactly
        v_next = snap['A'].T @ ydot + snap['B'].T @ u + snap['C'].T @ snap['E_o'].ravel()
        np.testing.assert_allclose(
            v_next + np.asarray(cfg.rho) * (act.ginv(Y_next) - act.ginv(q_d_next)),
            act.ginv(qd_d_next), atol=1e-8)


def test_calls_must_come_in_sample_order():
    ctrl = LoqController(ControllerConfig.from_dict({}), _hold_reference())
    ctrl.compute(0, np.zeros(3), None)
    with pytest.raises(ValueError, match='k=2'):
        ctrl.compute(2, np.zeros(3), None)


def test_pd_mode_is_kp_e_plus_kd_edot():
    cfg = ControllerConfig.from_dict({'mode': 'pd', 'pd_kp': 100.0, 'pd_kd': 10.0,
                                      'q0': [0.1, 0.0, -0.1]})
    ctrl = LoqController(cfg, _hold_reference((0.0, 0.0, 0.0)))
    u = ctrl.compute(0, np.array([1.0, 0.0, -1.0]), None)
    # e = q_d - Y(0) = -q0, edot = -ydot
    np.testing.assert_allclose(u, 100.0 * np.array([-0.1, 0.0, 0.1]) - 10.0 * np.array(
        [1.0, 0.0, -1.0]))


class _DiagonalModel:
    def inertia(self, q):
        return np.diag([2.0, 3.0, 4.0])

    def nonlinear_effects(self, q, qd):
        return np.array([1.0, -2.0, 0.5])


def test_computed_torque_uses_the_model():
    cfg = ControllerConfig.from_dict({'mode': 'computed_torque', 'ct_kp': 0.0, 'ct_kd': 0.0})
    ctrl = LoqController(cfg, _hold_reference(), model=_DiagonalModel())
    np.testing.assert_allclose(ctrl.compute(0, np.zeros(3), None), [1.0, -2.0, 0.5])
    with pytest.raises(ValueError, match='model'):
        LoqController(cfg, _hold_reference())


# -- start-up and supervision ----------------------------------------------------

def test_startup_uses_the_safe_law_then_hands_over_blended():
    cfg = ControllerConfig.from_dict({'preset': 'puma3', 'startup_min_time': 0.05,
                                      'blend_time': 0.05, 'supervisor': False})
    ctrl = LoqController(cfg, _hold_reference())
    rng = np.random.default_rng(0)
    snap = _snapshot(rng)
    snap['E_o'] = np.zeros(3)
    alphas, phases = [], []
    for k in range(20):
        ctrl.compute(k, np.zeros(3), snap)
        alphas.append(ctrl.last['alpha'])
        phases.append(ctrl.last['phase'])
    assert phases[0] == 'startup' and alphas[0] == 0.0
    assert 'blend' in phases and phases[-1] == 'loq' and alphas[-1] == 1.0
    assert np.all(np.diff(alphas) >= 0)
    blend = [a for a, p in zip(alphas, phases) if p == 'blend']
    assert all(0.0 <= a < 1.0 for a in blend)


def test_supervisor_falls_back_on_implausible_torque():
    cfg = ControllerConfig.from_dict({'preset': 'puma3', 'startup': False,
                                      'supervisor_samples': 2, 'R': 0.0,
                                      'dither_amplitude': 0.0})
    ctrl = LoqController(cfg, _sine_reference())
    snap = {'A': np.eye(3), 'B': 1e-9 * np.eye(3), 'C': np.zeros((3, 3)), 'E_o': np.zeros(3)}
    for k in range(5):
        u = ctrl.compute(k, np.ones(3), snap)
        assert np.all(np.abs(u) <= np.asarray(cfg.torque_limit))
    assert ctrl.supervisor.phase == 'fallback' and ctrl.supervisor.fallback_count == 1
    np.testing.assert_allclose(u, np.clip(ctrl.last['u_safe'], -np.asarray(cfg.torque_limit),
                                          np.asarray(cfg.torque_limit)))


def test_no_snapshot_gives_a_finite_safe_torque():
    ctrl = LoqController(ControllerConfig.from_dict({}), _sine_reference())
    for k in range(3):
        assert np.all(np.isfinite(ctrl.compute(k, np.zeros(3), None)))
    assert ctrl.missing_snapshot_count == 3


def test_torque_rate_limit_and_clip():
    cfg = ControllerConfig.from_dict({'mode': 'pd', 'pd_kp': 1e5, 'torque_rate_limit': 100.0,
                                      'q0': [0.5, 0.5, 0.5]})
    ctrl = LoqController(cfg, _hold_reference())
    u0 = ctrl.compute(0, np.zeros(3), None)
    np.testing.assert_allclose(np.abs(u0), cfg.torque_limit)      # clipped
    u1 = ctrl.compute(1, np.zeros(3), None)
    assert np.all(np.abs(u1 - u0) <= 100.0 * cfg.Ts + 1e-12)


def test_dither_is_seeded():
    def torques(seed):
        cfg = ControllerConfig.from_dict({'mode': 'loq', 'dither_amplitude': 1.0,
                                          'dither_seed': seed})
        ctrl = LoqController(cfg, _hold_reference())
        return np.array([ctrl.compute(k, np.zeros(3), None) for k in range(5)])
    np.testing.assert_array_equal(torques(4), torques(4))
    assert not np.array_equal(torques(4), torques(5))
