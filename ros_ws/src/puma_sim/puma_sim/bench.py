"""``puma-sim-bench``: median wall cost of one simulation step, 3 and 6 joints.

Times :meth:`ArmSimulator.step` (saturation, events, integration, noise) for
each arm and integrator setting, and prints a table of medians.  No ROS.
"""

import argparse
import time

import numpy as np

from .simulator import ArmSimulator, SimulatorConfig

CASES = (('rk4', 4), ('rk4', 1), ('euler', 1))


def time_steps(arm_model, integrator, substeps, steps=2000, repeats=5):
    """Median step cost [s] over ``repeats`` runs of ``steps`` steps each.

    Returns
    -------
    float
        Median of the per-run mean step time [s].
    """
    config = SimulatorConfig.from_dict({'arm_model': arm_model, 'integrator': integrator,
                                        'substeps': substeps})
    rng = np.random.default_rng(0)
    per_run = []
    for _ in range(repeats):
        sim = ArmSimulator(config)
        n = sim.n
        torques = rng.uniform(-5.0, 5.0, (steps, n))
        start = time.perf_counter()
        for tau in torques:
            sim.step(tau)
        per_run.append((time.perf_counter() - start) / steps)
    return float(np.median(per_run))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--steps', type=int, default=2000, help='steps per run')
    parser.add_argument('--repeats', type=int, default=5, help='runs per case (median)')
    args = parser.parse_args(argv)
    print(f'median cost of one ArmSimulator.step ({args.repeats} runs x {args.steps} steps)')
    print(f"{'arm':<10}{'joints':>7}  {'integrator':<12}{'us/step':>10}{'x real time':>13}")
    for arm_model, n in (('puma3', 3), ('puma600', 6)):
        for integrator, substeps in CASES:
            cost = time_steps(arm_model, integrator, substeps, args.steps, args.repeats)
            label = f'{integrator} x{substeps}'
            print(f'{arm_model:<10}{n:>7}  {label:<12}{cost * 1e6:>10.1f}{0.01 / cost:>13.0f}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
