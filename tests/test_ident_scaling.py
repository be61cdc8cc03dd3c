"""Signal scaling and tapped delays (sernn_ident.scaling): maps, warm-up, invariance, identity."""

import numpy as np
import pytest

from sernn_ident.config import IdentifierConfig, load_preset
from sernn_ident.network import TwoLayerSERNN, build_network
from sernn_ident.online import nrmse, run_online
from sernn_ident.scaling import (ScaledIdentifier, SignalScaling, declared_range, robust_range,
                                 snapshot_scales)
from sernn_ident.suite_systems import SYSTEMS


def test_robust_range_by_hand():
    x = np.arange(101.0)[:, None]                # median 50, p2 = 2, p98 = 98
    offset, scale = robust_range(x, target=2.0)
    assert offset[0] == 50.0 and scale[0] == pytest.approx(48.0 / 2.0)
    skew = np.r_[np.zeros(99), 10.0, 20.0][:, None]   # p2 = p98 = median = 0: MAD 0 too
    assert robust_range(skew)[1][0] == 1.0
    const = np.full((10, 2), 7.0)
    const[:, 1] = 0.0
    off, sc = robust_range(const)
    assert off.tolist() == [7.0, 0.0] and sc.tolist() == [7.0, 1.0]


def test_declared_range_maps_onto_plus_minus_target():
    offset, scale = declared_range([[3.0, 10.0], [-1.0, 1.0]], 2, target=1.0)
    assert offset.tolist() == [6.5, 0.0] and scale.tolist() == [3.5, 1.0]
    with pytest.raises(ValueError, match='2 ranges for 1 output'):
        declared_range([[0, 1], [0, 1]], 1)
    with pytest.raises(ValueError, match='output_range'):
        IdentifierConfig(scaling='declared', output_range=[[1.0, 1.0]])


def test_unit_scales_are_bit_identical_to_the_bare_network():
    u, y = SYSTEMS['plant1'](0, 400)
    base = load_preset('recommended').replace(scaling='none')
    bare = run_online(build_network(1, 1, base, np.random.default_rng(3)), u, y)
    unit = base.replace(scaling='declared', scaling_target=1.0, output_range=[[-1.0, 1.0]],
                        input_range=[[-1.0, 1.0]])
    net = build_network(1, 1, unit, np.random.default_rng(3))
    assert isinstance(net, ScaledIdentifier)
    wrapped = run_online(net, u, y)
    assert np.array_equal(bare['yhat'], wrapped['yhat'], equal_nan=True)
    assert np.array_equal(bare['trace']['output'], wrapped['trace']['output'], equal_nan=True)
    ref = build_network(1, 1, base, np.random.default_rng(3))
    run_online(ref, u, y)
    assert all(np.array_equal(ref.weights[k], net.weights[k]) for k in ref.weights)


def test_thesis_presets_build_the_bare_networks():
    for name in ('thesis_proposed', 'thesis_conventional'):
        cfg = load_preset(name)
        assert cfg.scaling == 'none' and (cfg.order_y, cfg.order_u) == (1, 1)
        assert not isinstance(build_network(2, 2, cfg, 'I'), ScaledIdentifier)


def test_auto_warmup_predicts_persistence_then_equals_the_frozen_map_from_the_start():
    """After the warm-up the net is exactly the one trained with its scales from sample 0."""
    u, y = SYSTEMS['cascaded_tanks'](1, 300)
    cfg = load_preset('recommended').replace(scaling='auto', scaling_warmup=40)
    auto = build_network(1, 1, cfg, 'I')
    run = run_online(auto, u, y)
    # warm-up: yhat(k+1) = y(k)
    np.testing.assert_array_equal(run['yhat'][1:40], y[:39])
    sc = auto.scaling
    np.testing.assert_allclose(sc.y_offset, np.median(y[:40], axis=0))
    frozen = ScaledIdentifier(TwoLayerSERNN(1, 1, cfg, 'I'), cfg.replace(scaling='none'), 1, 1)
    frozen.scaling = SignalScaling(sc.y_offset, sc.y_scale, sc.u_offset, sc.u_scale)
    ref = run_online(frozen, u, y)
    np.testing.assert_array_equal(run['yhat'][40:], ref['yhat'][40:])
    assert np.all(np.isfinite(run['yhat'][40:])) and auto.signal_scales()['y_scale'] == sc.y_scale


class _Recorder:
    """Inner model recording what it is given (predicts zero)."""

    layer_names = ()
    clip_count = 0

    def __init__(self):
        self.x, self.y = [], []
        self.prediction_error = np.zeros(1)

    def update(self, y):
        self.y.append(np.array(y))

    def predict(self, x):
        self.x.append(np.array(x))
        return np.zeros(1)


def test_tapped_delays_feed_u_k_to_u_k_minus_nu_plus_1_and_past_outputs():
    cfg = IdentifierConfig(scaling='declared', output_range=[[0.0, 20.0]],
                           input_range=[[-2.0, 2.0]], order_y=3, order_u=2)
    rec = _Recorder()
    net = ScaledIdentifier(rec, cfg, 1, 1)
    ys, us = [10.0, 12.0, 14.0, 16.0], [0.0, 2.0, -2.0, 1.0]
    preds = [net.step([a], [b]) for a, b in zip(ys, us)]
    # y_s = (y - 10) / 10, u_s = u / 2
    np.testing.assert_allclose(np.ravel(rec.y), [0.0, 0.2, 0.4, 0.6])
    # x(k) = [u_s(k), u_s(k-1), y_s(k-1), y_s(k-2)]; taps start filled with sample 0
    np.testing.assert_allclose(rec.x[3], [0.5, -1.0, 0.4, 0.2])
    np.testing.assert_allclose(rec.x[0], [0.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(rec.x[1], [1.0, 0.0, 0.0, 0.0])
    assert preds[-1][0] == 10.0                     # yhat = offset + scale * 0


def test_snapshot_scales_read_back_and_absent_without_blocks():
    assert snapshot_scales({'A': np.eye(1)}) is None
    sc = snapshot_scales({'y_offset': [[1.0]], 'y_scale': [[2.0]], 'u_offset': [[0.0]],
                          'u_scale': [[4.0]]})
    assert sc.scale_y(np.array([5.0]))[0] == 2.0 and sc.scale_u(np.array([2.0]))[0] == 0.5


SCALE_SYSTEMS = ['plant1', 'plant2', 'plant3', 'plant4', 'plant5', 'cascaded_tanks',
                 'pendulum', 'wiener_hammerstein', 'quadruple_tank']


@pytest.mark.parametrize('name', SCALE_SYSTEMS)
def test_auto_scaling_makes_the_error_invariant_to_the_output_units(name):
    """Output x 1e-3 .. 1e3 plus an offset: last-30 % NRMSE within 10 % relative."""
    u, y = SYSTEMS[name](0, 600)
    cfg = load_preset('recommended').replace(scaling='auto')

    def score(scale, offset):
        net = build_network(y.shape[1], u.shape[1], cfg, np.random.default_rng(0))
        return nrmse(run_online(net, u, y * scale + offset))
    ref = score(1.0, 0.0)
    assert np.isfinite(ref)
    for scale, offset in ((1e-3, 0.0), (1e3, 0.0), (1e3, 5e3), (1e-3, -7.0)):
        assert abs(score(scale, offset) - ref) < 0.1 * ref, (scale, offset)


@pytest.mark.parametrize('plant', [1, 2, 3, 4, 5])
def test_recommended_with_auto_scaling_identifies_the_thesis_plants(plant):
    """Chapter-6 success (ss max error < 0.1) on random weight seeds 0, 1 (benchmark: 0-99)."""
    from sernn_ident.benchmarks import benchmark_data
    from sernn_ident.online import score
    cfg = load_preset('recommended')
    assert cfg.scaling == 'auto'
    u, y = benchmark_data(plant)
    for seed in (0, 1):
        net = build_network(y.shape[1], u.shape[1], cfg, np.random.default_rng(seed))
        assert score(run_online(net, u, y))['success'], seed
