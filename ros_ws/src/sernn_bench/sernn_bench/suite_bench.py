"""``sernn-bench suite``: the default identifier against persistence and ARX-RLS, any units.

Every system of :data:`sernn_ident.suite_systems.SYSTEMS` x scale s in
{1e-3, 1, 1e3} x offset o in {0, 10 s}: the record is given as
``y' = s y + o``, ``u' = s u`` and identified as ``sernn-identify`` does
with its defaults (preset ``recommended``, weight set I, ``--order auto``);
persistence and ARX-RLS of the same order and forgetting run on the same
rows (:func:`sernn_ident.identify_cli.baselines`). The table gives the
one-step NRMSE over the last 30 % (mean over the seeds), the clip count and
the same preset with ``scaling: none`` and the best ARX-RLS over orders
1-4 for contrast, and says plainly where the default does not beat both
baselines (persistence and ARX-RLS of its own order, the issue's criterion).
"""

import time
from pathlib import Path

import numpy as np

from sernn_ident import strict_json
from sernn_ident.config import load_preset
from sernn_ident.identify_cli import WARMUP_FRACTION, baselines
from sernn_ident.linear_baselines import ArxRls
from sernn_ident.model_order import MAX_ORDER, select_order
from sernn_ident.network import build_network
from sernn_ident.online import nrmse, run_online
from sernn_ident.suite_systems import SYSTEMS

SCALES = (1e-3, 1.0, 1e3)
OFFSETS = (0.0, 10.0)          # times the scale


def add_parser(sub):
    """Register ``suite`` on the ``sernn-bench`` subparsers."""
    p = sub.add_parser('suite', help='identification suite: default vs persistence and '
                       'ARX-RLS, scales 1e-3..1e3 and offsets')
    p.add_argument('--seeds', default='0:3', help='data seeds A:B (default 0:3)')
    p.add_argument('--samples', type=int, default=1000)
    p.add_argument('--systems', default=','.join(SYSTEMS))
    p.add_argument('--preset', default='recommended')
    p.add_argument('--out', default=None, help='folder for suite.json')
    p.set_defaults(command=run)


def identify_like_the_cli(cfg, u, y):
    """NRMSE and clip counts of the default and the baselines, as ``sernn-identify``."""
    if cfg.scaling == 'auto':
        cfg = cfg.replace(scaling_warmup=max(1, min(cfg.scaling_warmup,
                                                    int(WARMUP_FRACTION * len(y)))))
    if cfg.scaling != 'none':
        n, _ = select_order(cfg, u, y, 'I')
        cfg = cfg.replace(order_y=n, order_u=n)
    runs = {'default': run_online(build_network(y.shape[1], u.shape[1], cfg, 'I'), u, y)}
    runs.update(baselines(cfg, u, y))
    unscaled = cfg.replace(scaling='none')
    runs['unscaled'] = run_online(build_network(y.shape[1], u.shape[1], unscaled, 'I'), u, y)
    out = {m: nrmse(r) for m, r in runs.items()}
    out['arx_best'] = min(nrmse(run_online(ArxRls(y.shape[1], u.shape[1], n, n, cfg.cff), u, y))
                          for n in range(1, MAX_ORDER + 1))
    out.update(order=cfg.order_y, clip=int(runs['default']['clip_count']),
               clip_unscaled=int(runs['unscaled']['clip_count']))
    return out


def run(args):
    a, b = (int(x) for x in args.seeds.split(':'))
    seeds = list(range(a, b))
    cfg = load_preset(args.preset)
    rows = []
    t0 = time.time()
    for name in args.systems.split(','):
        gen = SYSTEMS[name]
        data = [gen(seed, args.samples) for seed in seeds]
        for s in SCALES:
            for o in OFFSETS:
                per = [identify_like_the_cli(cfg, s * u, s * y + o * s) for u, y in data]
                row = dict(system=name, scale=s, offset=o * s, seeds=seeds)
                for key in ('default', 'persistence', 'arx_rls', 'unscaled', 'arx_best'):
                    v = np.array([p[key] for p in per])
                    row[key] = float(np.mean(v)) if np.all(np.isfinite(v)) else float('inf')
                row['orders'] = [p['order'] for p in per]
                row['clip'] = int(sum(p['clip'] for p in per))
                row['clip_unscaled'] = int(sum(p['clip_unscaled'] for p in per))
                row['beats_both'] = bool(row['default'] < min(row['persistence'],
                                                              row['arx_rls']))
                rows.append(row)
                print(_line(row), flush=True)
    print(report(rows, cfg, seeds, args.samples, time.time() - t0))
    if args.out:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        summary = dict(preset=args.preset, config=cfg.to_dict(), rows=rows)
        strict_json.write(Path(args.out) / 'suite.json', summary)
    return 0


def _fmt(x):
    return 'inf' if not np.isfinite(x) else f'{x:.4f}'


def _line(r):
    return (f'| {r["system"]} | {r["scale"]:g} | {r["offset"]:g} | '
            f'{",".join(map(str, r["orders"]))} | {_fmt(r["default"])} | '
            f'{_fmt(r["persistence"])} | {_fmt(r["arx_rls"])} | {r["clip"]} | '
            f'{_fmt(r["unscaled"])} ({r["clip_unscaled"]}) | {_fmt(r["arx_best"])} | '
            f'{"yes" if r["beats_both"] else "**no**"} |')


def report(rows, cfg, seeds, samples, elapsed):
    """Markdown table and the plain list of the rows where the default loses."""
    lines = [f'## Identification suite: preset scaling={cfg.scaling}, seeds '
             f'{seeds[0]}..{seeds[-1]}, {samples} samples, NRMSE last 30 % (mean over seeds)',
             '', '| system | scale | offset | order | default | persistence | ARX-RLS | '
             'clipped | scaling none (clipped) | best ARX-RLS n=1..4 | beats both |',
             '|---' * 11 + '|']
    lines += [_line(r) for r in rows]
    lost = [r for r in rows if not r['beats_both']]
    lines += ['', f'default beats both baselines in {len(rows) - len(lost)}/{len(rows)} rows'
              f' ({elapsed:.0f} s).']
    for r in lost:
        worse = [m for m in ('persistence', 'arx_rls') if r['default'] >= r[m]]
        lines.append(f'- does NOT beat {", ".join(worse)} on {r["system"]} (scale '
                     f'{r["scale"]:g}, offset {r["offset"]:g}): {_fmt(r["default"])} vs '
                     + ', '.join(f'{m} {_fmt(r[m])}' for m in worse))
    return '\n'.join(lines)
