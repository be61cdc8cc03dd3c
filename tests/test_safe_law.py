"""The safe law behind an actuator's rate limit (issue 17): bounded proportional term,
rejoin path."""

import math

import numpy as np
import pytest

from loq_controller.baselines import PDController
from loq_controller.controller import ControllerConfig, LoqController
from loq_controller.references import Reference
from loq_controller.rejoin import RejoinReference
from sernn_experiment.closed_loop import run_scenario
from sernn_experiment.sweep_catalogue import ACTUATOR, PD_SOFT_J3

TS = 0.01


def test_the_rejoin_path_is_the_critically_damped_response():
    # q_d = 1 held, start at rest at 0: e(t) = (1 + w t) exp(-w t) (continuous solution)
    f = 0.5
    w = 2 * math.pi * f
    path = RejoinReference(f, TS)
    path.start(np.zeros(1), np.zeros(1))
    q = []
    for _ in range(400):
        q_r, _ = path.step(np.ones(1), np.zeros(1), np.zeros(1))
        q.append(q_r[0])
    t = TS * np.arange(400)
    exact = 1.0 - (1.0 + w * t) * np.exp(-w * t)
    # explicit in the velocity: first order in w Ts = 0.031
    assert np.max(np.abs(np.array(q) - exact)) < 0.02
    assert np.all(np.diff(q) >= 0.0) and max(q) <= 1.0     # no overshoot


def test_a_path_started_on_the_reference_stays_on_it():
    # started at (q_d(0), qd_d(0)) with the reference's acceleration fed forward, the path
    # is the reference up to the integration error (a wrong feed-forward or sign is not)
    f_ref = 0.5
    ref = Reference.from_dict({'joints': [{'profile': 'sinusoid', 'amplitude': 0.5,
                                           'frequency': f_ref}]}, [0.0])
    path = RejoinReference(0.5, TS)
    q_d, qd_d = ref(0.0)
    path.start(q_d, qd_d)
    worst = 0.0
    for k in range(300):
        q_d, qd_d = ref(k * TS)
        _, qd_next = ref((k + 1) * TS)
        q_r, _ = path.step(q_d, qd_d, (qd_next - qd_d) / TS)
        worst = max(worst, abs(q_r[0] - q_d[0]))
    assert worst < 1e-3           # of an amplitude of 0.5 rad


def test_the_bounded_pd_clips_only_its_proportional_term():
    pd = PDController([100.0], [10.0], [0.0], TS, position_torque_bound=[30.0])
    # e = 1 rad: Kp e = 100 -> 30; the damping term 10 (0 - 2) = -20 is kept
    np.testing.assert_allclose(pd.compute(np.ones(1), np.zeros(1), np.zeros(1),
                                          np.full(1, 2.0)), [10.0])
    # inside the bound it is the PD
    np.testing.assert_allclose(pd.compute(np.full(1, 0.1), np.zeros(1), np.zeros(1),
                                          np.zeros(1)), [10.0])


def _sine_reference():
    return Reference.from_dict({'joints': [
        {'profile': 'sinusoid', 'amplitude': 0.2, 'frequency': 0.5}] * 3}, [0.0, 0.0, 0.0])


def test_the_safe_law_starts_its_path_where_the_arm_is():
    cfg = ControllerConfig.from_dict({'mode': 'pd', 'safe_rejoin_bandwidth': 0.5,
                                      'q0': [0.1, -0.2, 0.3]})
    ctrl = LoqController(cfg, _sine_reference())
    ydot = np.array([0.5, 0.0, -0.5])
    u = ctrl.compute(0, ydot, None)
    # the path starts at (Y(0), ydot(0)): no error, no torque (the plain PD would give
    # kp (0 - q0) - kd ydot here)
    np.testing.assert_allclose(ctrl.last['q_rejoin'], ctrl.last['Y'])
    np.testing.assert_allclose(ctrl.last['qd_rejoin'], ydot)
    np.testing.assert_allclose(u, 0.0, atol=1e-12)


def test_each_fallback_restarts_the_path_at_the_arm_without_a_bump():
    cfg = ControllerConfig.from_dict({'preset': 'puma3', 'startup': False,
                                      'supervisor_samples': 2, 'R': 0.0,
                                      'dither_amplitude': 0.0, 'safe_rejoin_bandwidth': 0.5})
    ctrl = LoqController(cfg, _sine_reference())
    snap = {'A': np.eye(3), 'B': 1e-9 * np.eye(3), 'C': np.zeros((3, 3)), 'E_o': np.zeros(3)}
    ydot = np.ones(3)
    u_before = None
    for k in range(5):
        u = ctrl.compute(k, ydot, snap)
        if ctrl.supervisor.fallback_count:
            break
        u_before = u
    assert ctrl.supervisor.phase == 'fallback' and u_before is not None
    # the path starts at the arm's velocity, offset in position so that the PD's torque is
    # the last command: Kp (q_r - Y) = U(k-1), Kd (v_r - ydot) = 0
    np.testing.assert_allclose(ctrl.last['qd_rejoin'], ydot)
    np.testing.assert_allclose(ctrl.last['q_rejoin'] - ctrl.last['Y'],
                               u_before / np.asarray(cfg.pd_kp))
    np.testing.assert_allclose(ctrl.last['u_safe'], u_before)
    # the next sample is on the path, no longer at its start
    ctrl.compute(k + 1, ydot, snap)
    assert not np.allclose(ctrl.last['qd_rejoin'], ydot)


@pytest.mark.parametrize('key, value', [('safe_position_torque', 1.5),
                                        ('safe_rejoin_bandwidth', -1.0)])
def test_bad_values_name_the_parameter(key, value):
    with pytest.raises(ValueError, match=key):
        ControllerConfig.from_dict({key: value})


#: 7.4.1's sinusoids without their onset: the arm at rest, the reference at full speed
SINES_AT_SPEED = {'name': 'sines_at_speed', 'joints': [
    {'profile': 'sinusoid', 'amplitude': 0.5, 'frequency': 0.5, 'onset': 0.0},
    {'profile': 'sinusoid', 'amplitude': 0.6, 'frequency': 0.53, 'onset': 0.0},
    {'profile': 'sinusoid', 'amplitude': 0.4, 'frequency': 0.75, 'onset': 0.0}]}


@pytest.mark.parametrize('safe, holds', [
    ({}, False),
    ({'safe_position_torque': 0.7, 'safe_rejoin_bandwidth': 0.5}, True),
])
def test_behind_the_rate_limit_only_the_bounded_law_catches_a_moving_reference(safe, holds):
    # PD gains that hold behind the 20 Hz actuator at small errors (pd_soft3); from a
    # 2 rad/s start the plain law goes bang-bang at joint 1's limit and cycles with growing
    # amplitude through the rate limit; the bounded law with its rejoin path tracks
    ctrl = dict(PD_SOFT_J3, preset='puma3', mode='pd', **safe)
    m = run_scenario('thesis_7_4_1', seed=1, controller=ctrl, reference=SINES_AT_SPEED,
                     duration=6.0, sim=dict(ACTUATOR)).metrics
    if holds:
        assert not m['diverged'] and m['rms_true_position'] < 0.1
    else:
        assert m['diverged'] or m['rms_true_position'] > 0.5
