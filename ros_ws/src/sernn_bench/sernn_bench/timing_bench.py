"""``sernn-bench timing``: time per online step, beside RLS baselines of the same size.

``sernn-bench timing [--steps N]``

Rows (all stepped in one loop, round robin: at sample k every row takes its
step k in turn, so that load on the machine falls on all rows alike):

* the identifier's ``net.step`` of single-layer P = 3 (M = 3, order 1: three
  output neurons of 9 weights, the column j of ``[A; B; C]`` of eq. 7.2), the
  two-layer and conventional plant-5 networks;
* the node's guarded step (:class:`sernn_ident.guarded_step.GuardedIdentifier`
  of the ``thesis_7_4_2`` identifier, as the node and the in-process loop
  build it), alone and with the snapshot the node publishes every sample;
* with numba installed, the single layer and the guarded step with the
  identifier option ``kernel: numba`` (:mod:`sernn_ident.rls_kernel`);
* baselines of the single-layer size: padasip's ``FilterRLS`` (three 9-weight
  filters, ``predict`` + ``adapt`` each; the column says skipped, with the
  reason, without padasip: ``requirements/bench-timing.txt``) and
  :class:`BareRls` (the same three filters in plain numpy, stacked).

Printed: median and p99 per step [us] and the ratio of each median to the
two baselines' medians measured in the same run.
"""

import time

import numpy as np

#: Filters and weights per filter of the baselines (single layer P = 3, M = 3).
BASELINE_FILTERS, BASELINE_WEIGHTS = 3, 9
#: Forgetting factor and initial covariance P(0) = I / EPS of the baselines.
LAMBDA, EPS = 0.98, 0.01


class BareRls:
    """``F`` independent RLS filters of ``n`` weights in plain numpy, stacked.

    Per filter j, with regressor x and desired value d_j::

        e_j = d_j - w_j^T x
        g_j = P_j x / (lambda + x^T P_j x)
        w_j <- w_j + g_j e_j
        P_j <- (P_j - g_j (P_j x)^T) / lambda

    (the RLS of padasip's ``FilterRLS``, ``mu`` = lambda, ``P(0) = I / eps``).
    """

    def __init__(self, filters, n, lam=LAMBDA, eps=EPS):
        self.lam = lam
        self.w = np.zeros((filters, n))
        self.P = np.repeat(np.eye(n)[None] / eps, filters, axis=0)

    def predict(self, x):
        """``w_j^T x`` for every filter."""
        return self.w @ x

    def adapt(self, d, x):
        """One update of every filter on its desired value ``d[j]`` and the shared ``x``."""
        Px = self.P @ x                                   # (F, n)
        g = Px / (self.lam + Px @ x)[:, None]
        self.w += g * (d - self.w @ x)[:, None]
        self.P -= g[:, :, None] * Px[:, None, :]
        self.P /= self.lam


def padasip_filters(filters=BASELINE_FILTERS, n=BASELINE_WEIGHTS):
    """``filters`` padasip ``FilterRLS`` of ``n`` zero weights, or the reason they are absent."""
    try:
        import padasip
    except ImportError:
        return None, 'skipped: padasip not installed (requirements/bench-timing.txt)'
    return [padasip.filters.FilterRLS(n, mu=LAMBDA, eps=EPS, w='zeros')
            for _ in range(filters)], ''


def _signals(steps, P, M, rng):
    y = 0.3 * np.sin(0.01 * np.arange(steps)[:, None] * np.arange(1, P + 1)) \
        + 0.01 * rng.standard_normal((steps, P))
    u = 0.3 * np.cos(0.013 * np.arange(steps)[:, None] * np.arange(1, M + 1))
    return y, u


def _regressor(y, u, k):
    """The 9 inputs of a single-layer neuron at sample k: y(k-1), u(k-1), y(k-2)."""
    return np.concatenate([y[k - 1], u[k - 1], y[k - 2]])


def cases(steps, seed=0):
    """``[(name, preset, step(k))]``: every row's step function on its own data."""
    from sernn_experiment.closed_loop import build_identifier
    from sernn_experiment.scenario import load_scenario
    from sernn_ident.config import load_preset
    from sernn_ident.guarded_step import GuardedIdentifier
    from sernn_ident.network import build_network

    from sernn_ident.rls_kernel import available as numba_available

    rng = np.random.default_rng(seed)
    rows = []
    numba = ('numba',) if numba_available() else ()
    for name, preset, network, P, kernel in (
            ('single layer P=3 M=3 (net.step)', 'recommended', 'single_layer', 3, 'numpy'),
            *[('single layer P=3 M=3 (net.step), kernel numba', 'recommended', 'single_layer',
               3, k) for k in numba],
            ('two-layer plant 5 (P=2 M=2 N=2), proposed', 'thesis_proposed', 'two_layer', 2,
             'numpy'),
            ('two-layer plant 5 (P=2 M=2 N=2), recommended', 'recommended', None, 2, 'numpy'),
            ('conventional plant 5 (P=2 M=2 N=2)', 'thesis_conventional', None, 2, 'numpy')):
        cfg = load_preset(preset).replace(kernel=kernel)
        if network:
            cfg = cfg.replace(network=network)
        net = build_network(P, P, cfg, np.random.default_rng(1))
        y, u = _signals(steps, P, P, rng)
        rows.append((name, preset, lambda k, net=net, y=y, u=u: net.step(y[k], u[k])))
    scenario = load_scenario('thesis_7_4_2')
    ident = scenario.identifier
    y, u = _signals(steps, 3, 3, rng)
    for name, with_snapshot, kernel in (
            ('node guarded step (thesis_7_4_2 identifier)', False, 'numpy'),
            ('node guarded step + snapshot', True, 'numpy'),
            *[('node guarded step + snapshot, kernel numba', True, k) for k in numba]):
        changed = scenario.with_changes(identifier=dict(
            overrides=dict(ident['overrides'], kernel=kernel)))
        guarded = GuardedIdentifier(build_identifier(changed), ident['weight_limit'],
                                    ident['covariance_trace_limit'])

        def step(k, guarded=guarded, with_snapshot=with_snapshot, y=y, u=u):
            guarded.step(y[k], u[k - 1] if k > 0 else None)
            if with_snapshot:
                guarded.snapshot()
        rows.append((name, ident['preset'], step))
    y, u = _signals(steps + 2, 3, 3, rng)
    bare = BareRls(BASELINE_FILTERS, BASELINE_WEIGHTS)

    def bare_step(k):
        x = _regressor(y, u, k + 2)
        bare.predict(x)
        bare.adapt(y[k + 2], x)
    rows.append(('bare numpy RLS, 3 x 9 weights (baseline)', '-', bare_step))
    filters, reason = padasip_filters()
    if filters is not None:
        def padasip_step(k):
            x = _regressor(y, u, k + 2)
            for j, f in enumerate(filters):
                f.predict(x)
                f.adapt(y[k + 2, j], x)
        rows.append(('padasip FilterRLS, 3 x 9 weights (baseline)', '-', padasip_step))
    return rows, reason


def measure(rows, steps):
    """Per row the ``steps`` step times [s], round robin (sample k of every row in turn)."""
    times = np.empty((len(rows), steps))
    clock = time.perf_counter
    with np.errstate(all='ignore'):
        for k in range(steps):
            for i, (_, _, step) in enumerate(rows):
                t0 = clock()
                step(k)
                times[i, k] = clock() - t0
    return times


def table(rows, times, padasip_reason=''):
    """The printed table: median, p99 [us], ratios to the two baselines' medians."""
    med = np.median(times, axis=1) * 1e6
    p99 = np.percentile(times, 99, axis=1) * 1e6
    names = [r[0] for r in rows]
    bare = med[next(i for i, n in enumerate(names) if n.startswith('bare numpy RLS'))]
    pad = [med[i] for i, n in enumerate(names) if n.startswith('padasip')]
    lines = [f'{"step":46s} {"preset":18s} {"median us":>10s} {"p99 us":>9s} '
             f'{"x padasip":>10s} {"x bare RLS":>11s}']
    for i, (name, preset, _) in enumerate(rows):
        ratio_pad = f'{med[i] / pad[0]:10.2f}' if pad else f'{"n/a":>10s}'
        lines.append(f'{name:46s} {preset:18s} {med[i]:10.1f} {p99[i]:9.1f} {ratio_pad} '
                     f'{med[i] / bare:11.2f}')
    if padasip_reason:
        lines.append(f'padasip FilterRLS: {padasip_reason}')
    return '\n'.join(lines)


def timing(args):
    """``sernn-bench timing``: the table of the module docstring for ``args.steps`` steps."""
    rows, reason = cases(args.steps)
    times = measure(rows, args.steps)
    print(f'{args.steps} steps per row, round robin in one process')
    print(table(rows, times, reason))
    return 0
