#!/usr/bin/env python3
"""Benchmark (not a test): realtime runs over DDS beside a CPU-bound process.

For each seed: ``sernn-experiment run`` of a realtime scenario (default
``thesis_7_4_2_realtime``) with a ``python3 -c 'while 1: pass'`` process
running beside it (started and ended here, by its pid), once per controller
variant (each ``--snapshot-wait`` value, the controller's ``snapshot_wait``, and
each ``--revision-window`` value, its ``revision_window``, and each
``--thread-priority`` value, the nodes' ``SERNN_THREAD_PRIORITY``; interleaved
within the seed), and two in-process references of the same seed:

* lockstep: the in-process loop of the lockstep scenario (default
  ``thesis_7_4_2``), which equals the lockstep loop over DDS bit for bit
  (tests/test_lockstep_equals_in_process.py); the issue's goal is the
  realtime RMS within 1.5x of it;
* delayed: the in-process loop with ``command_delay=1`` and
  ``delay_compensation: predict``, which the realtime loop equals bit for bit
  when it keeps every deadline and uses every sample's own snapshot
  (tests/test_realtime_loop.py): what is the law's, not the timing's.

Prints one row per run and a summary per wait: divergences, true-position
RMS against lockstep and delayed, sense-to-command latency p50/p99, missed
deadlines, the commands that used the previous sample's snapshot and those
revised with their own (accepted by the sim before the latch / too late).

    python scripts/bench_realtime.py --runs 20 [--sample-time 0.002] [--duration 20]
        [--snapshot-wait 0.4,0] [--revision-window 0.6,0] [--thread-priority 50,0]
"""

import argparse
import contextlib
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np


def _ratio(a, b):
    return a / b if a is not None and b else np.inf


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--runs', type=int, default=20)
    parser.add_argument('--first-seed', type=int, default=1)
    parser.add_argument('--scenario', default='thesis_7_4_2_realtime')
    parser.add_argument('--lockstep', default='thesis_7_4_2')
    parser.add_argument('--duration', type=float, default=None)
    parser.add_argument('--sample-time', type=float, default=None,
                        help='Ts [s] of both (e.g. 0.002 for 500 Hz)')
    parser.add_argument('--snapshot-wait', default=None,
                        help="the controller's snapshot_wait values, comma-separated "
                             "(default: the node's default only)")
    parser.add_argument('--revision-window', default=None,
                        help="the controller's revision_window values, comma-separated")
    parser.add_argument('--thread-priority', default=None,
                        help='SERNN_THREAD_PRIORITY values of the nodes, comma-separated '
                             '(default: the runner\'s, 50 for a realtime run)')
    parser.add_argument('--no-hog', action='store_true')
    parser.add_argument('--json', help='write the rows here')
    args = parser.parse_args()
    from sernn_node_common.thread_priority import PRIORITY_ENV

    variants = [(f'{name} {value}', {name: float(value)}, {})
                for name, values in (('snapshot_wait', args.snapshot_wait),
                                     ('revision_window', args.revision_window))
                if values is not None for value in values.split(',')]
    if args.thread_priority is not None:
        variants += [(f'thread priority {value}', None, {PRIORITY_ENV: value})
                     for value in args.thread_priority.split(',')]
    variants = variants or [('default', None, {})]

    from sernn_experiment.closed_loop import run as run_in_process
    from sernn_experiment.runner import run_experiment
    from sernn_experiment.scenario import load_scenario

    def variant(name, seed, **changes):
        scenario = load_scenario(name).with_changes(seed=seed, duration=args.duration,
                                                    **changes)
        if args.sample_time is not None:
            scenario = scenario.with_changes(sim={'sample_time': args.sample_time})
        return scenario

    hog = None if args.no_hog else subprocess.Popen(
        [sys.executable, '-c', 'while 1: pass'])
    rows = []
    try:
        with contextlib.suppress(KeyboardInterrupt), tempfile.TemporaryDirectory() as tmp:
            for seed in range(args.first_seed, args.first_seed + args.runs):
                lockstep = run_in_process(variant(args.lockstep, seed)).metrics
                delayed = run_in_process(variant(
                    args.scenario, seed, controller={'delay_compensation': 'predict'}),
                    command_delay=1).metrics
                for index, (label, params, env) in enumerate(variants):
                    rows.append(_realtime_row(
                        run_experiment, variant(args.scenario, seed),
                        Path(tmp) / f'seed{seed}_{index}', label, params, env, lockstep,
                        delayed))
    finally:
        if hog is not None:
            hog.kill()
            hog.wait()
    print()
    if len(rows) < args.runs * len(variants):
        print(f'interrupted after {len(rows)} of {args.runs * len(variants)} runs')
    for label, _, _ in variants:
        if any(r['variant'] == label for r in rows):
            _summary([r for r in rows if r['variant'] == label], label, args.sample_time)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


def _realtime_row(run_experiment, scenario, out, label, params, env, lockstep, delayed):
    with open(out.parent / 'log.txt', 'w') as quiet:
        summary = run_experiment(scenario, out, stream=quiet, node_parameters=None if params
                                 is None else {'loq_controller': params},
                                 environ=dict(os.environ, **env))
    controller = json.loads((out / 'statistics' / 'loq_controller.json').read_text())
    timing = summary['realtime']
    latency = timing['latency_ms'] or {'p50': np.nan, 'p99': np.nan}
    rms = summary['metrics']['rms_true_position']
    row = {'seed': scenario.seed, 'variant': label,
           'diverged': bool(summary['metrics']['diverged']), 'rms_realtime': rms,
           'rms_lockstep': lockstep['rms_true_position'],
           'rms_delayed': delayed['rms_true_position'],
           'ratio': _ratio(rms, lockstep['rms_true_position']),
           'ratio_delayed': _ratio(rms, delayed['rms_true_position']),
           'p50_ms': latency['p50'], 'p99_ms': latency['p99'],
           'missed': timing['missed_deadlines'], 'samples': timing['samples'],
           'late': timing['late_commands'], 'overrun_ticks': timing['overrun_ticks'],
           'safe_stops': timing['safe_stops'],
           'previous_snapshots': controller.get('previous_snapshots', 0),
           'revised': timing.get('revised_commands', 0),
           'late_revisions': timing.get('late_revisions', 0)}
    print(f"seed {row['seed']:3d}  {label}  diverged {row['diverged']!s:5}  rms realtime "
          f"{rms if rms is not None else np.nan:.4f}  lockstep {row['rms_lockstep']:.4f} "
          f"(x{row['ratio']:.2f})  delayed {row['rms_delayed']:.4f} (x{row['ratio_delayed']:.2f})"
          f"  latency p50 {row['p50_ms']:.2f} p99 {row['p99_ms']:.2f} ms  missed "
          f"{row['missed']}/{row['samples']}  previous snapshots {row['previous_snapshots']}  "
          f"revised {row['revised']} (late {row['late_revisions']})  "
          f"late {row['late']}  overruns {row['overrun_ticks']}  safe stops {row['safe_stops']}",
          flush=True)
    return row


def _summary(rows, label, sample_time):
    ratios = np.array([r['ratio'] for r in rows])
    delayed = np.array([r['ratio_delayed'] for r in rows])
    print(f"{label}: {len(rows)} runs, Ts = "
          f"{sample_time or 'scenario'}; diverged {sum(r['diverged'] for r in rows)}; "
          f"realtime/lockstep median {np.median(ratios):.2f}, max {ratios.max():.2f}, within "
          f"1.5x: {int(np.sum(ratios <= 1.5))}; realtime/delayed median {np.median(delayed):.2f}"
          f"; latency p50 median {np.nanmedian([r['p50_ms'] for r in rows]):.2f} ms, p99 median "
          f"{np.nanmedian([r['p99_ms'] for r in rows]):.2f} ms; missed deadlines median "
          f"{np.median([r['missed'] for r in rows]):.0f} of {rows[0]['samples']}; previous "
          f"snapshots median {np.median([r['previous_snapshots'] for r in rows]):.0f}; revised "
          f"median {np.median([r['revised'] for r in rows]):.0f} (too late "
          f"{np.median([r['late_revisions'] for r in rows]):.0f})")


if __name__ == '__main__':
    main()
