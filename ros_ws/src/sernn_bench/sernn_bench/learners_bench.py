"""``sernn-bench learners``: SERNN against the field's online learners, on the same data.

``sernn-bench learners [--systems a,b] [--learners a,b] [--seeds A:B] [--samples N]
[--scaling auto|none|warmup] [--out DIR]``

Every learner identifies every system online, one-step-ahead, through
:func:`sernn_ident.online.run_online` (``yhat(k+1) = model.step(y(k), u(k))``),
behind the same :class:`~sernn_ident.scaling.SignalScaling` of the
data, and is scored the same way:

* NRMSE: over the last 30 % of the samples, RMS error / std of y, per output
  channel, averaged over the channels (median over the seeds; worst seed too);
* divergences: runs stopped by a non-finite state or an estimator error;
  lost: finite runs with NRMSE > 1 (worse than predicting the mean);
* time per sample: median of the per-step times of all that learner's runs,
  all learners timed in the same process, interleaved seed by seed
  (``run_id`` names the run every figure of the table comes from);
* stored parameters: the numbers the learner keeps and updates.

Systems and learners are registries (``SYSTEMS``: name -> generator(seed, n)
returning (u (n, M), y (n, P)); ``LEARNERS``: name -> factory(P, M, seed)),
so more systems are added with one line each.
"""

import time
import uuid
from pathlib import Path

import numpy as np

from sernn_ident import strict_json
from sernn_ident.benchmarks import benchmark_data
from sernn_ident.config import load_preset
from sernn_ident.learners import EchoStateNetwork, EkfRnn, KernelRls, ScaledLearner
from sernn_ident.learners.api import upper_triangle
from sernn_ident.learners.gru import torch_available
from sernn_ident.linear_baselines import ArxRls, Persistence
from sernn_ident.network import build_network
from sernn_ident.online import SS_FRACTION, run_online
from sernn_ident.scaling import SignalScaling
from sernn_ident.suite_systems import SYSTEMS as SUITE_SYSTEMS

TARGET_RATIO = 1.10          # the target: recommended within 10 % of the best NRMSE
REFERENCE = 'SERNN recommended'
LINEAR = ('persistence', 'ARX-RLS', 'ARX-RLS order 1')
ORDER = (2, 2)               # taps (n_y, n_u) of the static-map learners (ARX-RLS, KRLS)


# -- systems ------------------------------------------------------------------------------
def _puma(noise_variance):
    def generate(seed, n):
        from sernn_bench.puma_identification import TORQUE_SCALE, puma_data
        tau, vel = puma_data(n, noise_variance=noise_variance)
        return tau / TORQUE_SCALE, vel
    generate.__doc__ = ('PUMA joint velocities of 5.4.6 (payload at k = 800): u = torque / '
                        f'100 N m, y = rad/s, velocity noise variance {noise_variance}.')
    return generate


def _chapter6(plant):
    def generate(seed, n):
        return benchmark_data(plant, n)
    generate.__doc__ = f'Plant {plant} of thesis chapter 6 (deterministic data).'
    return generate


SYSTEMS = {f'plant{p}': _chapter6(p) for p in (1, 2, 3, 4, 5)}
SYSTEMS['puma_5_4_6'] = _puma(0.0)               # as sernn-bench reproduce (noise-free)
SYSTEMS['puma_5_4_6_noisy'] = _puma(1e-4)        # 0.01 rad/s noise (the simulator's seed 1)
# the any-units suite of docs/identification_suite.md (plants 1-5 are above already)
SYSTEMS.update({name: generate for name, generate in SUITE_SYSTEMS.items()
                if not name.startswith('plant')})
SAMPLES = {'puma_5_4_6': 1600, 'puma_5_4_6_noisy': 1600}   # record lengths; others:
DEFAULT_SAMPLES = 1000                                     # chapter 6


def _auto(u, y):
    """The map of ``scaling: auto`` (:func:`sernn_ident.scaling.robust_range` over the
    ``recommended`` preset's warm-up window, onto its ``scaling_target``), for every learner."""
    cfg = load_preset('recommended')
    window = cfg.scaling_warmup
    return SignalScaling.from_window(u[:window], y[:window], cfg.scaling_target)


#: ``auto`` (default): one map, the identifier's own rule, for every learner (the SERNN
#: presets then run with ``scaling: none`` inside, so the map is applied once);
#: ``none``: raw data (the SERNN presets scale as their preset says);
#: ``warmup``: mean and 2 std of the first 20 %.
SCALINGS = {
    'auto': _auto,
    'none': lambda u, y: SignalScaling.identity(y.shape[1], u.shape[1]),
    'warmup': SignalScaling.from_warmup,
}


# -- learners -----------------------------------------------------------------------------
def _sernn(preset, **changes):
    def make(P, M, seed, own_scaling=True):
        cfg = load_preset(preset).replace(**changes)
        if not own_scaling:
            cfg = cfg.replace(scaling='none')
        return build_network(P, M, cfg, np.random.default_rng(seed))
    make.is_sernn = True
    return make


def _gru(P, M, seed):
    from sernn_ident.learners.gru import GruTbptt
    return GruTbptt(P, M, seed=seed)


LEARNERS = {
    'SERNN recommended': _sernn('recommended'),
    'SERNN thesis_proposed': _sernn('thesis_proposed'),
    'SERNN thesis_conventional': _sernn('thesis_conventional'),
    # a variant, not a preset: recommended without periodic covariance resetting
    'SERNN recommended reset 0': _sernn('recommended', reset_period=0),
    'persistence': lambda P, M, seed: Persistence(P, M),
    'ARX-RLS': lambda P, M, seed: ArxRls(P, M, *ORDER, forgetting=0.98),
    'ARX-RLS order 1': lambda P, M, seed: ArxRls(P, M, 1, 1, forgetting=0.98),   # SERNN's taps
    'ESN': lambda P, M, seed: EchoStateNetwork(P, M, seed=seed),
    'KRLS': lambda P, M, seed: KernelRls(P, M, *ORDER),
    'EKF-RNN': lambda P, M, seed: EkfRnn(P, M, seed=seed),
    'GRU': _gru,
}
NEEDS_TORCH = ('GRU',)


def stored_parameters(model):
    """``model.n_parameters``; for a SERNN network: weights, the upper triangles of the
    neuron covariances (twice with periodic resetting: P_seed) and Q under MRLS."""
    model = getattr(model, 'learner', model)
    if hasattr(model, 'n_parameters'):
        return int(model.n_parameters)
    total = 0
    for ln in model.layer_names:
        est = getattr(model, '_' + ln).est
        copies = 2 if model.cfg.reset_period else 1
        total += est.W.size + copies * est.L * upper_triangle(est.n)
        if model.cfg.estimator == 'mrls':
            total += est.Q.size
    return total


def last30_nrmse(y, yhat):
    """RMS error / std of y over the last 30 % of the samples, mean over channels."""
    y = np.asarray(y, dtype=float).reshape(len(y), -1)
    yhat = np.asarray(yhat, dtype=float).reshape(len(y), -1)
    s = int(np.floor(len(y) * (1 - SS_FRACTION)))
    err = y[s:] - yhat[s:]
    if not np.all(np.isfinite(err)):
        return float('inf')
    sd = y[s:].std(axis=0)
    return float(np.mean(np.sqrt(np.mean(err ** 2, axis=0)) / np.where(sd > 0, sd, 1.0)))


# -- benchmark ----------------------------------------------------------------------------
def benchmark(systems, learners, seeds, scaling='auto', samples=None, progress=None):
    """Run every learner on every system and seed; one table, one run.

    Parameters
    ----------
    systems, learners : list of str
        Keys of ``SYSTEMS`` and ``LEARNERS``.
    seeds : list of int
    scaling : str
        Key of ``SCALINGS``; the same map for every learner of a system.
    samples : int, optional
        Record length (default ``SAMPLES`` / ``DEFAULT_SAMPLES``).

    Returns
    -------
    dict
        ``run_id``, ``rows`` (one per system and learner: ``nrmse`` per seed,
        ``nrmse_median``, ``nrmse_worst``, ``diverged``, ``lost``, ``n_seeds``,
        ``time_per_sample_s``, ``n_parameters``, ``clip_count``, ``run_id``),
        ``skipped`` (learner -> reason).
    """
    run_id = uuid.uuid4().hex[:12]
    skipped = {}
    if not torch_available():
        for name in NEEDS_TORCH:
            if name in learners:
                skipped[name] = 'skipped: torch not installed (requirements/bench-learners.txt)'
    active = [name for name in learners if name not in skipped]
    rows = []
    for system in systems:
        acc = {name: dict(nrmse=[], diverged=0, times=[], clip_count=0, n_parameters=None)
               for name in active}
        for seed in seeds:
            n = samples or SAMPLES.get(system, DEFAULT_SAMPLES)
            u, y = SYSTEMS[system](seed, n)
            u = np.asarray(u, dtype=float).reshape(len(u), -1)
            y = np.asarray(y, dtype=float).reshape(len(y), -1)
            sc = SCALINGS[scaling](u, y)
            for name in active:                      # interleaved: same load for all
                make = LEARNERS[name]
                if getattr(make, 'is_sernn', False):
                    model = make(y.shape[1], u.shape[1], seed, own_scaling=scaling == 'none')
                else:
                    model = make(y.shape[1], u.shape[1], seed)
                if not sc.is_identity():
                    model = ScaledLearner(model, sc)
                run = run_online(model, u, y)
                a = acc[name]
                a['nrmse'].append(last30_nrmse(y, run['yhat']) if run['diverged_at'] is None
                                  else float('inf'))
                a['diverged'] += run['diverged_at'] is not None
                a['times'].append(run['step_time'][np.isfinite(run['step_time'])])
                a['clip_count'] += int(run['clip_count'])
                a['n_parameters'] = stored_parameters(model)
        for name in active:
            a = acc[name]
            nr = np.array(a['nrmse'])
            rows.append(dict(system=system, learner=name, run_id=run_id, n_seeds=len(seeds),
                             nrmse=nr.tolist(), nrmse_median=float(np.median(nr)),
                             nrmse_worst=float(np.max(nr)), diverged=a['diverged'],
                             lost=int(np.sum(np.isfinite(nr) & (nr > 1.0))),
                             time_per_sample_s=float(np.median(np.concatenate(a['times']))),
                             n_parameters=a['n_parameters'], clip_count=a['clip_count']))
        if progress:
            v = verdict(rows, system)
            progress(f'{system}: done, best {v["best"]} (NRMSE {v["best_nrmse"]:.3g})')
    return dict(run_id=run_id, scaling=scaling, seeds=list(seeds), rows=rows, skipped=skipped)


def _nonlinear(name):
    return name not in LINEAR


def verdict(rows, system):
    """Best NRMSE, the reference's ratio to it, and its speed rank among nonlinear learners."""
    sys_rows = [r for r in rows if r['system'] == system]
    best = min(sys_rows, key=lambda r: r['nrmse_median'])
    ref = next((r for r in sys_rows if r['learner'] == REFERENCE), None)
    if ref is None:
        return dict(best=best['learner'], best_nrmse=best['nrmse_median'])
    nonlin = sorted((r for r in sys_rows if _nonlinear(r['learner'])),
                    key=lambda r: r['time_per_sample_s'])
    ratio = ref['nrmse_median'] / best['nrmse_median'] if best['nrmse_median'] > 0 \
        else float('inf')
    return dict(best=best['learner'], best_nrmse=best['nrmse_median'], ratio=ratio,
                within_target=bool(ratio <= TARGET_RATIO),
                speed_rank=[r['learner'] for r in nonlin].index(REFERENCE) + 1,
                fastest_nonlinear=nonlin[0]['learner'], n_nonlinear=len(nonlin))


def format_system(rows, system):
    """Markdown table of one system."""
    lines = [f'### {system}', '',
             '| learner | NRMSE last 30 % (median) | worst seed | diverged / lost | us / sample | '
             'stored parameters | x best |', '|---|---|---|---|---|---|---|']
    sys_rows = [r for r in rows if r['system'] == system]
    best = min(r['nrmse_median'] for r in sys_rows)
    for r in sys_rows:
        ratio = r['nrmse_median'] / best if best > 0 else float('inf')
        lines.append(f'| {r["learner"]} | {r["nrmse_median"]:.4g} | {r["nrmse_worst"]:.4g} | '
                     f'{r["diverged"]} / {r["lost"]} of {r["n_seeds"]} | '
                     f'{r["time_per_sample_s"] * 1e6:.0f} | '
                     f'{r["n_parameters"]} | {ratio:.2f} |')
    v = verdict(rows, system)
    if 'ratio' in v:
        lines += ['', f'best: {v["best"]} ({v["best_nrmse"]:.4g}); {REFERENCE}: '
                  f'{v["ratio"]:.2f} x best ({"within" if v["within_target"] else "NOT within"}'
                  f' 10 %); speed rank {v["speed_rank"]} of {v["n_nonlinear"]} nonlinear '
                  f'learners (fastest: {v["fastest_nonlinear"]})']
    return '\n'.join(lines) + '\n'


def report(result):
    """The whole report (markdown): one table per system and the verdict summary."""
    systems = list(dict.fromkeys(r['system'] for r in result['rows']))
    lines = [f'# Online learners, one-step prediction (run {result["run_id"]}, scaling '
             f'{result["scaling"]}, seeds {result["seeds"]})', '']
    for name, why in result['skipped'].items():
        lines.append(f'{name}: {why}')
    for system in systems:
        lines.append(format_system(result['rows'], system))
    lines += ['## Summary', '', '| system | best | best NRMSE | recommended x best | '
              'within 10 % | recommended speed rank (nonlinear) | fastest nonlinear |',
              '|---|---|---|---|---|---|---|']
    for system in systems:
        v = verdict(result['rows'], system)
        if 'ratio' not in v:
            continue
        lines.append(f'| {system} | {v["best"]} | {v["best_nrmse"]:.4g} | {v["ratio"]:.2f} | '
                     f'{"yes" if v["within_target"] else "no"} | {v["speed_rank"]} of '
                     f'{v["n_nonlinear"]} | {v["fastest_nonlinear"]} |')
    return '\n'.join(lines) + '\n'


def add_parser(sub):
    """The ``learners`` subcommand of ``sernn-bench``."""
    p = sub.add_parser('learners', help="SERNN against the field's online learners")
    p.add_argument('--systems', default=','.join(SYSTEMS), help='comma list of ' + ', '.join(
        SYSTEMS))
    p.add_argument('--learners', default=','.join(LEARNERS), help='comma list of '
                   + ', '.join(LEARNERS))
    p.add_argument('--seeds', default='0:3', help='seeds A:B (default 0:3)')
    p.add_argument('--samples', type=int, default=None, help='record length (default 1000, '
                   'PUMA 1600)')
    p.add_argument('--scaling', default='auto', choices=sorted(SCALINGS),
                   help='one map for every learner (default auto: the identifier\'s rule)')
    p.add_argument('--out', default=None, help='directory for learners.json and learners.md')
    return p


def main(args):
    """Run ``sernn-bench learners`` with parsed ``args``; print the report."""
    systems = args.systems.split(',')
    learners = args.learners.split(',')
    for kind, names, registry in (('system', systems, SYSTEMS), ('learner', learners,
                                                                 LEARNERS)):
        bad = [x for x in names if x not in registry]
        if bad:
            raise SystemExit(f'unknown {kind} {", ".join(bad)}; expected {", ".join(registry)}')
    a, b = args.seeds.split(':')
    t0 = time.time()
    result = benchmark(systems, learners, list(range(int(a), int(b))), args.scaling,
                       args.samples, progress=lambda s: print(s, flush=True))
    result['elapsed_s'] = time.time() - t0
    text = report(result)
    print(text)
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        strict_json.write(out / 'learners.json', result)
        (out / 'learners.md').write_text(text)
    return 0
