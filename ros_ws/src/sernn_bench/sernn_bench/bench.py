"""``sernn-bench``: reproduction of thesis chapter 6 (tables 6.1-6.10) and timings.

``sernn-bench reproduce [--seeds A:B] [--out DIR] [--quick]``
    1. both thesis methods (presets ``thesis_proposed``, ``thesis_conventional``)
       and the ``recommended`` preset on plants 1-5 x weight sets I-IV (IV: seed 0),
       the table entries of tables 6.1-6.10 and one figure per case;
    2. random weight sets (set IV) for seeds A..B-1 (default 0:100) per plant
       and method: success rates;
    3. an ablation architecture x estimator x forgetting x reset, and the
       readings of the MRLS term (error posterior/prior, scale), on random seeds;
    4. ``summary.json`` and ``report.md`` in DIR.
``sernn-bench sensitivity [--seeds A:B] [--presets a,b] [--out DIR]``
    success rates against the activation slope a, saturation b, p0, the
    hidden teaching-signal damping and the linearisation.
``sernn-bench variants [--seeds A:B] [--out DIR]``
    success rates of named combinations of readings and extensions.
``sernn-bench timing [--steps N]``
    median time per online step (single layer P = 3, two-layer plant-5 net, the
    node's guarded step) beside padasip FilterRLS and a bare numpy RLS of the
    same size (:mod:`sernn_bench.timing_bench`).
``sernn-bench loop [--duration S] [--rounds N]``
    the recorded three-process lockstep loop over DDS beside a bare
    three-process rclpy ring, and the in-process loop (:mod:`sernn_bench.loop_bench`).
``sernn-bench batch [--duration S] [--sizes 1,10,100,1000]``
    samples/s of batched runs (:mod:`sernn_experiment.batched_loop`) beside the
    single-run in-process loop measured in the same command
    (:mod:`sernn_bench.batch_bench`).

The commands and their command line are here (:func:`main` registers each
sub-command with the function it runs); the report and the JSON form of
the summary are in :mod:`sernn_bench.bench_report`, the figures in
:mod:`sernn_bench.bench_plots`.
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from sernn_bench.bench_plots import figure_case
from sernn_bench.bench_report import fmt, METHODS, report_markdown, THESIS_CLAIM
from sernn_ident import strict_json
from sernn_ident.benchmarks import PLANTS, benchmark_data
from sernn_ident.config import load_preset
from sernn_ident.network import build_network
from sernn_ident.online import run_online, score
from sernn_ident.weights import WEIGHT_SETS

PRESET_OF = {'conventional': 'thesis_conventional', 'proposed': 'thesis_proposed',
             'recommended': 'recommended'}


def _seeds(text):
    a, b = text.split(':')
    return list(range(int(a), int(b)))


def _progress(msg):
    print(msg, flush=True)


def run_case(cfg, plant, init, data_cache):
    """Run one identification case; returns (run, score)."""
    u, y = data_cache[plant]
    net = build_network(y.shape[1], u.shape[1], cfg, init)
    run = run_online(net, u, y)
    return run, score(run)


def reproduce(args):
    out = Path(args.out)
    (out / 'figures').mkdir(parents=True, exist_ok=True)
    seeds = _seeds(args.seeds) if args.seeds else list(range(10 if args.quick else 100))
    abl_seeds = seeds[:args.ablation_seeds if args.ablation_seeds else (3 if args.quick else 10)]
    t_start = time.time()
    cfgs = {m: load_preset(PRESET_OF[m]) for m in METHODS}
    data = {p: benchmark_data(p) for p in PLANTS}
    summary = {'config': {m: cfgs[m].to_dict() for m in METHODS},
               'weight_sets': {}, 'cases': {}, 'random_seeds': {}, 'ablation': [],
               'mrls_readings': [], 'vff_readings': [],
               'thesis_claim_successes_of_20': THESIS_CLAIM}
    # 1. fixed cases --------------------------------------------------------------
    _progress('[1/4] plants 1-5 x weight sets I-IV (IV = seed 0), three methods')
    for m in METHODS:
        summary['cases'][m] = {}
    for plant in PLANTS:
        for ws in WEIGHT_SETS:
            runs = {}
            for m in METHODS:
                init = np.random.default_rng(0) if ws == 'IV' else ws
                run, s = run_case(cfgs[m], plant, init, data)
                runs[m] = run
                summary['cases'][m].setdefault(str(plant), {})[ws] = s
                if ws != 'IV' and m == 'proposed':
                    net = build_network(data[plant][1].shape[1], data[plant][0].shape[1],
                                        cfgs[m], ws)
                    summary['weight_sets'].setdefault(str(plant), {})[ws] = {
                        k: np.round(v, 6).tolist() for k, v in net.weights.items()}
            _progress(f'  plant {plant} set {ws:>3}: ' + '  '.join(
                f'{m} ss={fmt(summary["cases"][m][str(plant)][ws]["ss_error_max"])}'
                f'{"" if summary["cases"][m][str(plant)][ws]["identifiable"] else " (lost)"}'
                for m in METHODS))
            if not args.no_figures:
                figure_case(out / 'figures' / f'plant{plant}_set{ws}.png', plant, ws, runs)
    # 2. random seeds ---------------------------------------------------------------
    _progress(f'[2/4] random weight sets, seeds {seeds[0]}..{seeds[-1]} ({len(seeds)} per plant)')
    for m in METHODS:
        summary['random_seeds'][m] = {}
        for plant in PLANTS:
            ok = ident = 0
            ss = []
            for sd in seeds:
                _, s = run_case(cfgs[m], plant, np.random.default_rng(sd), data)
                ok += s['success']
                ident += s['identifiable']
                ss.append(s['ss_error_max'])
            summary['random_seeds'][m][str(plant)] = dict(
                n=len(seeds), success_rate=ok / len(seeds), identifiable_rate=ident / len(seeds),
                ss_error_max_median=float(np.median(ss)))
            _progress(f'  {m:>12} plant {plant}: success {ok}/{len(seeds)}, '
                      f'identifiable {ident}/{len(seeds)}  ({time.time() - t_start:.0f} s)')
    # 3. ablation ---------------------------------------------------------------------
    _progress(f'[3/4] ablation on {len(abl_seeds)} random seeds per plant')
    base = cfgs['proposed']
    for arch in ('two_layer', 'conventional'):
        for est in ('srls', 'mrls'):
            for forg in ('constant', 'variable'):
                for reset in (35, 0):
                    cfg = base.replace(network=arch, estimator=est, forgetting=forg,
                                       reset_period=reset)
                    row = _sweep(cfg, abl_seeds, data)
                    row.update(network=arch, estimator=est, forgetting=forg, reset_period=reset)
                    summary['ablation'].append(row)
                    _progress(f'  {arch:>12} {est} {forg:>8} r={reset:>2}: success '
                              f'{row["success_rate"]:.2f}, identifiable '
                              f'{row["identifiable_rate"]:.2f}')
    for forg in ('variable', 'constant'):
        for err_reading in ('posterior', 'prior'):
            for scale, q_reset in ((1.0, 'none'), (1.0, 'zero'), (0.1, 'none'), (0.01, 'none'),
                                   (0.0, 'none')):
                if scale == 0.0 and err_reading == 'prior':
                    continue            # scale 0 is SRLS whatever the reading
                cfg = base.replace(mrls_error=err_reading, mrls_scale=scale, forgetting=forg,
                                   mrls_q_reset=q_reset)
                row = _sweep(cfg, abl_seeds, data)
                row.update(forgetting=forg, mrls_error=err_reading, mrls_scale=scale,
                           mrls_q_reset=q_reset)
                summary['mrls_readings'].append(row)
                _progress(f'  MRLS {forg:>8} {err_reading:>9} scale {scale:<4} Q reset '
                          f'{q_reset:>4}: success {row["success_rate"]:.2f}')
    for rule in ('figures', 'pseudocode', 'change'):
        cfg = base.replace(estimator='srls', forgetting='variable', vff_rule=rule)
        row = _sweep(cfg, abl_seeds, data)
        row.update(vff_rule=rule)
        summary['vff_readings'].append(row)
        _progress(f'  SRLS + VFF rule {rule:>10}: success {row["success_rate"]:.2f}')
    # PUMA identification of 5.4.6 (figs. 42-49) ---------------------------------------
    try:
        from sernn_bench.puma_identification import compare_forgetting, figures
        runs, metrics = compare_forgetting(cfgs['proposed'])
        summary['puma_5_4_6'] = metrics
        if not args.no_figures:
            figures(str(out / 'figures' / 'puma'), runs)
        _progress('  PUMA 5.4.6: ' + '; '.join(
            f'{k}: last-30% rms {np.round(v["rms_last_30pct"], 6).tolist()}'
            for k, v in metrics.items()))
    except ImportError as exc:
        summary['puma_5_4_6'] = f'skipped: {exc}'
        _progress(f'  PUMA 5.4.6 skipped ({exc})')
    # 4. write ------------------------------------------------------------------------
    _progress('[4/4] writing summary.json and report.md')
    summary['elapsed_s'] = time.time() - t_start
    with open(out / 'summary.json', 'w') as fh:
        fh.write(strict_json.dumps(summary) + '\n')
    report = report_markdown(summary)
    with open(out / 'report.md', 'w') as fh:
        fh.write(report)
    print(report)
    _progress(f'done in {summary["elapsed_s"]:.0f} s; results in {out}')
    return 0


def _sweep(cfg, seeds, data):
    per_plant = {}
    ok_all = id_all = 0
    for plant in PLANTS:
        ok = ident = 0
        for sd in seeds:
            _, s = run_case(cfg, plant, np.random.default_rng(sd), data)
            ok += s['success']
            ident += s['identifiable']
        per_plant[str(plant)] = ok / len(seeds)
        ok_all += ok
        id_all += ident
    n = len(seeds) * len(PLANTS)
    return dict(success_rate=ok_all / n, identifiable_rate=id_all / n,
                success_per_plant=per_plant, n_runs=n)


def sensitivity(args):
    """Success rate of presets against a, b, p0, the teaching damping and the linearisation."""
    seeds = _seeds(args.seeds)
    data = {p: benchmark_data(p) for p in PLANTS}
    rows = []
    for preset in args.presets.split(','):
        base = load_preset(preset)
        for key, values in (('activation_a', (0.5, 1.0, 2.0)), ('activation_b', (2.0, 3.0, 5.0)),
                            ('p0', (10.0, 100.0, 1000.0)),
                            ('teaching_damping', (0.0, 1e-3, 1e-2, 3e-2, 1e-1)),
                            ('linearisation', ('linear_observation', 'taylor'))):
            for v in values:
                row = _sweep(base.replace(**{key: v}), seeds, data)
                row.update(preset=preset, option=key, value=v)
                rows.append(row)
                _progress(f'{preset:>20} {key}={v:<7}: success {row["success_rate"]:.2f}, '
                          f'identifiable {row["identifiable_rate"]:.2f}  per plant '
                          + ' '.join(f'{x:.2f}' for x in row['success_per_plant'].values()))
    if args.out:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        with open(Path(args.out) / 'sensitivity.json', 'w') as fh:
            fh.write(strict_json.dumps(rows) + '\n')
    return 0


VARIANTS = (
    ('proposed (thesis preset)', 'thesis_proposed', {}),
    ('proposed + damped teaching', 'thesis_proposed', dict(teaching_damping=0.03)),
    ('proposed + VFF pseudocode', 'thesis_proposed', dict(vff_rule='pseudocode')),
    ('proposed + VFF change', 'thesis_proposed', dict(vff_rule='change')),
    ('proposed + Q reset', 'thesis_proposed', dict(mrls_q_reset='zero')),
    ('proposed + VFF change + Q reset + damped', 'thesis_proposed',
     dict(vff_rule='change', mrls_q_reset='zero', teaching_damping=0.03)),
    ('recommended', 'recommended', {}),
    ('recommended + MRLS', 'recommended', dict(estimator='mrls')),
    ('recommended + MRLS + Q reset', 'recommended', dict(estimator='mrls', mrls_q_reset='zero')),
    ('recommended + MRLS scale 0.01', 'recommended', dict(estimator='mrls', mrls_scale=0.01)),
    ('recommended + VFF change', 'recommended', dict(forgetting='variable', vff_rule='change')),
    ('recommended + MRLS + VFF change + Q reset', 'recommended',
     dict(estimator='mrls', forgetting='variable', vff_rule='change', mrls_q_reset='zero')),
    ('recommended, conventional architecture', 'recommended', dict(network='conventional')),
    ('conventional (thesis preset) + damped teaching', 'thesis_conventional',
     dict(teaching_damping=0.03)),
)


def variants(args):
    """Success rates of named combinations of readings and extensions (random seeds)."""
    seeds = _seeds(args.seeds)
    data = {p: benchmark_data(p) for p in PLANTS}
    rows = []
    for name, preset, changes in VARIANTS:
        row = _sweep(load_preset(preset).replace(**changes), seeds, data)
        row.update(name=name, preset=preset, changes=changes)
        rows.append(row)
        _progress(f'{name:48s}: success {row["success_rate"]:.2f}, identifiable '
                  f'{row["identifiable_rate"]:.2f}  per plant '
                  + ' '.join(f'{x:.2f}' for x in row['success_per_plant'].values()))
    if args.out:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        with open(Path(args.out) / 'variants.json', 'w') as fh:
            fh.write(strict_json.dumps(rows) + '\n')
    return 0


def timing(args):
    """Time per online step beside its RLS baselines (:mod:`sernn_bench.timing_bench`)."""
    from sernn_bench.timing_bench import timing as run_timing
    return run_timing(args)


def main(argv=None):
    """Entry point of ``sernn-bench``: one sub-parser per command, each naming its function."""
    parser = argparse.ArgumentParser(prog='sernn-bench', description=__doc__.split('\n')[0])
    sub = parser.add_subparsers(dest='cmd', required=True)
    rp = sub.add_parser('reproduce', help='tables 6.1-6.10, random seeds, ablation')
    rp.set_defaults(command=reproduce)
    rp.add_argument('--seeds', help='random seeds A:B (default 0:100, --quick 0:10)')
    rp.add_argument('--out', default='bench_out/ch6', help='output directory')
    rp.add_argument('--quick', action='store_true', help='fewer seeds')
    rp.add_argument('--ablation-seeds', type=int, default=None,
                    help='seeds per plant in the ablation (default 10, --quick 3)')
    rp.add_argument('--no-figures', action='store_true')
    sp = sub.add_parser('sensitivity', help='success rate against a, b, p0, teaching damping, '
                        'linearisation')
    sp.set_defaults(command=sensitivity)
    sp.add_argument('--seeds', default='0:10')
    sp.add_argument('--presets', default='recommended,thesis_proposed')
    sp.add_argument('--out', default=None)
    vp = sub.add_parser('variants', help='named combinations of readings and extensions')
    vp.set_defaults(command=variants)
    vp.add_argument('--seeds', default='0:10')
    vp.add_argument('--out', default=None)
    tp = sub.add_parser('timing', help='median time per online step')
    tp.set_defaults(command=timing)
    tp.add_argument('--steps', type=int, default=10000)
    from sernn_bench import batch_bench, learners_bench, loop_bench, suite_bench
    suite_bench.add_parser(sub)
    loop_bench.add_parser(sub)
    batch_bench.add_parser(sub)
    learners_bench.add_parser(sub).set_defaults(command=learners_bench.main)
    args = parser.parse_args(argv)
    return args.command(args)


if __name__ == '__main__':
    sys.exit(main())
