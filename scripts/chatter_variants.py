"""Issue 17's variant table: controller variants on the scenarios' own references, in process.

Usage (after ``source scripts/ros_env.sh``)::

    nice -n 10 python scripts/chatter_variants.py VARIANTS_JSON SCENARIOS SEEDS \
        [DURATION [WORKERS]]

``VARIANTS_JSON``: name -> controller section (``_sim`` for simulator
changes, ``_identifier`` for identifier overrides, ``_input_signal`` for the
identifier's input, as in the sweep catalogue), e.g.
``'{"K0.5": {"velocity_observer_gain": 0.5}}'``; ``SCENARIOS``
comma-separated (``thesis_7_4_1,thesis_7_4_2``); ``SEEDS`` comma-separated;
``DURATION`` [s] (default 10); ``WORKERS`` processes (default 2; 1 =
serial).  Prints the medians over the seeds: divergences,
true / own-estimate position RMS, dead-reckoning floor, per-joint dU RMS,
power above 10 Hz, the share of samples at a limit, supervisor fallbacks.
"""

import collections
import json
import sys
from multiprocessing import Pool

import numpy as np

from sernn_experiment.closed_loop import run_scenario
from sernn_experiment.sweep import identifier_changes


def one(task):
    variants, name, scenario, seed, duration = task
    ctrl = dict(variants[name])
    sim = ctrl.pop('_sim', None)
    ident = identifier_changes(ctrl)
    try:
        metrics = run_scenario(scenario, seed=seed, controller=ctrl, duration=duration,
                               sim=sim, identifier=ident).metrics
    except Exception as error:       # a failed run is reported as diverged
        metrics = {'diverged': True, 'error': str(error)}
    return (name, scenario, seed), metrics


def main(argv):
    variants = json.loads(argv[0])
    scenarios, seeds = argv[1].split(','), [int(s) for s in argv[2].split(',')]
    duration = float(argv[3]) if len(argv) > 3 else 10.0
    workers = int(argv[4]) if len(argv) > 4 else 2
    tasks = [(variants, n, c, s, duration) for n in variants for c in scenarios for s in seeds]
    if workers > 1:
        with Pool(workers) as pool:
            results = pool.map(one, tasks)
    else:
        results = [one(task) for task in tasks]
    groups = collections.defaultdict(list)
    for (name, scenario, _), metrics in results:
        groups[(scenario, name)].append(metrics)
    for (scenario, name), ms in sorted(groups.items()):
        def med(key):
            return float(np.median([m.get(key, np.inf) for m in ms]))

        def joints(key, fmt):
            return '/'.join(format(med(f'{key}_j{j}'), fmt) for j in (1, 2, 3))
        print(f"{scenario} {name:28s} div {sum(bool(m['diverged']) for m in ms)} "
              f"true {med('rms_true_position'):.4f} own {med('rms_estimated_position'):.4f} "
              f"floor {med('dead_reckoning_floor'):.4f} dU {joints('du_rms', '.2f')} "
              f"p10 {joints('power_above', '.2f')} lim {med('limit_fraction'):.3f} "
              f"fb {med('fallbacks'):.1f}")


if __name__ == '__main__':
    main(sys.argv[1:])
