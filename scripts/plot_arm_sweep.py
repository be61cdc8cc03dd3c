#!/usr/bin/env python3
"""One small PNG per arm from a ``sernn-experiment sweep`` over arm scenarios.

    python scripts/plot_arm_sweep.py results/sweep_arms/sweep.json docs/results/figures

Per arm (condition): the true-position RMS of every run per controller (dots,
log scale; a diverged run is drawn at the top as an x) with the median
dead-reckoning floor (dashed) and 1.5x it (dotted).  Writes
``arm_<condition>.png``.
"""

import json
import sys
from pathlib import Path

import matplotlib
matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(argv):
    if len(argv) != 2:
        print(__doc__)
        return 2
    records = json.loads(Path(argv[0]).read_text())['runs']
    out = Path(argv[1])
    out.mkdir(parents=True, exist_ok=True)
    conditions = sorted({r['condition'] for r in records})
    for condition in conditions:
        runs = [r for r in records if r['condition'] == condition]
        controllers = sorted({r['controller'] for r in runs})
        floor = float(np.median([r['metrics'].get('dead_reckoning_floor', np.nan)
                                 for r in runs if not r['metrics'].get('diverged')] or [np.nan]))
        fig, ax = plt.subplots(figsize=(4.8, 3.0), dpi=80)
        top = 1.0
        for i, c in enumerate(controllers):
            m = [r['metrics'] for r in runs if r['controller'] == c]
            ok = [x['rms_true_position'] for x in m if not x.get('diverged')]
            bad = sum(bool(x.get('diverged')) for x in m)
            jitter = np.linspace(-0.15, 0.15, max(len(ok), 1))[:len(ok)]
            ax.plot(i + jitter, ok, 'o', ms=3, alpha=0.7)
            if bad:
                ax.plot([i], [top], 'x', color='red', ms=7)
                ax.annotate(f'{bad} div.', (i, top), textcoords='offset points', xytext=(4, -10),
                            fontsize=7, color='red')
        ax.axhline(floor, ls='--', color='k', lw=0.8, label='floor')
        ax.axhline(1.5 * floor, ls=':', color='k', lw=0.8, label='1.5 x floor')
        ax.set_yscale('log')
        ax.set_xticks(range(len(controllers)))
        ax.set_xticklabels(controllers, rotation=15, fontsize=7)
        ax.set_ylabel('true position RMS [rad]', fontsize=8)
        ax.set_title(Path(condition).stem, fontsize=9)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=7, loc='upper left')
        fig.tight_layout()
        path = out / f'{Path(condition).stem}.png'
        fig.savefig(path)
        plt.close(fig)
        print(f'wrote {path}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
