"""SERNN / conventional networks: step API, indexing, linearisations, snapshots, config."""

import numpy as np
import pytest

from sernn_ident.activation import Activation
from sernn_ident.config import IdentifierConfig, load_preset
from sernn_ident.network import (ConventionalRNN, NeuronLayer, SingleLayerSERNN, TwoLayerSERNN,
                                 build_network)


def _cfg(**kw):
    base = dict(estimator='srls', forgetting='constant', cff=1.0, reset_period=0, p0=1e4)
    base.update(kw)
    return IdentifierConfig(**base)


def test_activation_inverse_and_clip_count():
    act = Activation(a=1.5, b=2.0)
    v = np.linspace(-3, 3, 13)
    np.testing.assert_allclose(act.ginv(act.g(v)), v, rtol=1e-9)
    h = 1e-6
    np.testing.assert_allclose(act.g_prime(v), (act.g(v + h) - act.g(v - h)) / (2 * h), rtol=1e-7)
    out = act.ginv(np.array([2.0, -5.0, np.nan, 0.0]))
    assert np.all(np.isfinite(out)) and act.clip_count == 3


def test_single_layer_learns_a_representable_plant_with_correct_indexing():
    # y(k) = g(0.5 y(k-1) + 0.8 u(k-1)) is exactly the single-layer SERNN with C = 0
    cfg = _cfg()
    act = Activation(cfg.activation_a, cfg.activation_b)
    rng = np.random.default_rng(0)
    u = rng.uniform(-1, 1, size=(200, 1))
    y = np.zeros((200, 1))
    for k in range(1, 200):
        y[k] = act.g(0.5 * y[k - 1] + 0.8 * u[k - 1])
    net = SingleLayerSERNN(1, 1, cfg, initial_weights={'A': [[0.0]], 'B': [[0.0]],
                                                       'C': [[0.0]]})
    assert net.sample_count == 0
    preds = [net.step(y[k], u[k]) for k in range(199)]
    w = net.weights
    assert set(w) == {'A', 'B', 'C'} and w['A'].shape == (1, 1) and w['B'].shape == (1, 1)
    assert w['A'][0, 0] == pytest.approx(0.5, abs=1e-4)
    assert w['B'][0, 0] == pytest.approx(0.8, abs=1e-4)
    # yhat(k+1) from step k predicts y(k+1)
    np.testing.assert_allclose(preds[-1], y[199], atol=1e-5)
    assert np.max(np.abs(net.prediction_error)) < 1e-4
    assert net.sample_count == 199


def test_first_sample_only_fills_state():
    net = SingleLayerSERNN(2, 1, _cfg(), initial_weights='III')
    w0 = net.weights
    net.update([0.1, 0.2])
    for k, v in net.weights.items():
        np.testing.assert_array_equal(v, w0[k])
    np.testing.assert_array_equal(net.prediction_error, [0.0, 0.0])
    yhat = net.predict([0.3])
    assert yhat.shape == (2,)


def test_weight_shapes_and_any_sizes():
    P, M = 3, 2
    for N in (1, 3, 5):
        net = TwoLayerSERNN(P, M, _cfg(n_hidden=N), initial_weights=np.random.default_rng(N))
        w = net.weights
        assert w['W_h'].shape == (M + 2 * N, N)
        assert w['A'].shape == (P, P) and w['B'].shape == (N, P) and w['C'].shape == (P, P)
        assert w['D'].shape == (N, P) and w['E'].shape == (M, P) and w['F'].shape == (N, P)
        rng = np.random.default_rng(0)
        for _ in range(40):
            out = net.step(0.3 * rng.uniform(-1, 1, P), rng.uniform(-1, 1, M))
        assert out.shape == (P,) and np.all(np.isfinite(out))
        assert net.forgetting['hidden'].shape == (N,)
        assert net.covariance_trace['output'].shape == (P,)
    conv = ConventionalRNN(P, M, _cfg(network='conventional'), initial_weights='II')
    assert conv.weights['W_h'].shape == (M + P + 1, P) and conv.weights['bias'].shape == (1, P)
    assert build_network(P, M, _cfg(network='single_layer')).__class__ is SingleLayerSERNN


def test_two_layer_teaching_signal_makes_output_layer_exact():
    # N = P and the solve is exact: replacing Y_h(k-1) by S(k) reproduces ginv(y(k))
    net = TwoLayerSERNN(2, 1, _cfg(), initial_weights='III')
    rng = np.random.default_rng(1)
    for _ in range(10):
        net.step(0.3 * rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 1))
    x_o = net._x_o.copy()
    y = 0.2 * rng.uniform(-1, 1, 2)
    net.update(y)
    N, P = net.N, net.P
    x_star = x_o.copy()
    x_star[P:P + N] = net.teaching_signal
    if np.all(np.abs(net.teaching_signal) < net.cfg.teaching_clip * net.act.b):
        np.testing.assert_allclose(net._output.net_input(x_star), net.act.ginv(y), atol=1e-8)


def test_taylor_and_linear_observation_agree_to_first_order():
    cfg_l = _cfg(p0=1e8)
    cfg_t = _cfg(p0=1e8, linearisation='taylor')
    act = Activation(cfg_l.activation_a, cfg_l.activation_b)
    x = np.array([0.4, -0.3, 0.2])
    w0 = np.array([[0.3], [0.2], [-0.1]])
    diffs = []
    for delta in (1e-2, 1e-3):
        steps = []
        for cfg in (cfg_l, cfg_t):
            layer = NeuronLayer({'W': 3}, 1, cfg, act)
            layer.set_weights({'W': w0})
            target = act.g(x @ w0[:, 0]) + delta
            layer.train(x, np.array([target]))
            steps.append(layer.est.W[0] - w0[:, 0])
        # both steps are O(delta); their difference is O(delta^2)
        assert np.linalg.norm(steps[0]) == pytest.approx(np.linalg.norm(steps[1]), rel=20 * delta)
        diffs.append(np.linalg.norm(steps[0] - steps[1]))
    assert diffs[1] < diffs[0] / 50


def test_state_dict_recovers_exactly():
    for cls, cfg in ((SingleLayerSERNN, _cfg()), (TwoLayerSERNN, load_preset('thesis_proposed')),
                     (ConventionalRNN, load_preset('thesis_conventional'))):
        net = cls(2, 2, cfg, initial_weights=np.random.default_rng(2))
        rng = np.random.default_rng(3)
        data = [(0.3 * rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2)) for _ in range(60)]
        with np.errstate(all='ignore'):
            for y, u in data[:30]:
                net.step(y, u)
            snap = net.state_dict()
            a = [net.step(y, u) for y, u in data[30:]]
            net.load_state_dict(snap)
            b = [net.step(y, u) for y, u in data[30:]]
        np.testing.assert_array_equal(np.array(a), np.array(b))


def test_non_finite_measurement_is_rejected():
    net = SingleLayerSERNN(1, 1, _cfg())
    with pytest.raises(ValueError, match='y must be finite'):
        net.update([np.nan])
    with pytest.raises(ValueError, match='u must have 1 entries'):
        net.predict([1.0, 2.0])


def test_averaged_forgetting_reads_extra_signals():
    cfg = _cfg(forgetting='variable', vff_signal='averaged', vff_eps=0.0, cff=0.98)
    net = SingleLayerSERNN(1, 1, cfg)
    net.update([0.2], y_nn=[0.1], y_des=[0.3], u=[1.0])
    net.predict([1.0])
    net.update([0.4], y_nn=[0.2], y_des=[0.6], u=[1.0])
    # x = (s(k) u(k-1)) / (s(k-1) u(k)) = 1.2 / 0.6 = 2 -> gamma = max(0.7, 5/9)
    assert net.forgetting['output'][0] == pytest.approx(0.7)
    net.predict([1.0])
    net.update([0.4], y_nn=[0.4], y_des=[0.4], u=[1.0])
    # x = 1.2 / 1.2 = 1 -> gamma = 5 / 6
    assert net.forgetting['output'][0] == pytest.approx(5 / 6)


def test_config_validation_names_key_value_and_allowed():
    with pytest.raises(ValueError, match=r"'estimator' = 'foo'.*'srls', 'mrls'"):
        IdentifierConfig.from_dict({'estimator': 'foo'})
    with pytest.raises(ValueError, match=r"'cff' = 1\.5.*\(0, 1\]"):
        IdentifierConfig.from_dict({'cff': 1.5})
    with pytest.raises(ValueError, match=r"'reset_period' = -1"):
        IdentifierConfig.from_dict({'reset_period': -1})
    with pytest.raises(ValueError, match=r"gamma_typo=0\.9.*unknown option"):
        IdentifierConfig.from_dict({'gamma_typo': 0.9})


@pytest.mark.parametrize('name', ['thesis_proposed', 'thesis_conventional', 'recommended'])
def test_presets_load(name):
    cfg = load_preset(name)
    assert isinstance(cfg, IdentifierConfig)
    if name.startswith('thesis'):
        assert cfg.reset_period == 35 and cfg.trace_max is None and cfg.mrls_scale == 1.0
