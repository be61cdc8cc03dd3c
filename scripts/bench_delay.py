#!/usr/bin/env python3
"""Benchmark (not a test): what a one-sample command delay costs each law, in process.

For each seed and law (sernn_experiment.delay_cost.LAWS, or ``--law``), the
realtime scenario with ``command_delay`` 0 and 1, and the lockstep scenario's
LOQ run as the reference (issue 10: the realtime loop within 1.5x of it).
Prints per law the median true-position RMS lockstep and delayed, the
median ratio delayed / own lockstep, delayed / reference (median, max, seeds
within 1.5x), divergences and the LOQ supervisor's fallbacks.

    python scripts/bench_delay.py --seeds 1-10 [--duration 10] [--laws loq,pd]
        [--law NAME='{"mode": "pd", "pd_kd": [100, 200, 1]}'] [--workers 2]

    # whose velocity noise costs what behind the delay (docs/method.md section 8)
    python scripts/bench_delay.py --laws loq \
        --law 'identifier_true={"_true_velocity": ["identifier"]}' \
        --law 'controller_true={"_true_velocity": ["controller"]}'

    # the identifier's covariance reset period behind the delay (method.md section 8)
    python scripts/bench_delay.py --laws loq --law 'reset35={"_identifier": {"reset_period": 35}}'
"""

import argparse
import json
import os
import sys

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')   # no DDS here; habit


def _seeds(text):
    if '-' in text:
        first, last = (int(part) for part in text.split('-'))
        return list(range(first, last + 1))
    return [int(part) for part in text.split(',')]


def main():
    from sernn_experiment import sweep_engine
    from sernn_experiment.delay_cost import LAWS, delay_cost_run, delay_cost_tasks, summarise

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seeds', type=_seeds, default=_seeds('1-10'),
                        help='e.g. 1-10 or 1,3,5 (default 1-10)')
    parser.add_argument('--duration', type=float, default=10.0)
    parser.add_argument('--scenario', default='thesis_7_4_2_realtime')
    parser.add_argument('--lockstep', default='thesis_7_4_2')
    parser.add_argument('--laws', default=','.join(LAWS),
                        help=f'comma-separated, of {", ".join(LAWS)}')
    parser.add_argument('--law', action='append', default=[], metavar='NAME=JSON',
                        help='an extra law: changes to the controller section; the key '
                        '"_true_velocity": ["identifier"] and/or ["controller"] feeds them '
                        'the true velocity (a diagnostic oracle); "_identifier": {...} '
                        'overrides identifier options')
    parser.add_argument('--json', help='write the rows here')
    sweep_engine.add_arguments(parser)
    args = parser.parse_args()
    laws = [name for name in args.laws.split(',') if name]
    for name in laws:
        if name not in LAWS:
            parser.error(f'--laws: {name!r} is not one of {", ".join(LAWS)}')
    extra = {}
    for item in args.law:
        name, _, text = item.partition('=')
        try:
            extra[name] = json.loads(text)
        except json.JSONDecodeError as error:
            parser.error(f'--law {name}: not JSON ({error})')
    tasks = delay_cost_tasks(laws, args.seeds, args.scenario, args.lockstep, args.duration,
                             extra)
    print(f'{len(tasks)} runs of {args.duration:g} s on {sweep_engine.describe(args)}',
          file=sys.stderr, flush=True)
    rows = summarise(sweep_engine.map_tasks(delay_cost_run, tasks, args,
                                            say=lambda line: print(line, file=sys.stderr)))
    print(f'\none-sample command delay, {args.scenario} (reference: LOQ on {args.lockstep}), '
          f'seeds {args.seeds[0]}-{args.seeds[-1]}, {args.duration:g} s, in process')
    print(f"{'law':18s} {'lockstep':>9s} {'delayed':>9s} {'own x':>6s} {'ref x':>6s} "
          f"{'max':>7s} {'<=1.5':>5s} {'div':>7s}  fallbacks")
    for row in rows:
        n = len(row['seeds'])
        print(f"{row['law']:18s} {row['rms_lockstep']:9.4f} {row['rms_delayed']:9.4f} "
              f"{row['own_median']:6.2f} {row['reference_median']:6.2f} "
              f"{row['reference_max']:7.2f} {row['within_1_5']:2d}/{n:<2d} "
              f"{row['diverged_lockstep']}/{row['diverged_delayed']} of {n}  "
              f"{row['fallbacks_delayed']}")
    print('rms: median true-position RMS [rad]; own x: delayed / lockstep of the same law; '
          'ref x: delayed / reference; div: diverged lockstep/delayed')
    for name in laws:
        print(f'  {name}: {LAWS[name][0]}')
    if args.json:
        with open(args.json, 'w') as f:
            json.dump(rows, f, indent=1)      # a diverged run's inf as Infinity


if __name__ == '__main__':
    main()
