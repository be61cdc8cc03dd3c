#!/usr/bin/env python3
"""Benchmark (not a test): realtime runs over DDS beside a CPU-bound process.

For each seed: ``sernn-experiment run`` of a realtime scenario (default
``thesis_7_4_2_realtime``) with a ``python3 -c 'while 1: pass'`` process
running beside it (started and ended here, by its pid), once per
``--snapshot-wait`` value (the controller's ``snapshot_wait``, interleaved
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
deadlines and the commands that used the previous sample's snapshot.

    python scripts/bench_realtime.py --runs 20 [--sample-time 0.002] [--duration 20]
        [--snapshot-wait 0.4,0]
"""

import argparse
import contextlib
import json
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
    parser.add_argument('--no-hog', action='store_true')
    parser.add_argument('--json', help='write the rows here')
    args = parser.parse_args()
    waits = [None] if args.snapshot_wait is None else [
        float(value) for value in args.snapshot_wait.split(',')]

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
                for wait in waits:
                    rows.append(_realtime_row(run_experiment, variant(args.scenario, seed),
                                              Path(tmp) / f'seed{seed}_{wait}', wait,
                                              lockstep, delayed))
    finally:
        if hog is not None:
            hog.kill()
            hog.wait()
    print()
    if len(rows) < args.runs * len(waits):
        print(f'interrupted after {len(rows)} of {args.runs * len(waits)} runs')
    for wait in waits:
        if not any(r['snapshot_wait'] == wait for r in rows):
            continue
        _summary([r for r in rows if r['snapshot_wait'] == wait], wait, args.sample_time)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


def _realtime_row(run_experiment, scenario, out, wait, lockstep, delayed):
    params = None if wait is None else {'loq_controller': {'snapshot_wait': wait}}
    with open(out.parent / 'log.txt', 'w') as quiet:
        summary = run_experiment(scenario, out, stream=quiet, node_parameters=params)
    controller = json.loads((out / 'statistics' / 'loq_controller.json').read_text())
    timing = summary['realtime']
    latency = timing['latency_ms'] or {'p50': np.nan, 'p99': np.nan}
    rms = summary['metrics']['rms_true_position']
    row = {'seed': scenario.seed, 'snapshot_wait': wait,
           'diverged': bool(summary['metrics']['diverged']), 'rms_realtime': rms,
           'rms_lockstep': lockstep['rms_true_position'],
           'rms_delayed': delayed['rms_true_position'],
           'ratio': _ratio(rms, lockstep['rms_true_position']),
           'ratio_delayed': _ratio(rms, delayed['rms_true_position']),
           'p50_ms': latency['p50'], 'p99_ms': latency['p99'],
           'missed': timing['missed_deadlines'], 'samples': timing['samples'],
           'late': timing['late_commands'], 'overrun_ticks': timing['overrun_ticks'],
           'safe_stops': timing['safe_stops'],
           'previous_snapshots': controller.get('previous_snapshots', 0)}
    print(f"seed {row['seed']:3d}  wait {wait}  diverged {row['diverged']!s:5}  rms realtime "
          f"{rms if rms is not None else np.nan:.4f}  lockstep {row['rms_lockstep']:.4f} "
          f"(x{row['ratio']:.2f})  delayed {row['rms_delayed']:.4f} (x{row['ratio_delayed']:.2f})"
          f"  latency p50 {row['p50_ms']:.2f} p99 {row['p99_ms']:.2f} ms  missed "
          f"{row['missed']}/{row['samples']}  previous snapshots {row['previous_snapshots']}  "
          f"late {row['late']}  overruns {row['overrun_ticks']}  safe stops {row['safe_stops']}",
          flush=True)
    return row


def _summary(rows, wait, sample_time):
    ratios = np.array([r['ratio'] for r in rows])
    delayed = np.array([r['ratio_delayed'] for r in rows])
    print(f"snapshot_wait {wait if wait is not None else 'default'}: {len(rows)} runs, Ts = "
          f"{sample_time or 'scenario'}; diverged {sum(r['diverged'] for r in rows)}; "
          f"realtime/lockstep median {np.median(ratios):.2f}, max {ratios.max():.2f}, within "
          f"1.5x: {int(np.sum(ratios <= 1.5))}; realtime/delayed median {np.median(delayed):.2f}"
          f"; latency p50 median {np.nanmedian([r['p50_ms'] for r in rows]):.2f} ms, p99 median "
          f"{np.nanmedian([r['p99_ms'] for r in rows]):.2f} ms; missed deadlines median "
          f"{np.median([r['missed'] for r in rows]):.0f} of {rows[0]['samples']}; previous "
          f"snapshots median {np.median([r['previous_snapshots'] for r in rows]):.0f}")


if __name__ == '__main__':
    main()
