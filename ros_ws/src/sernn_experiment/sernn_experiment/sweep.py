"""Sweep of the in-process closed loop: seeds x references x conditions x controllers.

    python -m sernn_experiment.sweep [--quick] [--seeds 50] [--workers N | --serial |
                                     --scheduler ADDRESS] [--out results/sweep]
                                     [--ablation] [--duration 20]
                                     [--batched [pinocchio|closed_form]] [--batch-size 250]

* conditions: ``7.4.1`` and ``7.4.2`` (simulator and identifier sections of
  ``thesis_7_4_1.yaml`` / ``thesis_7_4_2.yaml``), or any scenario file (name
  or path) whose sim section names an arm, e.g. ``arm_ur5`` (its sim and
  identifier sections; its ``tuned_pd`` gains replace the PUMA 3's under the
  hand-tuned entries: the ``pd`` baseline, ``loq_puma3``); ``sweep.md`` then
  adds a per-arm table;
* references given ``relative_to: joint_limits`` serve every arm;
* references: the ``reference`` sections of the five scenario files
  ``REFERENCES`` (each run under both conditions);
* controllers: ``CONTROLLERS`` (LOQ default, LOQ with the hand-tuned
  start-up PD, LOQ thesis pure law, PD, computed torque); ``--ablation``
  adds ``ABLATIONS`` (the pure law plus one measure, the hand-tuned
  default minus one measure, the thesis's identifier reading; an entry's
  ``_identifier`` key holds identifier overrides, its ``_input_signal`` the
  identifier's input, ``_sim`` simulator changes);
  the catalogue is data, in :mod:`sernn_experiment.sweep_catalogue`;
* seeds 1..N (noise, initial weights, dither).

Writes ``sweep.json`` (every run's metrics) and ``sweep.md`` (median and
worst per condition and controller) into ``--out``; progress on stderr.
The runs execute on a local Dask cluster (``--workers N``, under ``nice``),
a Dask scheduler (``--scheduler ADDRESS``) or serially in this process
(``--serial``): :mod:`sernn_experiment.sweep_engine`.  ``--batched`` runs
the runs of one condition and controller together
(:func:`sernn_experiment.batched_loop.run_batch`, at most ``--batch-size``
a batch, each batch one task of the engine; the single simulators as the
arms unless ``--batched closed_form``); a group ``run_batch`` refuses (e.g.
computed torque, an arm other than puma3 with the closed-form arms) runs
one by one, said on stderr.
"""

import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from sernn_ident import strict_json

from sernn_experiment.cli_errors import CommandParser, positive_float, positive_int
from sernn_experiment import sweep_engine

from sernn_experiment.sweep_catalogue import (
    ABLATIONS, ALL_CONTROLLERS, CONDITIONS, CONTROLLERS, REFERENCES)

#: metrics tabulated (name, unit, lower is better)
TABLE = (('rms_true_position', 'rad'), ('rms_estimated_position', 'rad'),
         ('rms_true_velocity', 'rad/s'), ('dead_reckoning_floor', 'rad'),
         ('time_to_reach', 's'), ('torque_rms', 'N m'), ('payload_compensation_time', 's'),
         ('du_rms', 'N m'), ('torque_rate_rms', 'N m/s'), ('power_above', 'share'),
         ('limit_fraction', 'share'))
#: per-joint smoothness metrics of the smoothness table (``<name>_j1`` ... in a run's metrics)
SMOOTHNESS = ('du_rms', 'power_above', 'limit_fraction')


#: Presets with gains tuned by hand (for the PUMA 3): on a scenario with a ``tuned_pd``
#: section, the arm's own tuning replaces the PUMA 3's under them.  Under ``default`` (nothing
#: per arm) it is never used.
TUNED_PRESETS = ('puma3', 'thesis')


def _with_arm_tuning(ctrl, tuned_pd):
    """Catalogue entry ``ctrl`` with the scenario's ``tuned_pd`` gains, where its preset is
    one of :data:`TUNED_PRESETS` and neither the entry nor the preset's own law (the thesis
    law has no dither) sets them."""
    from loq_controller.controller import PRESETS, PUMA3
    name = ctrl.get('preset', 'default')
    if name not in TUNED_PRESETS:
        return dict(ctrl)
    fixed = {k for k, v in PRESETS[name].items() if k not in PUMA3 or PUMA3[k] != v}
    kept = {k: v for k, v in tuned_pd.items() if k not in fixed}
    return dict(kept, **ctrl)


def identifier_changes(ctrl):
    """The identifier section changes of catalogue entry ``ctrl`` (its ``_identifier``
    overrides and ``_input_signal``, popped), or None."""
    over = ctrl.pop('_identifier', None)
    signal = ctrl.pop('_input_signal', None)
    ident = {'overrides': over} if over else {}
    if signal:
        ident['input_signal'] = signal
    return ident or None


def _scenario(task):
    """The scenario of one sweep task ``(condition, reference, controller, seed, duration)``."""
    from .scenario import load_scenario

    condition, reference, controller, seed, duration = task
    base = load_scenario(CONDITIONS.get(condition, condition))
    ref = load_scenario(reference).reference
    ctrl = _with_arm_tuning(ALL_CONTROLLERS[controller], base.tuned_pd)
    from loq_controller.controller import PUMA3
    if ctrl.get('preset') in TUNED_PRESETS and not base.tuned_pd \
            and base.controller['n_joints'] != len(PUMA3['pd_kp']):
        raise ValueError(f'{controller} is tuned by hand (for the PUMA 3): the scenario '
                         f"{condition} needs a tuned_pd section (pd_kp, pd_kd, "
                         f"dither_amplitude for its {base.controller['n_joints']} joints)")
    ident = identifier_changes(ctrl)
    sim = ctrl.pop('_sim', None)
    return base.with_changes(seed=seed, reference=ref, duration=duration, controller=ctrl,
                             identifier=ident, sim=sim,
                             name=f'{condition}/{reference}/{controller}/{seed}')


def _record(task, metrics, error, wall):
    """The sweep.json record of one run."""
    condition, reference, controller, seed, _ = task
    metrics = {k: (float(v) if isinstance(v, (float, np.floating)) else v)
               for k, v in metrics.items()}
    return {'condition': condition, 'reference': reference, 'controller': controller,
            'seed': seed, 'wall_s': wall, 'error': error, 'metrics': metrics}


def _run_one(task):
    """Worker: one run -> its record (task, metrics)."""
    from .closed_loop import run

    sc = _scenario(task)
    t0 = time.perf_counter()
    try:
        metrics = run(sc).metrics
        error = ''
    except Exception as exc:     # a run that raises is a failed run, reported, not hidden
        metrics = {'diverged': True}
        error = f'{type(exc).__name__}: {exc}'
    return _record(task, metrics, error, time.perf_counter() - t0)


def _run_batch(job):
    """Worker: ``(tasks, dynamics)`` of one batch -> their records, in order
    (:func:`sernn_experiment.batched_loop.run_batch`; ``wall_s`` is the batch's
    wall time over its runs)."""
    from .batched_loop import run_batch

    tasks, dynamics = job
    t0 = time.perf_counter()
    try:
        results = run_batch([_scenario(t) for t in tasks], dynamics=dynamics)
        metrics, errors = [r.metrics for r in results], [''] * len(tasks)
    except Exception as exc:     # the whole batch failed: each run reported failed
        metrics = [{'diverged': True}] * len(tasks)
        errors = [f'{type(exc).__name__}: {exc}'] * len(tasks)
    wall = (time.perf_counter() - t0) / len(tasks)
    return [_record(t, m, e, wall) for t, m, e in zip(tasks, metrics, errors)]


def batch_jobs(tasks, dynamics, size):
    """Group the tasks into batches of equal shape (one condition, controller and
    duration; references and seeds vary), at most ``size`` runs each.

    Returns ``(jobs, single, reasons)``: the batches ``(tasks, dynamics)``, the tasks
    :func:`~sernn_experiment.batched_loop.run_batch` refuses (run one by one) and
    per refused group the reason (its ``ValueError``).
    """
    from .batched_loop import check_batch

    groups = {}
    for task in tasks:
        condition, _, controller, _, duration = task
        groups.setdefault((condition, controller, duration), []).append(task)
    jobs, single, reasons = [], [], {}
    for key, group in groups.items():
        try:
            check_batch([_scenario(group[0])], dynamics)
        except ValueError as error:
            single += group
            reasons[key] = str(error)
            continue
        for i in range(0, len(group), size):
            jobs.append((group[i:i + size], dynamics))
    return jobs, single, reasons


def _map_runs(tasks, args):
    """Every task's record, in task order: one by one, or (``--batched``) in batches."""
    if not args.batched:
        return sweep_engine.map_tasks(_run_one, tasks, args, say=_say)
    jobs, single, reasons = batch_jobs(tasks, args.batched, args.batch_size)
    for (condition, controller, _), reason in reasons.items():
        _say(f'[sweep] {condition}/{controller}: run one by one ({reason})')
    _say(f'[sweep] {sum(len(j[0]) for j in jobs)} runs in {len(jobs)} batches '
         f'({args.batched} arms), {len(single)} one by one')
    records = [r for batch in sweep_engine.map_tasks(_run_batch, jobs, args, say=_say,
                                                     what='batches') for r in batch]
    records += sweep_engine.map_tasks(_run_one, single, args, say=_say) if single else []
    order = {task[:4]: i for i, task in enumerate(tasks)}
    return sorted(records, key=lambda r: order[(r['condition'], r['reference'],
                                                r['controller'], r['seed'])])


def _payload_one(task):
    """Worker: the counterfactual payload effect of one 7.4.2 run."""
    from .closed_loop import payload_effect
    from .scenario import load_scenario

    reference, controller, seed, duration = task
    ctrl = dict(ALL_CONTROLLERS[controller])
    ident = identifier_changes(ctrl)
    sc = load_scenario(CONDITIONS['7.4.2']).with_changes(
        seed=seed, reference=load_scenario(reference).reference, duration=duration,
        controller=ctrl, identifier=ident)
    try:
        eff = payload_effect(sc)
        error = ''
    except Exception as exc:
        eff = {'payload_excess_peak': float('inf'), 'payload_settle_time': float('inf')}
        error = f'{type(exc).__name__}: {exc}'
    return {'reference': reference, 'controller': controller, 'seed': seed, 'error': error,
            'payload_excess_peak': eff['payload_excess_peak'],
            'payload_settle_time': eff['payload_settle_time']}


def payload_markdown(records, header):
    """Table of the counterfactual payload effect per controller."""
    groups = {}
    for r in records:
        groups.setdefault(r['controller'], []).append(r)
    lines = [f'# Payload compensation (counterfactual)\n\n{header}\n',
             'Excess of the controller\'s own tracking-error level (0.2 s moving RMS of '
             'max |Y - q_d|) with the 2.3 kg pick-up at 3 s over the same run without it; '
             'settle = time until the excess stays below 0.005 rad for 0.3 s (searched over '
             '1.5 s after the pick-up; later differences are the two runs\' learning paths '
             'drifting apart, not the payload).\n',
             '| controller | runs | excess peak median / worst [rad] | settle median / worst [s] '
             '| settled within 0.5 s |', '|---|---|---|---|---|']
    for c, rs in sorted(groups.items()):
        p = np.array([r['payload_excess_peak'] for r in rs], dtype=float)
        s = np.array([r['payload_settle_time'] for r in rs], dtype=float)
        lines.append(f'| {c} | {len(rs)} | {_fmt(float(np.median(p)))} / {_fmt(float(np.max(p)))} '
                     f'| {_fmt(float(np.median(s)))} / {_fmt(float(np.max(s)))} '
                     f'| {int(np.sum(s <= 0.5))} / {len(rs)} |')
    return '\n'.join(lines) + '\n'


def _fmt(x):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return 'n/a'
    if isinstance(x, float) and math.isinf(x):
        return 'inf'
    return f'{x:.4g}'


def summarise(records):
    """Group records by (condition, controller): counts, median and worst of :data:`TABLE`.

    Returns
    -------
    list of dict
    """
    groups = {}
    for r in records:
        groups.setdefault((r['condition'], r['controller']), []).append(r)
    rows = []
    for (condition, controller), rs in sorted(groups.items()):
        m = [r['metrics'] for r in rs]
        row = {'condition': condition, 'controller': controller, 'runs': len(rs),
               'diverged': sum(bool(x.get('diverged')) for x in m),
               'saturated_long': sum(bool(x.get('saturated_long')) for x in m),
               'errors': sum(bool(r['error']) for r in rs)}
        for name, _ in TABLE:
            vals = np.array([x.get(name, np.nan) for x in m], dtype=float)
            finite = vals[~np.isnan(vals)]
            row[f'{name}_median'] = float(np.median(finite)) if finite.size else float('nan')
            row[f'{name}_worst'] = float(np.max(finite)) if finite.size else float('nan')
        rmsq = np.array([x.get('rms_true_position', np.inf) for x in m], dtype=float)
        floor = np.array([x.get('dead_reckoning_floor', np.nan) for x in m], dtype=float)
        with np.errstate(invalid='ignore', divide='ignore'):
            ratio = rmsq / floor
        ok = np.isfinite(ratio)
        row['true_over_floor_median'] = float(np.median(ratio[ok])) if ok.any() else float('nan')
        rows.append(row)
    return rows


def per_reference(records):
    """Median true / estimated position RMS and divergences per condition, reference, controller.

    Returns
    -------
    list of dict
    """
    groups = {}
    for r in records:
        groups.setdefault((r['condition'], r['reference'], r['controller']), []).append(
            r['metrics'])
    rows = []
    for (condition, reference, controller), m in sorted(groups.items()):
        q = np.array([x.get('rms_true_position', np.inf) for x in m], dtype=float)
        y = np.array([x.get('rms_estimated_position', np.inf) for x in m], dtype=float)
        rows.append({'condition': condition, 'reference': reference, 'controller': controller,
                     'runs': len(m), 'diverged': sum(bool(x.get('diverged')) for x in m),
                     'rms_true_position_median': float(np.median(q)),
                     'rms_estimated_position_median': float(np.median(y)),
                     'fallbacks_mean': float(np.mean([x.get('fallbacks', 0) for x in m]))})
    return rows


def per_arm(records):
    """Per condition that is not a thesis condition (an arm) and controller: the issue-12 table.

    Returns
    -------
    list of dict
        runs, divergences, medians of true / own-estimate position RMS and of the
        dead-reckoning floor, median saturation fraction, mean fallbacks.
    """
    groups = {}
    for r in records:
        if r['condition'] not in CONDITIONS:
            groups.setdefault((r['condition'], r['controller']), []).append(r['metrics'])
    rows = []
    for (condition, controller), m in sorted(groups.items()):
        def median(name):
            return float(np.median([x.get(name, np.inf) for x in m]))
        rows.append({'condition': condition, 'controller': controller, 'runs': len(m),
                     'diverged': sum(bool(x.get('diverged')) for x in m),
                     'true': median('rms_true_position'),
                     'own': median('rms_estimated_position'),
                     'floor': median('dead_reckoning_floor'),
                     'saturation': median('saturation_fraction'),
                     'fallbacks': float(np.mean([x.get('fallbacks', 0) for x in m]))})
    return rows


def smoothness(records):
    """Per condition and controller: medians of true position RMS and of :data:`SMOOTHNESS`.

    Returns
    -------
    list of dict
        ``true`` (median true position RMS), ``floor``, and for each name of
        :data:`SMOOTHNESS` the list of per-joint medians.
    """
    groups = {}
    for r in records:
        groups.setdefault((r['condition'], r['controller']), []).append(r['metrics'])
    rows = []
    for (condition, controller), m in sorted(groups.items()):
        def median(name):
            vals = np.array([x.get(name, np.nan) for x in m], dtype=float)
            vals = vals[~np.isnan(vals)]
            return float(np.median(vals)) if vals.size else float('nan')
        row = {'condition': condition, 'controller': controller, 'runs': len(m),
               'diverged': sum(bool(x.get('diverged')) for x in m),
               'true': median('rms_true_position'), 'own': median('rms_estimated_position'),
               'floor': median('dead_reckoning_floor'),
               'cutoff': median('power_cutoff')}
        joints = sorted({int(k.rsplit('_j', 1)[1]) for x in m for k in x
                         if k.startswith('du_rms_j')})
        for name in SMOOTHNESS:
            row[name] = [median(f'{name}_j{j}') for j in joints]
        rows.append(row)
    return rows


def smoothness_markdown(rows):
    """The smoothness table (issue 17) as markdown lines."""
    cutoff = next((r['cutoff'] for r in rows if not math.isnan(r['cutoff'])), 10.0)
    lines = ['\n## Torque smoothness (medians; per joint 1 / 2 / ...)\n',
             '| condition | controller | runs | diverged | true position RMS [rad] | '
             'own estimate [rad] | floor [rad] | dU RMS per sample [N m] | '
             f'power > {cutoff:g} Hz | at a limit |', '|' + '---|' * 10]
    for r in rows:
        def joints(name, fmt):
            return ' / '.join('n/a' if math.isnan(v) else format(v, fmt) for v in r[name])
        lines.append(f"| {r['condition']} | {r['controller']} | {r['runs']} | "
                     f"{r['diverged']} | {_fmt(r['true'])} | {_fmt(r['own'])} | "
                     f"{_fmt(r['floor'])} | {joints('du_rms', '.3g')} | "
                     f"{joints('power_above', '.2f')} | {joints('limit_fraction', '.3f')} |")
    return lines


def markdown(rows, header, ref_rows=(), arm_rows=(), smooth_rows=()):
    """The summary as a markdown document."""
    lines = [f'# Closed-loop sweep\n\n{header}\n',
             'Median / worst over all runs of a condition and controller (worst = max; '
             '`inf` = a run that diverged). Errors after 0.5 s; see '
             '`sernn_experiment/metrics.py` for the definitions.\n']
    cols = ['condition', 'controller', 'runs', 'diverged', 'sat. >0.5 s']
    cols += [f'{n} [{u}]' for n, u in TABLE] + ['true/floor']
    lines.append('| ' + ' | '.join(cols) + ' |')
    lines.append('|' + '---|' * len(cols))
    for r in rows:
        cells = [r['condition'], r['controller'], str(r['runs']), str(r['diverged']),
                 str(r['saturated_long'])]
        cells += [f"{_fmt(r[f'{n}_median'])} / {_fmt(r[f'{n}_worst'])}" for n, _ in TABLE]
        cells.append(_fmt(r['true_over_floor_median']))
        lines.append('| ' + ' | '.join(cells) + ' |')
    if smooth_rows:
        lines += smoothness_markdown(smooth_rows)
    if ref_rows:
        lines.append('\n## Per reference (medians)\n')
        lines.append('| condition | reference | controller | runs | diverged | '
                     'rms_true_position [rad] | rms_estimated_position [rad] | '
                     'fallbacks (mean) |')
        lines.append('|' + '---|' * 8)
        for r in ref_rows:
            lines.append(f"| {r['condition']} | {r['reference']} | {r['controller']} | "
                         f"{r['runs']} | {r['diverged']} | "
                         f"{_fmt(r['rms_true_position_median'])} | "
                         f"{_fmt(r['rms_estimated_position_median'])} | "
                         f"{r['fallbacks_mean']:.2f} |")
    if arm_rows:
        lines.append('\n## Per arm (medians over seeds x references)\n')
        lines.append('| arm scenario | controller | runs | diverged | true [rad] | own [rad] | '
                     'floor [rad] | saturation fraction | fallbacks (mean) |')
        lines.append('|' + '---|' * 9)
        for r in arm_rows:
            lines.append(f"| {r['condition']} | {r['controller']} | {r['runs']} | "
                         f"{r['diverged']} | {_fmt(r['true'])} | {_fmt(r['own'])} | "
                         f"{_fmt(r['floor'])} | {_fmt(r['saturation'])} | "
                         f"{r['fallbacks']:.2f} |")
    return '\n'.join(lines) + '\n'


def _say(line):
    print(line, file=sys.stderr, flush=True)


def main(argv=None):
    parser = CommandParser(prog='sernn-experiment sweep', description=__doc__.split('\n')[0])
    parser.add_argument('--quick', action='store_true',
                        help='3 seeds, 6 s runs (a smoke test of the whole pipeline)')
    parser.add_argument('--seeds', type=positive_int, default=50, help='seeds 1..N (default 50)')
    parser.add_argument('--duration', type=positive_float, default=20.0, help='run length [s]')
    sweep_engine.add_arguments(parser)
    parser.add_argument('--ablation', action='store_true',
                        help='add the one-measure-on / one-measure-off controllers')
    parser.add_argument('--ablation-seeds', type=positive_int, default=None,
                        help='seeds for the ablation controllers (default: --seeds)')
    parser.add_argument('--controllers', nargs='*', default=None,
                        help=f'subset of {list(ALL_CONTROLLERS)}')
    parser.add_argument('--conditions', nargs='*', default=list(CONDITIONS),
                        help=f'of {list(CONDITIONS)}, or arm scenario files (e.g. arm_ur5)')
    parser.add_argument('--references', nargs='*', default=list(REFERENCES),
                        help=f'subset of {list(REFERENCES)}')
    parser.add_argument('--batched', nargs='?', const='pinocchio', default=None,
                        choices=('pinocchio', 'closed_form'),
                        help='run equal-shape runs (one condition and controller) together '
                             '(sernn_experiment.batched_loop): with the single simulators as '
                             'the arms (pinocchio, the default: the serial sweep\'s numbers '
                             'exactly) or the closed-form arms (closed_form: faster for large '
                             'batches, equal within rounding that the thesis law amplifies); '
                             'what run_batch refuses runs one by one')
    parser.add_argument('--batch-size', type=positive_int, default=250,
                        help='most runs per batch (default 250)')
    parser.add_argument('--out', default='results/sweep', help='output folder')
    parser.add_argument('--from-json', nargs='*', default=None, metavar='SWEEP_JSON',
                        help='no runs: merge these sweep.json files and write the tables')
    parser.add_argument('--payload-effect', action='store_true',
                        help='instead: the counterfactual payload effect (7.4.2, with and '
                             'without the pick-up, 6 s runs) -> payload.md / payload.json')
    args = parser.parse_args(argv)
    if not args.from_json:
        sweep_engine.check(args)
    if args.payload_effect:
        controllers = args.controllers or ['loq_default', 'loq_puma3', 'pd', 'computed_torque']
        tasks = [(ref, c, seed, min(args.duration, 6.0)) for c in controllers
                 for ref in args.references for seed in range(1, args.seeds + 1)]
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        print(f'[sweep] payload effect: {len(tasks)} run pairs', file=sys.stderr, flush=True)
        records = sweep_engine.map_tasks(_payload_one, tasks, args, say=_say, what='pairs')
        cmd = 'python -m sernn_experiment.sweep ' + ' '.join(
            argv if argv is not None else sys.argv[1:])
        text = payload_markdown(records, f'Command: `{cmd.strip()}`  \n{len(records)} pairs.')
        (out / 'payload.md').write_text(text)
        (out / 'payload.json').write_text(strict_json.dumps({'command': cmd, 'runs': records}))
        print(text)
        return 0
    if args.from_json:
        records, commands = [], []
        for path in args.from_json:
            data = json.loads(Path(path).read_text())
            records += data['runs']
            commands.append(data.get('command', ''))
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        rows = summarise(records)
        header = 'Commands: ' + '; '.join(f'`{c.strip()}`' for c in commands) + \
            f'  \n{len(records)} runs.'
        text = markdown(rows, header, per_reference(records), per_arm(records),
                        smoothness(records))
        (out / 'sweep.md').write_text(text)
        (out / 'sweep.json').write_text(strict_json.dumps({'command': commands, 'summary': rows,
                                                           'runs': records}))
        print(text)
        return 0
    if args.quick:
        args.seeds, args.duration = 3, 6.0
    controllers = args.controllers or (list(CONTROLLERS) + (list(ABLATIONS) if args.ablation
                                                            else []))
    for c in controllers:
        if c not in ALL_CONTROLLERS:
            parser.error(f'controller {c!r} is not allowed; expected one of '
                         f'{list(ALL_CONTROLLERS)}')
    from .scenario import load_scenario
    for condition in args.conditions:
        if condition not in CONDITIONS:
            try:
                load_scenario(condition)
            except (OSError, ValueError) as error:
                parser.error(f'condition {condition!r} is not allowed: {error}')
    tasks = []
    for controller in controllers:
        n = args.seeds
        if controller in ABLATIONS and args.ablation_seeds:
            n = args.ablation_seeds
        for condition in args.conditions:
            for reference in args.references:
                for seed in range(1, n + 1):
                    tasks.append((condition, reference, controller, seed, args.duration))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f'[sweep] {len(tasks)} runs ({len(controllers)} controllers, {args.conditions}, '
          f'{len(args.references)} references, {args.duration:g} s each), '
          f'{sweep_engine.describe(args)}',
          file=sys.stderr, flush=True)
    t0 = time.time()
    records = _map_runs(tasks, args)
    records.sort(key=lambda r: (r['condition'], r['controller'], r['reference'], r['seed']))
    rows = summarise(records)
    cmd = 'python -m sernn_experiment.sweep ' + ' '.join(argv if argv is not None
                                                         else sys.argv[1:])
    header = (f'Command: `{cmd.strip()}`  \n{len(records)} runs, seeds 1..{args.seeds}, '
              f'{args.duration:g} s each, references {", ".join(args.references)}; '
              f'wall time {time.time() - t0:.0f} s.')
    (out / 'sweep.json').write_text(strict_json.dumps({'command': cmd, 'summary': rows,
                                                       'runs': records}))
    text = markdown(rows, header, per_reference(records), per_arm(records),
                    smoothness(records))
    (out / 'sweep.md').write_text(text)
    print(text)
    print(f'[sweep] wrote {out / "sweep.md"} and {out / "sweep.json"}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
