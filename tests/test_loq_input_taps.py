"""The LOQ law with an identifier of tapped input/output delays (order_u, order_y > 1; issue 17).

The decision is the current torque u(k); the delayed taps d(k) are known and
enter the network's free response.  Checked against a hand-derived minimiser
and against the identifier's own prediction (sernn_ident.scaling).
"""

import numpy as np
import pytest

from loq_controller.controller import ControllerConfig, LoqController
from loq_controller.delay_compensation import delayed_ahead, predict_velocity
from loq_controller.references import Reference
from loq_controller.smooth_law import IdentifierObserver
from sernn_ident.activation import Activation
from sernn_ident.config import IdentifierConfig
from sernn_ident.guarded_step import GuardedIdentifier
from sernn_ident.network import build_network
from sernn_ident.scaling import shift_delayed, split_input_weights

TS = 0.01


def _reference(n):
    return Reference.from_dict({'joints': [
        {'profile': 'sinusoid', 'amplitude': 0.2, 'frequency': 0.5}] * n}, [0.0] * n)


def _pure_law(n, **extra):
    """The thesis law, R = 0, rho = 0, exact reference: U makes v(k+1) = ginv(qd_d(k+1))."""
    cfg = ControllerConfig.from_dict(dict(
        {'preset': 'thesis', 'n_joints': n, 'q0': [0.0] * n, 'torque_limit': [1e4] * n,
         'reference_prediction': 'exact', 'R': 0.0, 'rho': 0.0, 'Ts': TS,
         'pd_kp': 0.0, 'pd_kd': 0.0, 'dither_amplitude': 0.0}, **extra))
    return cfg, LoqController(cfg, _reference(n))


def test_linear_plant_with_a_second_torque_tap_gives_the_hand_minimiser():
    """ginv(y(k+1)) = a y(k) + b0 u(k) + b1 u(k-1):
    u(k) = (ginv(qd_d(k+1)) - a y(k) - b1 u(k-1)) / b0.

    An order-1 reading (B taken as [b0] only, or [b0 + b1]) gives another torque.
    """
    a, b0, b1, u_prev, y = 0.95, 0.004, 0.0025, 30.0, 0.12
    snap = {'A': [[a]], 'B': [[b0], [b1]], 'C': [[0.3]], 'E_o': [[0.0]],
            'input_orders': [[2.0], [1.0]], 'delayed_input': [[u_prev]]}
    cfg, ctrl = _pure_law(1)
    u = ctrl.compute(0, [y], snap)[0]
    act = Activation(cfg.activation_a, cfg.activation_b)
    _, qd_d_next = _reference(1)(TS)
    expected = (act.ginv(qd_d_next[0]) - a * y - b1 * u_prev) / b0
    assert u == pytest.approx(expected, rel=1e-12)
    assert abs(expected - (act.ginv(qd_d_next[0]) - a * y) / b0) > 10.0


def _tapped_identifier(order_u, order_y, scaling='none', seed=4):
    """A single-layer SERNN with taps, stepped on a random record; its last snapshot."""
    n = 3
    over = dict(order_u=order_u, order_y=order_y, scaling=scaling, network='single_layer')
    if scaling == 'declared':
        over.update(output_range=[[-2.0, 2.0]] * n, input_range=[[-50.0, 80.0]] * n)
    cfg = IdentifierConfig.from_dict(over)
    rng = np.random.default_rng(seed)
    net = build_network(n, n, config=cfg, initial_weights=None)
    ident = GuardedIdentifier(net, 1e6, 1e12)
    # weights of a stable, input-dependent model (the record then trains them a little)
    inner = net.net
    W = {'A': 0.5 * np.eye(n) + 0.05 * rng.normal(size=(n, n)),
         'B': 0.2 * rng.normal(size=(inner.M, n)),
         'C': 0.05 * rng.normal(size=(n, n))}
    inner._output.set_weights(W)
    u = None
    for _ in range(6):
        y = 0.3 * rng.normal(size=n)
        ident.step(y, u)
        u = 20.0 * rng.normal(size=n)
    ident.step(0.3 * rng.normal(size=n), u)
    return net, ident, rng


@pytest.mark.parametrize('order_u, order_y, scaling', [
    (2, 1, 'none'), (3, 1, 'none'), (2, 2, 'none'), (3, 2, 'declared')])
def test_law_torque_makes_the_identifiers_own_prediction_hit_the_reference(
        order_u, order_y, scaling):
    """R = 0, rho = 0: the identifier's yhat(k+1) for the law's u(k) is qd_d(k+1).

    The snapshot carries the taps; the identifier forms its input itself, so a
    wrong split of B or a wrong d(k) misses the reference.
    """
    net, ident, rng = _tapped_identifier(order_u, order_y, scaling)
    snap = ident.snapshot()
    assert np.asarray(snap['B']).shape[0] == 3 * order_u + 3 * (order_y - 1)
    _, ctrl = _pure_law(3)
    y_k = net._y
    u = ctrl.compute(0, y_k, snap)
    yhat = net.predict(u)
    np.testing.assert_allclose(yhat, _reference(3)(TS)[1], atol=1e-9)


def test_delay_compensation_predicts_as_the_identifier_and_shifts_its_taps():
    net, ident, rng = _tapped_identifier(3, 2, 'declared')
    snap = ident.snapshot()
    act = Activation(net.cfg.activation_a, net.cfg.activation_b)
    y_k, u = net._y.copy(), 15.0 * rng.normal(size=3)
    predicted = predict_velocity(snap, y_k, u, act)
    d_next = delayed_ahead(snap, y_k, u)
    np.testing.assert_allclose(predicted, net.predict(u), atol=1e-12)
    net.update(0.2 * rng.normal(size=3))
    np.testing.assert_allclose(d_next, net.input_taps()['delayed_input'], atol=1e-12)


def test_shift_delayed_by_hand():
    # M = 2, P = 1, n_u = 3, n_y = 3: d = [u(k-1), u(k-2), y(k-1), y(k-2)]
    d = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    out = shift_delayed(d, [7.0, 8.0], [9.0], (3, 3))
    np.testing.assert_array_equal(out, [7.0, 8.0, 1.0, 2.0, 9.0, 5.0])
    B = np.arange(16.0).reshape(8, 2)
    B_u, B_d = split_input_weights(B, 2)
    np.testing.assert_array_equal(B_u, B[:2])
    np.testing.assert_array_equal(B_d, B[2:])


def test_observer_adds_the_free_response_of_the_taps():
    """yhat_o(k) = g(A^T xhat(k-1) + B_u^T U(k-1) + C^T E_o(k-1) + B_d^T d(k-1))."""
    act = Activation(1.0, 3.0)
    K = 0.5
    obs = IdentifierObserver(K, act)
    A, B_u, C = np.array([[0.9]]), np.array([[0.02]]), np.array([[0.1]])
    E, free = np.array([0.01]), np.array([0.3])
    obs.estimate(np.array([0.2]), A, B_u, C, E, free=free)
    obs.applied(np.array([5.0]))
    xhat, _ = obs.estimate(np.array([0.5]), A, B_u, C, E, free=free)
    yhat = act.g(0.9 * 0.2 + 0.02 * 5.0 + 0.1 * 0.01 + 0.3)
    assert xhat[0] == pytest.approx(yhat + K * (0.5 - yhat), rel=1e-12)


def test_tapped_initial_weights_start_as_the_order_one_network():
    from sernn_ident.weights import initial_weights
    one = initial_weights('random', 3, seed=7, scale=0.1)
    tapped = initial_weights('random', 3, seed=7, scale=0.1, n_delayed=6)
    np.testing.assert_array_equal(tapped['B'][:3], one['B'])
    np.testing.assert_array_equal(tapped['B'][3:], 0.0)
    np.testing.assert_array_equal(tapped['C'], one['C'])


def test_closed_loop_runs_a_tapped_identifier_and_its_input_signal_option():
    """In process: order_u 2 / order_y 2 run; ``input_signal: commanded`` is the command
    (equal to the applied torque without the actuator model, not with it)."""
    from sernn_experiment.closed_loop import run_scenario
    from sernn_experiment.sweep_catalogue import ACTUATOR

    def torques(sim=None, signal='applied'):
        return run_scenario('thesis_7_4_1', seed=2, duration=0.6, sim=sim, identifier={
            'overrides': {'order_u': 2, 'order_y': 2}, 'input_signal': signal}).log['u']

    plain = torques()
    assert np.isfinite(plain).all()
    np.testing.assert_array_equal(torques(signal='commanded'), plain)
    assert not np.array_equal(torques(ACTUATOR, 'commanded'), torques(ACTUATOR))


def test_input_signal_is_checked_and_refused_for_the_nodes():
    from sernn_experiment.node_params import identifier_parameters
    from sernn_experiment.scenario import load_scenario
    with pytest.raises(ValueError, match='input_signal'):
        load_scenario('thesis_7_4_1').with_changes(identifier={'input_signal': 'measured'})
    sc = load_scenario('thesis_7_4_1').with_changes(identifier={'input_signal': 'commanded'})
    with pytest.raises(ValueError, match='input_signal'):
        identifier_parameters(sc)


def test_snapshot_check_takes_the_taps_blocks_and_rejects_wrong_ones():
    from sernn_node_common.message_checks import snapshot_problem
    from sernn_node_common.weight_snapshot import encode_snapshot
    net, ident, _ = _tapped_identifier(3, 2)          # B: 3 * 3 + 3 * 1 = 12 rows
    good = ident.snapshot()
    snap, cause = snapshot_problem(encode_snapshot(5, 0, good), 3, 3)
    assert cause is None and snap['B'].shape == (12, 3)
    np.testing.assert_array_equal(snap['delayed_input'].ravel(), good['delayed_input'])

    def cause_of(**change):
        blocks = {k: v for k, v in dict(good, **change).items() if v is not None}
        return snapshot_problem(encode_snapshot(5, 0, blocks), 3, 3)[1]
    assert cause_of(input_orders=np.array([2.0, 2.0])) == 'block_shape'    # B has 12 rows
    assert cause_of(input_orders=np.array([3.0, 0.0])) == 'bound_orders'
    assert cause_of(delayed_input=None) == 'missing_block'
    assert cause_of(input_orders=None, delayed_input=None) == 'block_shape'  # order-1 B: 3 rows
