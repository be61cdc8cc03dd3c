#!/usr/bin/env python3
"""Benchmark (not a test): realtime runs over DDS beside a CPU-bound process.

For each seed: ``sernn-experiment run`` of a realtime scenario (default
``thesis_7_4_2_realtime``) with a ``python3 -c 'while 1: pass'`` process
running beside it (started and ended here, by its pid), and the lockstep
result of the same seed (the in-process loop, which equals the lockstep loop
over DDS bit for bit: tests/test_lockstep_equals_in_process.py) of the
lockstep scenario (default ``thesis_7_4_2``).  Prints one row per run and a
summary: divergences, true-position RMS against lockstep (goal: within
1.5x), sense-to-command latency p50/p99 and missed deadlines.

    python scripts/bench_realtime.py --runs 20 [--sample-time 0.002] [--duration 20]
"""

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--runs', type=int, default=20)
    parser.add_argument('--first-seed', type=int, default=1)
    parser.add_argument('--scenario', default='thesis_7_4_2_realtime')
    parser.add_argument('--lockstep', default='thesis_7_4_2')
    parser.add_argument('--duration', type=float, default=None)
    parser.add_argument('--sample-time', type=float, default=None,
                        help='Ts [s] of both (e.g. 0.002 for 500 Hz)')
    parser.add_argument('--no-hog', action='store_true')
    parser.add_argument('--json', help='write the rows here')
    args = parser.parse_args()

    from sernn_experiment.closed_loop import run as run_in_process
    from sernn_experiment.runner import run_experiment
    from sernn_experiment.scenario import load_scenario

    def variant(name, seed):
        scenario = load_scenario(name).with_changes(seed=seed, duration=args.duration)
        if args.sample_time is not None:
            scenario = scenario.with_changes(sim={'sample_time': args.sample_time})
        return scenario

    hog = None if args.no_hog else subprocess.Popen(
        [sys.executable, '-c', 'while 1: pass'])
    rows = []
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for seed in range(args.first_seed, args.first_seed + args.runs):
                realtime = variant(args.scenario, seed)
                out = Path(tmp) / f'seed{seed}'
                with open(Path(tmp) / 'log.txt', 'w') as quiet:
                    summary = run_experiment(realtime, out, stream=quiet)
                lockstep = run_in_process(variant(args.lockstep, seed)).metrics
                timing = summary['realtime']
                latency = timing['latency_ms'] or {'p50': np.nan, 'p99': np.nan}
                row = {'seed': seed, 'diverged': bool(summary['metrics']['diverged']),
                       'rms_realtime': summary['metrics']['rms_true_position'],
                       'rms_lockstep': lockstep['rms_true_position'],
                       'p50_ms': latency['p50'], 'p99_ms': latency['p99'],
                       'missed': timing['missed_deadlines'], 'samples': timing['samples'],
                       'late': timing['late_commands'], 'overrun_ticks': timing['overrun_ticks'],
                       'safe_stops': timing['safe_stops']}
                row['ratio'] = (row['rms_realtime'] / row['rms_lockstep']
                                if row['rms_realtime'] is not None else None)
                rows.append(row)
                rms = row['rms_realtime'] if row['rms_realtime'] is not None else np.nan
                ratio = row['ratio'] if row['ratio'] is not None else np.nan
                print(f"seed {seed:3d}  diverged {row['diverged']!s:5}  rms realtime {rms:.4f}"
                      f"  lockstep {row['rms_lockstep']:.4f}  ratio {ratio:.2f}  "
                      f"latency p50 {row['p50_ms']:.2f} p99 {row['p99_ms']:.2f} ms  missed "
                      f"{row['missed']}/{row['samples']}  late {row['late']}  overruns "
                      f"{row['overrun_ticks']}  safe stops {row['safe_stops']}", flush=True)
    finally:
        if hog is not None:
            hog.kill()
            hog.wait()
    ratios = np.array([r['ratio'] if r['ratio'] is not None else np.inf for r in rows])
    print(f"\n{len(rows)} runs, Ts = {args.sample_time or 'scenario'}; diverged "
          f"{sum(r['diverged'] for r in rows)}; ratio realtime/lockstep median "
          f"{np.median(ratios):.2f}, max {ratios.max():.2f}, within 1.5x: "
          f"{int(np.sum(ratios <= 1.5))}; latency p50 median "
          f"{np.nanmedian([r['p50_ms'] for r in rows]):.2f} ms, p99 median "
          f"{np.nanmedian([r['p99_ms'] for r in rows]):.2f} ms; missed deadlines median "
          f"{np.median([r['missed'] for r in rows]):.0f} of {rows[0]['samples']}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == '__main__':
    main()
