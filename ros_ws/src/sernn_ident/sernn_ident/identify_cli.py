"""``sernn-identify``: identify a recorded input/output CSV online, sample by sample.

Example::

    sernn-identify --csv run.csv --inputs u1,u2 --outputs y1,y2 \\
        --config recommended --out ident_out

Prints the one-step-ahead RMS error, the steady-state max error (last 30 %),
whether the estimator diverged and the time per sample; writes
``predictions.csv``, ``summary.json`` and ``identification.png`` in ``--out``.
``--config`` takes a preset name (``config/presets/<name>.yaml``) or a path.
"""

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from sernn_ident.config import load_preset
from sernn_ident.network import build_network
from sernn_ident.online import run_online, score


def read_columns(path, names):
    """Columns ``names`` of a CSV with a header row, as an array (n, len(names))."""
    with open(path, newline='') as fh:
        reader = csv.DictReader(fh)
        missing = [c for c in names if c not in (reader.fieldnames or [])]
        if missing:
            raise ValueError(f'{path}: columns {missing} not found; have {reader.fieldnames}')
        rows = [[float(r[c]) for c in names] for r in reader]
    return np.array(rows, dtype=float).reshape(-1, len(names))


def plot(path, run, outputs):
    """Plant vs model output, error, forgetting factors and covariance traces."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    k = np.arange(run['y'].shape[0])
    for j, name in enumerate(outputs):
        axes[0].plot(k, run['y'][:, j], lw=1, label=f'{name} measured')
        axes[0].plot(k, run['yhat'][:, j], '--', lw=1, label=f'{name} model')
        axes[1].plot(k, run['error'][:, j], lw=0.8, label=name)
    for ln, arr in run['forgetting'].items():
        axes[2].plot(k, arr, lw=0.8, label=ln)
    for ln, arr in run['trace'].items():
        axes[3].semilogy(k, arr, lw=0.8, label=ln)
    for ax, lab in zip(axes, ('output', 'one-step error', 'forgetting factor', 'trace P')):
        ax.set_ylabel(lab)
        ax.legend(fontsize=7)
    axes[-1].set_xlabel('sample')
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(prog='sernn-identify', description=__doc__.split('\n')[0])
    parser.add_argument('--csv', required=True, help='input CSV with a header row')
    parser.add_argument('--inputs', required=True, help='comma-separated input columns')
    parser.add_argument('--outputs', required=True, help='comma-separated output columns')
    parser.add_argument('--config', default='recommended', help='preset name or YAML path')
    parser.add_argument('--weights', default='I', help='initial weight set I, II, III or '
                        'a seed for random set IV (default I)')
    parser.add_argument('--out', default='ident_out', help='output directory')
    parser.add_argument('--no-plot', action='store_true')
    args = parser.parse_args(argv)
    inputs = [c.strip() for c in args.inputs.split(',') if c.strip()]
    outputs = [c.strip() for c in args.outputs.split(',') if c.strip()]
    try:
        cfg = load_preset(args.config)
        u = read_columns(args.csv, inputs)
        y = read_columns(args.csv, outputs)
    except (ValueError, FileNotFoundError, OSError) as exc:
        print(f'sernn-identify: {exc}', file=sys.stderr)
        return 2
    init = args.weights if args.weights in ('I', 'II', 'III') else \
        np.random.default_rng(int(args.weights))
    net = build_network(len(outputs), len(inputs), cfg, init)
    print(f'identifying {len(y)} samples: {len(inputs)} inputs -> {len(outputs)} outputs, '
          f'network {cfg.network}, {cfg.estimator}, forgetting {cfg.forgetting}', flush=True)
    run = run_online(net, u, y)
    s = score(run)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / 'predictions.csv', 'w', newline='') as fh:
        w = csv.writer(fh)
        w.writerow(['sample'] + outputs + [f'{c}_pred' for c in outputs]
                   + [f'{c}_err' for c in outputs])
        for k in range(len(y)):
            w.writerow([k] + list(y[k]) + list(run['yhat'][k]) + list(run['error'][k]))
    summary = dict(csv=str(args.csv), inputs=inputs, outputs=outputs, config=cfg.to_dict(),
                   n_samples=len(y), rmse=s['rmse'], ss_error_max=s['ss_error_max'],
                   initial_rmse=s['initial_rmse'], diverged=s['diverged_at'] is not None
                   or s['covariance_windup'], diverged_at=s['diverged_at'],
                   identifiable=s['identifiable'], clip_count=s['clip_count'],
                   time_per_sample_s=s['time_per_sample_s'], final_weights={
                       k: v.tolist() for k, v in net.weights.items()} if net.is_finite() else None)
    with open(out / 'summary.json', 'w') as fh:
        json.dump(summary, fh, indent=1, default=str)
    if not args.no_plot:
        plot(out / 'identification.png', run, outputs)
    print(f'one-step-ahead RMS error      : {s["rmse"]:.6g}')
    print(f'steady-state max error (30 %) : {s["ss_error_max"]:.6g}')
    print(f'diverged                      : {summary["diverged"]}'
          + (f' (at sample {s["diverged_at"]})' if s['diverged_at'] is not None else ''))
    print(f'time per sample (median)      : {s["time_per_sample_s"] * 1e6:.1f} us')
    print(f'written: {out}/predictions.csv, summary.json'
          + ('' if args.no_plot else ', identification.png'))
    return 0


if __name__ == '__main__':
    sys.exit(main())
