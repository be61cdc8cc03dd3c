"""The compiled layer update (``kernel: numba``) equals the numpy reference within rounding.

The numba loops sum in index order, numpy's matmul / einsum in BLAS / SIMD
order, so single updates agree to a few ulps, not bit for bit; over a run
the differences stay at rounding level where the run is stable (and the
guard's rollback decisions are the same), while a run that diverges
unguarded (weights to 1e6) amplifies them, so those are compared before
they diverge.  Skipped without numba; without it ``kernel: numba`` is refused.
"""

import numpy as np
import pytest

from sernn_ident import rls_kernel
from sernn_ident.config import IdentifierConfig
from sernn_ident.estimator import LayerEstimator

numba = pytest.importorskip('numba', reason='kernel numba needs numba')

import test_ident_reference_steps as reference  # noqa: E402  (tests/ is on sys.path)

#: Runs of the reference that diverge unguarded (MRLS, weights to 1e3-1e6): compared
#: up to this sample (measured: they part by 1e-8 at samples 142, 52 and 65); their
#: clip counts (of the whole unguarded run) are not compared.
CHAOTIC = {'single_proposed_averaged': 120, 'single_mrls_prior_taylor': 50,
           'two_layer_proposed': 60}


@pytest.mark.parametrize('options', [
    dict(estimator='srls'),
    dict(estimator='mrls', mrls_error='posterior', reset_period=7, mrls_q_reset='seed'),
    dict(estimator='mrls', mrls_error='prior', trace_max=30.0, trace_min=2.0),
], ids=['srls', 'mrls-posterior-reset', 'mrls-prior-bounds'])
@pytest.mark.parametrize('per_neuron', [False, True], ids=['shared-x', 'per-neuron-x'])
def test_kernel_update_equals_numpy_update(options, per_neuron):
    rng = np.random.default_rng(4)
    L, n = 3, 5
    w0 = rng.normal(size=(L, n))
    ests = {k: LayerEstimator(L, n, IdentifierConfig(forgetting='variable', kernel=k, **options),
                              w0) for k in ('numpy', 'numba')}
    for _ in range(60):
        x = rng.normal(size=(L, n) if per_neuron else n)
        z, signal = rng.normal(size=L), rng.normal(size=L)
        e = {k: est.update(x, z, signal=signal) for k, est in ests.items()}
        np.testing.assert_allclose(e['numba'], e['numpy'], rtol=1e-10, atol=1e-10)
    a, b = ests['numba'], ests['numpy']
    for name in ('W', 'P', 'Q', 'gamma'):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-10, atol=1e-10)
    assert a.reset_count == b.reset_count
    assert not np.array_equal(b.W, w0)                # the updates did something


@pytest.mark.parametrize('name', sorted(reference.CASES))
def test_kernel_run_equals_the_numpy_reference(name, monkeypatch):
    preset, overrides, P, M = reference.CASES[name]
    monkeypatch.setitem(reference.CASES, name, (preset, dict(overrides, kernel='numba'), P, M))
    got, stored = reference.record(name), np.load(reference.REFERENCE)
    upto = CHAOTIC.get(name, reference.STEPS)
    np.testing.assert_allclose(got['yhat'][:upto], stored[f'{name}/yhat'][:upto],
                               rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(got['guarded_yhat'], stored[f'{name}/guarded_yhat'],
                               rtol=1e-8, atol=1e-8)
    assert got['guarded_recoveries'] == stored[f'{name}/guarded_recoveries']
    if name not in CHAOTIC:
        assert np.array_equal(got['clips'], stored[f'{name}/clips'])


def test_numba_kernel_is_refused_without_numba(monkeypatch):
    from sernn_ident import estimator
    monkeypatch.setattr(rls_kernel, 'numba', None)
    monkeypatch.setattr(estimator, '_NUMBA_UPDATE', [])
    with pytest.raises(ValueError, match='needs the numba package'):
        LayerEstimator(2, 3, IdentifierConfig(kernel='numba'))
