"""The LOQ law over a horizon (loq_controller.horizon_law), against the one-sample law and
an independent evaluation of its cost."""

import numpy as np
import pytest

from loq_controller.control_law import loq_control, loq_target
from loq_controller.controller import PRESETS, ControllerConfig
from loq_controller.horizon_law import horizon_control
from loq_controller.smooth_law import increment_weight, loq_control_smooth
from sernn_ident.activation import Activation

ACT = Activation(1.0, 3.0)
TS = 0.01


def _problem(seed, N, P=3):
    rng = np.random.default_rng(seed)
    return dict(
        A=np.eye(P) + 0.1 * rng.standard_normal((P, P)),
        B=rng.standard_normal((P, P)),
        C=0.1 * rng.standard_normal((P, P)),
        E=0.05 * rng.standard_normal(P),
        x0=0.3 * rng.standard_normal(P),
        Y1=0.2 * rng.standard_normal(P),
        v_d=ACT.ginv(0.3 * rng.standard_normal((N, P))),
        p_d=0.2 * rng.standard_normal((N, P)),
        u_prev=rng.standard_normal(P),
        free=0.05 * rng.standard_normal(P),
        rho=np.diag(rng.uniform(5.0, 20.0, P)), Q=np.diag(rng.uniform(0.5, 2.0, P)),
        R=np.diag(rng.uniform(0.0, 1e-5, P)))


@pytest.mark.parametrize('s', [0.0, 0.7])
def test_one_sample_horizon_is_the_one_sample_law(s):
    p = _problem(1, 1)
    S = increment_weight([s] * 3, p['B'], p['Q'])
    p_d = ACT.ginv(p['p_d'])
    u = horizon_control(p['A'], p['B'], np.zeros(3), p['x0'], p['Y1'], p['v_d'], p_d, p['rho'],
                        p['Q'], p['R'], S, p['u_prev'], TS, ACT, 'ginv', first=p['C'].T @ p['E'])
    r = loq_target(p['A'], p['C'], p['E'], p['x0'], p['v_d'][0], ACT.ginv(p['Y1']), p_d[0],
                   p['rho'])
    np.testing.assert_allclose(u, loq_control_smooth(p['B'], p['Q'], p['R'], S, r, p['u_prev']),
                               rtol=1e-9, atol=1e-9)


def test_without_a_torque_change_weight_the_horizon_gives_the_dead_beat_torque():
    """R = S = 0: every s(k+i) can be zeroed, so U_0 zeroes s(k+1) as the law (7.4) does."""
    p = _problem(2, 6)
    zero = np.zeros((3, 3))
    u = horizon_control(p['A'], p['B'], np.zeros(3), p['x0'], p['Y1'], p['v_d'], p['p_d'],
                        p['rho'], p['Q'], zero, zero, p['u_prev'], TS, ACT, 'linear',
                        first=p['C'].T @ p['E'])
    r = loq_target(p['A'], p['C'], p['E'], p['x0'], p['v_d'][0], p['Y1'], p['p_d'][0], p['rho'])
    np.testing.assert_allclose(u, loq_control(p['B'], p['Q'], zero, r), rtol=1e-7)


def _cost(plan, p, S, N, observation):
    """J_N by stepping the linearised model (the module docstring), independently."""
    U = plan.reshape(N, len(p['u_prev']))
    v0 = ACT.ginv(p['x0'])
    D = ACT.g_prime(v0)
    if observation == 'ginv':
        p1 = ACT.ginv(p['Y1'])
        slope = 1.0 / ACT.g_prime(p1)
    v = p['A'].T @ p['x0'] + p['B'].T @ U[0] + p['C'].T @ p['E'] + p['free']
    Y, prev, J = p['Y1'].copy(), p['u_prev'], 0.0
    for i in range(N):
        if observation == 'ginv':
            pos = p1 + slope * (Y - p['Y1'])
        else:       # linearised: ginv's slope at 0, d ginv / dy = 1 / g'(0)
            pos = Y / ACT.g_prime(0.0) if observation == 'linearised' else Y
        e = (v - p['v_d'][i]) + p['rho'] @ (pos - p['p_d'][i])
        du = U[i] - prev
        J += e @ p['Q'] @ e + U[i] @ p['R'] @ U[i] + du @ S @ du
        prev = U[i]
        x = p['x0'] + D * (v - v0)          # ydot(k+i+1) on g linearised at ydot(k)
        Y = Y + TS * x
        if i < N - 1:
            v = p['A'].T @ x + p['B'].T @ U[i + 1] + p['free']
    return J


@pytest.mark.parametrize('observation, joints', [('linear', 3), ('linearised', 3),
                                                 ('ginv', 3), ('ginv', 2), ('ginv', 7)])
def test_the_first_torque_is_that_of_the_plan_minimising_the_horizon_cost(observation, joints):
    from scipy.optimize import minimize
    N = 4
    p = _problem(3, N, joints)
    S = increment_weight(np.linspace(0.3, 2.0, joints), p['B'], p['Q'])
    u = horizon_control(p['A'], p['B'], p['free'], p['x0'], p['Y1'], p['v_d'], p['p_d'],
                        p['rho'], p['Q'], p['R'], S, p['u_prev'], TS, ACT, observation,
                        first=p['C'].T @ p['E'])
    best = minimize(_cost, np.zeros(joints * N), args=(p, S, N, observation), method='BFGS',
                    options={'gtol': 1e-10})
    np.testing.assert_allclose(u, best.x[:joints], rtol=1e-5, atol=1e-5)


def test_horizon_is_validated_and_the_thesis_keeps_one_sample():
    assert PRESETS['thesis']['horizon'] == 1
    assert ControllerConfig().horizon == 1
    with pytest.raises(ValueError, match='horizon'):
        ControllerConfig(horizon=0)


def test_the_horizon_spreads_the_torque_changes_in_the_closed_loop():
    """Thesis 7.4.2 (noise, payload), in process, seed 1, both on weights low-passed over
    50 ms: the plan over 10 samples with the torque-change weight changes the torque of
    joints 2 and 3 less per sample than the one-sample law (seed 1: 20 / 1.0 against
    31 / 1.6 N m; sweep medians in docs/results/chatter.md) and stays bounded."""
    from sernn_experiment.closed_loop import run_scenario
    filtered = {'weight_filter_time': 0.05}
    one = run_scenario('thesis_7_4_2', seed=1, duration=10, controller=filtered).metrics
    plan = run_scenario('thesis_7_4_2', seed=1, duration=10,
                        controller=dict(filtered, horizon=10, increment_weight=0.1)).metrics
    assert not one['diverged'] and not plan['diverged']
    for j in (2, 3):
        assert plan[f'du_rms_j{j}'] < 0.8 * one[f'du_rms_j{j}']
        assert plan[f'power_above_j{j}'] < one[f'power_above_j{j}']
    assert plan['rms_true_position'] < 1.5 * one['rms_true_position']
