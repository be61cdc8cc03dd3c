"""The lean identifier step equals the step it replaced, bit for bit.

``tests/data/ident_reference_steps.npz`` holds, for every case below, the
predictions of 400 fixed-seed steps and the final weights and covariances,
recorded with the implementation before the lean step (commit ebf8db9:
allocating numpy step, ``np.roll`` taps).  A change of the arithmetic's
order shows here as a difference in the last bits.  Regenerate only when
the numbers are meant to change (say so in the commit)::

    python tests/test_ident_reference_steps.py
"""

import pathlib

import numpy as np
import pytest

from sernn_ident.config import load_preset
from sernn_ident.guarded_step import GuardedIdentifier
from sernn_ident.network import build_network

REFERENCE = pathlib.Path(__file__).parent / 'data' / 'ident_reference_steps.npz'
STEPS = 400

#: name -> (preset, overrides, P, M); every estimator / forgetting / network branch.
CASES = {
    'single_recommended': ('recommended', dict(network='single_layer'), 3, 3),
    'single_recommended_unscaled': ('recommended', dict(network='single_layer',
                                                        scaling='none'), 3, 3),
    'single_proposed_averaged': ('thesis_proposed', dict(network='single_layer',
                                                         vff_signal='averaged'), 3, 3),
    'single_mrls_prior_taylor': ('thesis_proposed', dict(
        network='single_layer', estimator='mrls', mrls_error='prior',
        linearisation='taylor', mrls_q_reset='seed', reset_period=20), 3, 3),
    'single_pseudocode_zero_q': ('thesis_proposed', dict(
        network='single_layer', estimator='mrls', vff_rule='pseudocode',
        mrls_q_reset='zero', reset_period=15, trace_max=50.0, trace_min=1.0), 3, 3),
    'single_change_orders': ('recommended', dict(network='single_layer', vff_rule='change',
                                                 forgetting='variable', order_y=2,
                                                 order_u=2), 3, 3),
    'two_layer_proposed': ('thesis_proposed', dict(network='two_layer'), 2, 2),
    'two_layer_recommended': ('recommended', {}, 2, 2),
    'conventional': ('thesis_conventional', {}, 2, 2),
}


def _signals(P, M, seed):
    rng = np.random.default_rng(seed)
    k = np.arange(STEPS)[:, None]
    y = 0.8 * np.sin(0.05 * k * np.arange(1, P + 1)) + 0.02 * rng.standard_normal((STEPS, P))
    u = 0.5 * np.cos(0.031 * k * np.arange(1, M + 1)) + 0.02 * rng.standard_normal((STEPS, M))
    y[150:160] *= 4.0           # a burst: clipped ginv arguments, large updates
    return y, u


def _layers(net):
    core = getattr(net, 'net', net)
    return [getattr(core, '_' + ln) for ln in core.layer_names]


def record(name):
    """Predictions (STEPS, P), final W and P of every layer, and guarded-run results."""
    preset, overrides, P, M = CASES[name]
    cfg = load_preset(preset).replace(**overrides)
    y, u = _signals(P, M, seed=len(name))
    out = {}
    net = build_network(P, M, cfg, np.random.default_rng(3))
    out['yhat'] = np.array([net.step(y[k], u[k]) for k in range(STEPS)])
    for i, layer in enumerate(_layers(net)):
        out[f'W{i}'], out[f'P{i}'] = layer.est.W.copy(), layer.est.P.copy()
    out['clips'] = np.array([net.clip_count, net.reset_count])
    # the guarded step, with limits low enough to roll back some updates
    guarded = GuardedIdentifier(build_network(P, M, cfg, np.random.default_rng(3)),
                                weight_limit=3.0, covariance_trace_limit=1e4)
    g = []
    for k in range(STEPS):
        yhat = guarded.step(y[k], u[k - 1] if k else None, y_des=0.9 * y[k])
        g.append(np.full(P, np.nan) if yhat is None else yhat)
        if k % 50 == 7:
            guarded.adapting = k % 100 != 7       # frozen for 50 samples, then again adapting
    out['guarded_yhat'] = np.array(g)
    out['guarded_recoveries'] = np.array([guarded.recoveries])
    snap = guarded.snapshot()
    for key in sorted(snap):
        out[f'snap_{key}'] = np.asarray(snap[key], dtype=float)
    return out


@pytest.mark.parametrize('name', sorted(CASES))
def test_step_equals_the_recorded_reference(name):
    stored = np.load(REFERENCE)
    got = record(name)
    keys = sorted(k[len(name) + 1:] for k in stored.files if k.startswith(name + '/'))
    # the snapshot's tapped-delay blocks (issue 17) came after the recording
    _, overrides, _, _ = CASES[name]
    taps = overrides.get('order_u', 1) > 1 or overrides.get('order_y', 1) > 1
    assert set(got) - set(keys) <= ({'snap_delayed_input', 'snap_input_orders'} if taps
                                    else set())
    assert set(keys) <= set(got)
    for key in keys:
        ref = stored[f'{name}/{key}']
        assert got[key].shape == ref.shape, key
        assert np.array_equal(got[key], ref, equal_nan=True), (
            f'{name} {key}: max |diff| {np.nanmax(np.abs(got[key] - ref))}')


def test_the_reference_exercises_rollbacks_and_clips():
    """The stored runs reach the branches they are meant to check."""
    stored = np.load(REFERENCE)
    assert sum(int(stored[f'{n}/guarded_recoveries'][0]) for n in CASES) > 0
    assert sum(int(stored[f'{n}/clips'][0]) for n in CASES) > 0
    assert sum(int(stored[f'{n}/clips'][1]) for n in CASES) > 0


if __name__ == '__main__':
    np.savez_compressed(REFERENCE, **{f'{n}/{k}': v for n in CASES
                                      for k, v in record(n).items()})
    print('wrote', REFERENCE)
