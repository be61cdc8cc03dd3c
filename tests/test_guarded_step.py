"""The guarded identifier step: a diverged update is undone exactly; one finite-number rule."""

import numpy as np
import pytest

from sernn_ident.checkpoint import Checkpoint
from sernn_ident.config import IdentifierConfig, load_preset
from sernn_ident.guarded_step import GuardedIdentifier
from sernn_ident.network import build_network
from sernn_ident.weights import initial_weights


def _net(preset, **overrides):
    config = load_preset(preset).replace(**overrides)
    weights = initial_weights('I' if config.network == 'conventional' else 'random', 3,
                              seed=5, scale=0.1)
    return build_network(3, 3, config=config, initial_weights=weights)


def _data(n=90, seed=0):
    rng = np.random.default_rng(seed)
    return [(np.sin(0.1 * k + np.arange(3)) + 0.05 * rng.normal(size=3),
             0.3 * rng.normal(size=3)) for k in range(n)]


@pytest.mark.parametrize('preset, overrides', [
    ('thesis_proposed', dict(network='single_layer', estimator='srls', vff_signal='averaged')),
    ('recommended', dict(scaling='none')),
    ('recommended', dict(scaling_warmup=10)),     # the scaled wrapper, past its warm-up
    ('thesis_conventional', {}),
])
def test_checkpoint_restores_what_state_dict_restores(preset, overrides):
    """Restore at k = 60 to the state of k = 30 (saved at every k from 20: the
    buffers are refreshed in place): the continuation equals deepcopy's, bit for bit."""
    runs = []
    for mode in ('checkpoint', 'state_dict'):
        net, checkpoint, saved = _net(preset, **overrides), Checkpoint(), None
        predictions = []
        for k, (y, u) in enumerate(_data()):
            if k:
                predictions.append(net.predict(u))
            net.update(y, y_des=0.5 * y) if net.cfg.vff_signal == 'averaged' else net.update(y)
            if 20 <= k <= 30:
                checkpoint.save(net)
            if k == 30:
                saved = net.state_dict()
            if k == 60:
                checkpoint.restore() if mode == 'checkpoint' else net.load_state_dict(saved)
        runs.append(np.array(predictions))
    np.testing.assert_array_equal(runs[0], runs[1])
    assert np.all(np.isfinite(runs[0])) and not np.array_equal(runs[0][60], runs[0][30])


def test_a_diverged_update_is_undone_and_counted():
    """With a weight limit below the weights reached, every update after that one is undone."""
    data = _data(40)
    free = _net('recommended', network='single_layer', scaling='none')
    for k, (y, u) in enumerate(data[:20]):
        free.predict(u) if k else None
        free.update(y)
    limit = float(np.max(np.abs(np.concatenate([w.ravel() for w in free.weights.values()]))))
    guarded = GuardedIdentifier(_net('recommended', network='single_layer', scaling='none'),
                                limit * 1.0001, 1e12)
    for k, (y, u) in enumerate(data):
        guarded.step(y, u if k else None)
    weights = np.concatenate([w.ravel() for w in guarded.net.weights.values()])
    assert np.max(np.abs(weights)) <= limit * 1.0001
    assert 0 < guarded.recoveries < len(data)
    snapshot = guarded.snapshot()
    assert set(snapshot) >= {'A', 'B', 'C', 'E_o', 'forgetting_output',
                             'covariance_trace_output'}


@pytest.mark.parametrize('make', [
    lambda: IdentifierConfig(p0=float('inf')),
    lambda: IdentifierConfig(vff_c=float('nan')),
    lambda: __import__('loq_controller.controller', fromlist=['x']).ControllerConfig(
        Ts=float('inf')),
    lambda: __import__('puma_sim.config', fromlist=['x']).SimulatorConfig(
        payload_mass=float('inf')),
], ids=['identifier p0=inf', 'identifier vff_c=nan', 'controller Ts=inf', 'sim payload=inf'])
def test_one_finite_number_rule(make):
    with pytest.raises(ValueError, match='finite'):
        make()
