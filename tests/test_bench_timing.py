"""sernn-bench timing: the bare RLS baseline is RLS, the table's ratios are the medians'.

The bare numpy RLS equals an RLS computed by hand on a two-weight problem
(lambda = 1 and lambda = 0.5), its stacked filters equal separate ones, and
it equals padasip's FilterRLS (when installed) on random data; every row
of the benchmark steps; the ratios printed are the medians' ratios.
"""

import numpy as np
import pytest

from sernn_bench.timing_bench import BareRls, cases, measure, table


def _rls(lam):
    f = BareRls(1, 2, lam=lam, eps=1.0)         # P(0) = I, w(0) = 0
    return f


def test_bare_rls_equals_hand_computed_rls():
    f = _rls(1.0)
    # x = (1, 0), d = 2: Px = (1, 0), x'Px = 1, g = (1/2, 0), e = 2 -> w = (1, 0)
    f.adapt(np.array([2.0]), np.array([1.0, 0.0]))
    np.testing.assert_allclose(f.w, [[1.0, 0.0]])
    np.testing.assert_allclose(f.P[0], [[0.5, 0.0], [0.0, 1.0]])
    # x = (0, 1), d = 3: g = (0, 1/2), e = 3 -> w = (1, 1.5), P = I / 2
    f.adapt(np.array([3.0]), np.array([0.0, 1.0]))
    np.testing.assert_allclose(f.w, [[1.0, 1.5]])
    # x = (1, 1), d = 0: prediction 2.5, Px = (.5, .5), x'Px = 1, g = (.25, .25), e = -2.5
    assert f.predict(np.array([1.0, 1.0]))[0] == pytest.approx(2.5)
    f.adapt(np.array([0.0]), np.array([1.0, 1.0]))
    np.testing.assert_allclose(f.w, [[0.375, 0.875]])
    np.testing.assert_allclose(f.P[0], [[0.375, -0.125], [-0.125, 0.375]])


def test_bare_rls_forgetting_divides_the_covariance():
    f = _rls(0.5)
    # x = (1, 0), d = 1: g = (1/1.5, 0) -> w = (2/3, 0); P = (I - diag(2/3, 0)) / 0.5
    f.adapt(np.array([1.0]), np.array([1.0, 0.0]))
    np.testing.assert_allclose(f.w, [[2 / 3, 0.0]])
    np.testing.assert_allclose(f.P[0], [[2 / 3, 0.0], [0.0, 2.0]])


def test_stacked_filters_equal_separate_filters():
    rng = np.random.default_rng(3)
    stacked = BareRls(3, 4)
    separate = [BareRls(1, 4) for _ in range(3)]
    for _ in range(50):
        x, d = rng.standard_normal(4), rng.standard_normal(3)
        stacked.adapt(d, x)
        for j, f in enumerate(separate):
            f.adapt(d[j:j + 1], x)
    for j, f in enumerate(separate):
        np.testing.assert_allclose(stacked.w[j], f.w[0], rtol=1e-9)
        np.testing.assert_allclose(stacked.P[j], f.P[0], rtol=1e-9)


def test_bare_rls_equals_padasip_filter_rls():
    padasip = pytest.importorskip('padasip', reason='padasip not installed '
                                  '(requirements/bench-timing.txt)')
    rng = np.random.default_rng(4)
    mine = BareRls(1, 9, lam=0.98, eps=0.01)
    theirs = padasip.filters.FilterRLS(9, mu=0.98, eps=0.01, w='zeros')
    for _ in range(200):
        x, d = rng.standard_normal(9), rng.standard_normal()
        assert mine.predict(x)[0] == pytest.approx(theirs.predict(x), rel=1e-9, abs=1e-12)
        mine.adapt(np.array([d]), x)
        theirs.adapt(d, x)
    np.testing.assert_allclose(mine.w[0], theirs.w, rtol=1e-8, atol=1e-12)


def test_every_row_steps_and_the_ratios_are_the_medians_ratios():
    rows, reason = cases(5)
    names = [r[0] for r in rows]
    assert any(n.startswith('bare numpy RLS') for n in names)
    assert any(n.startswith('node guarded step') for n in names)
    assert measure(rows, 5).shape == (len(rows), 5)
    # fake times: row i takes (i + 1) us at every step; baselines are the last rows
    times = np.array([[(i + 1) * 1e-6] * 5 for i in range(len(rows))])
    text = table(rows, times, reason).splitlines()
    bare = names.index(next(n for n in names if n.startswith('bare numpy RLS'))) + 1
    first = text[1].split()
    assert float(first[-1]) == pytest.approx(1 / bare, abs=0.0051)
    if not reason:
        pad = names.index(next(n for n in names if n.startswith('padasip'))) + 1
        assert float(first[-2]) == pytest.approx(1 / pad, abs=0.0051)
