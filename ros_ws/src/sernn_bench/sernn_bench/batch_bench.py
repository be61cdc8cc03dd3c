"""``sernn-bench batch``: samples/s of batched runs beside the single-run in-process loop.

``sernn-bench batch [--duration S] [--sizes 1,10,100,1000] [--controller puma3|thesis|pd]
[--repeats R] [--out FILE]``

For each batch size S, in one command and interleaved so that load on the
machine falls on both alike:

* **single**: :func:`sernn_experiment.closed_loop.run` of ``thesis_7_4_2``
  (``duration`` seconds, the chosen controller) just before the batch:
  samples / wall seconds of the call (median of ``repeats``);
* **batched**: :func:`sernn_experiment.batched_loop.run_batch` of S seeds of
  the same scenario (closed-form arms): S x samples / wall seconds of the
  whole call (set-up, loop, logs and metrics: ``end to end``) and of its
  loop alone (``loop``); again with the arms compiled
  (``arms_kernel='numba'``, if numba is installed).

Printed: a table with the ratio batched / single of each size, the goals of
issue 15 (10,000 samples/s for one run; 1,000,000 samples/s over 1,000
runs) against what was reached, and the load average before and after.
"""

import json
import os
import time

import numpy as np

SCENARIO = 'thesis_7_4_2'
CONTROLLERS = {'puma3': {'preset': 'puma3'}, 'thesis': {'preset': 'thesis'},
               'pd': {'preset': 'puma3', 'mode': 'pd'}}
GOAL_SINGLE, GOAL_BATCH, GOAL_BATCH_RUNS = 10_000, 1_000_000, 1000


def base_scenario(duration, controller):
    """The benchmarked scenario: :data:`SCENARIO` for ``duration`` s with ``controller``."""
    from sernn_experiment.scenario import load_scenario
    return load_scenario(SCENARIO).with_changes(duration=duration,
                                                controller=CONTROLLERS[controller])


def single_rate(scenario):
    """Samples per wall second of one in-process run."""
    from sernn_experiment.closed_loop import run
    t0 = time.perf_counter()
    result = run(scenario)
    return len(result.log['t']) / (time.perf_counter() - t0)


def batch_rates(scenario, size, arms_kernel='numpy'):
    """(end-to-end, loop-only) samples per wall second of a batch of ``size`` seeds."""
    from sernn_experiment.batched_loop import run_batch
    runs = [scenario.with_changes(seed=s) for s in range(size)]
    timings = {}
    t0 = time.perf_counter()
    results = run_batch(runs, timings=timings, arms_kernel=arms_kernel)
    wall = time.perf_counter() - t0
    samples = sum(len(r.log['t']) for r in results)
    return samples / wall, samples / timings['loop']


def measure(duration, sizes, controller, repeats):
    """Rows ``{size, single, batched, loop, batched_numba, loop_numba}`` (samples/s;
    single: median of ``repeats``; ``*_numba``: compiled arms, None without numba)."""
    from puma_sim import batched_kernel
    scenario = base_scenario(duration, controller)
    single_rate(scenario)                         # imports and caches warm, not timed
    compiled = batched_kernel.available()
    if compiled:
        batch_rates(scenario, 1, 'numba')         # compiled (or loaded) once, not timed
    rows = []
    for size in sizes:
        single = float(np.median([single_rate(scenario) for _ in range(repeats)]))
        batched, loop = batch_rates(scenario, size)
        fast, fast_loop = batch_rates(scenario, size, 'numba') if compiled else (None, None)
        rows.append({'size': size, 'single': single, 'batched': batched, 'loop': loop,
                     'batched_numba': fast, 'loop_numba': fast_loop})
        print(f'[batch] S={size}: single {single:.0f}, batched {batched:.0f} '
              f'(loop {loop:.0f}) samples/s', flush=True)
    return rows


def table(rows, duration, controller):
    """The printed table: one row per batch size, the ratio to the single run beside it."""
    def rate(value):
        return f'{value:.0f}' if value is not None else '-'

    lines = [f'{SCENARIO}, controller {controller}, {duration:g} s per run '
             f'({int(round(duration / 0.01))} samples); samples/s; ratio = batched end to '
             'end / single; numba: the arms compiled (puma_sim.batched_kernel)',
             f'{"runs S":>7s} {"end to end":>11s} {"loop":>9s} {"numba e2e":>10s} '
             f'{"numba loop":>10s} {"single run":>11s} {"ratio":>6s} {"numba":>6s}']
    for r in rows:
        fast = r.get('batched_numba')
        fast_ratio = f'{fast / r["single"]:.1f}' if fast else '-'
        lines.append(f'{r["size"]:7d} {r["batched"]:11.0f} {r["loop"]:9.0f} '
                     f'{rate(fast):>10s} {rate(r.get("loop_numba")):>10s} '
                     f'{r["single"]:11.0f} {r["batched"] / r["single"]:6.1f} {fast_ratio:>6s}')
    return '\n'.join(lines)


def goals(rows):
    """The goals of issue 15 against the measured rates (lines of text)."""
    single = float(np.median([r['single'] for r in rows]))
    lines = [f'goal single run >= {GOAL_SINGLE} samples/s: {single:.0f} '
             f'({"reached" if single >= GOAL_SINGLE else "not reached"})']
    big = [r for r in rows if r['size'] >= GOAL_BATCH_RUNS]
    if big:
        r = big[-1]
        best = max(v for v in (r['batched'], r.get('batched_numba')) if v is not None)
        fast = '' if r.get('batched_numba') is None else \
            f'; numba arms {r["batched_numba"]:.0f} end to end, {r["loop_numba"]:.0f} loop'
        lines.append(f'goal batched >= {GOAL_BATCH} samples/s over {GOAL_BATCH_RUNS} runs: '
                     f'{r["batched"]:.0f} end to end, {r["loop"]:.0f} loop only{fast} '
                     f'({"reached" if best >= GOAL_BATCH else "not reached"})')
    return lines


def main(args):
    """``sernn-bench batch``: the table of the module docstring."""
    sizes = [int(s) for s in args.sizes.split(',')]
    load_before = os.getloadavg()
    print(f'[batch] {SCENARIO}, {args.duration:g} s per run, controller {args.controller}, '
          f'sizes {sizes}; load average {load_before[0]:.2f} {load_before[1]:.2f} '
          f'{load_before[2]:.2f}', flush=True)
    rows = measure(args.duration, sizes, args.controller, args.repeats)
    load_after = os.getloadavg()
    print(table(rows, args.duration, args.controller))
    print('\n'.join(goals(rows)))
    print(f'load average after: {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f}; '
          f'{os.cpu_count()} CPUs')
    if args.out:
        with open(args.out, 'w') as fh:
            json.dump({'rows': rows, 'duration': args.duration, 'controller': args.controller,
                       'load_before': load_before, 'load_after': load_after}, fh, indent=1)
    return 0


def add_parser(sub):
    """Register ``batch`` on the ``sernn-bench`` sub-parsers."""
    bp = sub.add_parser('batch', help='batched runs vs the single in-process loop, samples/s')
    bp.set_defaults(command=main)
    bp.add_argument('--duration', type=float, default=1.0,
                    help='sim seconds per run (default 1: 100 samples)')
    bp.add_argument('--sizes', default='1,10,100,1000',
                    help='comma-separated batch sizes (default 1,10,100,1000)')
    bp.add_argument('--controller', default='puma3', choices=sorted(CONTROLLERS),
                    help="LOQ controller preset 'puma3' (the scenario's, default; the batched "
                    "loop has no probed start-up), the thesis law 'thesis', or the PD "
                    "baseline 'pd'")
    bp.add_argument('--repeats', type=int, default=3,
                    help='single runs per size, median (default 3)')
    bp.add_argument('--out', default=None, help='JSON file for the rows')
    return bp
