"""``sernn-identify``: identify a recorded input/output CSV online, sample by sample.

Example::

    sernn-identify --csv run.csv --inputs u1,u2 --outputs y1,y2 \\
        --config recommended --out ident_out

Scores the SERNN and, on the same rows with the same scoring, two baselines:
persistence ``yhat(k+1) = y(k)`` and a linear ARX model of the same order
fitted by RLS with the same forgetting factor (``cff``), both run through the
same signal map (:mod:`sernn_ident.linear_baselines`). Prints the one-step
NRMSE over the last 30 % (RMS error / RMS deviation of y), the RMS error, the
steady-state max error, whether the estimator diverged, the clip count and
the time per sample, all in the user's units; writes ``predictions.csv``,
``summary.json`` (strict JSON) and ``identification.png`` in ``--out``.
``--config`` takes a preset name (``config/presets/<name>.yaml``) or a path.

``--order auto`` (default): the rule of :mod:`sernn_ident.model_order` on
the first half of the rows; a preset without signal scaling (the thesis
presets) keeps its own order. ``--order N`` or ``--order NY,NU`` fixes it.

Unusable rows (policy): a row whose used cells are not finite (NaN, inf, an
empty cell) or lie more than ``OUTLIER_FACTOR`` times the column's 2-98 %
range from its median (e.g. 1e300 in a column of ones) is skipped by every
model: no update, the prediction made at the last usable row is kept for the
next one, and the row is not scored. They are counted and reported. Bad
files (missing column, a non-numeric cell, a short row, fewer than
``MIN_ROWS`` usable rows, a constant column) are refused with one line on
stderr and exit 2 (``--debug``: the traceback).
"""

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from sernn_ident import strict_json
from sernn_ident.config import load_preset
from sernn_ident.linear_baselines import ArxRls, Persistence
from sernn_ident.model_order import select_order
from sernn_ident.network import build_network
from sernn_ident.online import nrmse, run_online, score
from sernn_ident.scaling import ScaledIdentifier

MIN_ROWS = 20
OUTLIER_FACTOR = 1e3
WARMUP_FRACTION = 0.2       # the auto warm-up is at most this fraction of the rows


class InputError(ValueError):
    """A refused input: the message names the file, row, column or option."""


def read_columns(path, names):
    """Columns ``names`` of a CSV with a header row: array (n, len(names)), NaN for empty cells.

    Raises :class:`InputError` naming the culprit (missing column, short row,
    non-numeric cell with its row and column, no data rows). Rows count from 1
    for the header, as a spreadsheet shows them.
    """
    try:
        fh = open(path, newline='')
    except OSError as exc:
        raise InputError(f'{path}: cannot read ({exc.strerror})') from None
    with fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if not header:
            raise InputError(f'{path}: empty file; expected a header row and data rows')
        header = [h.strip() for h in header]
        missing = [c for c in names if c not in header]
        if missing:
            raise InputError(f'{path}: column {missing[0]!r} not found; have '
                             f'{", ".join(header)}')
        index = [header.index(c) for c in names]
        rows = []
        for line, row in enumerate(reader, start=2):
            if not row or all(not c.strip() for c in row):
                continue
            if len(row) < len(header):
                raise InputError(f'{path} row {line}: {len(row)} cells, the header has '
                                 f'{len(header)}')
            values = []
            for i, c in zip(index, names):
                cell = row[i].strip()
                try:
                    values.append(float(cell) if cell else float('nan'))
                except ValueError:
                    raise InputError(f'{path} row {line}, column {c!r}: {cell!r} is not a '
                                     'number') from None
            rows.append(values)
    if not rows:
        raise InputError(f'{path}: no data rows (header only)')
    return np.array(rows, dtype=float).reshape(-1, len(names))


def usable_rows(data):
    """Mask of the rows whose cells are finite and not outliers (module docstring)."""
    with np.errstate(all='ignore'):
        ok = np.all(np.isfinite(data), axis=1)
        for j in range(data.shape[1]):
            col = data[np.isfinite(data[:, j]), j]
            if col.size == 0:
                continue
            med = np.median(col)
            lo, hi = np.percentile(col, (2.0, 98.0))
            spread = max(hi - lo, 1e-300)
            far = np.abs(data[:, j] - med) > OUTLIER_FACTOR * max(spread, abs(med), 1e-12)
            ok &= ~far
    return ok


def check_channels(data, names, path):
    """Refuse a constant column (nothing to identify from it)."""
    for j, name in enumerate(names):
        col = data[:, j]
        if np.ptp(col) == 0.0:
            raise InputError(f'{path}: column {name!r} is constant ({col[0]:g} in every usable '
                             'row); nothing to identify from it: drop it')


def parse_weights(text):
    """``I``, ``II``, ``III`` or an integer seed >= 0 (random set IV)."""
    if text in ('I', 'II', 'III'):
        return lambda: text
    try:
        seed = int(text)
    except ValueError:
        seed = -1
    if seed < 0:
        raise InputError(f'--weights {text!r} is not allowed; expected I, II, III or a seed '
                         '(an integer >= 0) for random set IV')
    return lambda: np.random.default_rng(seed)


def parse_order(text):
    """``auto``, ``N`` or ``NY,NU`` (integers >= 1)."""
    if text == 'auto':
        return None
    try:
        parts = [int(p) for p in text.split(',')]
    except ValueError:
        parts = []
    if len(parts) == 1:
        parts *= 2
    if len(parts) != 2 or min(parts) < 1:
        raise InputError(f'--order {text!r} is not allowed; expected auto, N or NY,NU '
                         '(integers >= 1)')
    return tuple(parts)


def baselines(cfg, u, y):
    """Persistence and ARX-RLS (same order, forgetting ``cff``, same signal map) runs."""
    P, M = y.shape[1], u.shape[1]
    arx = ArxRls(P, M, order_y=cfg.order_y, order_u=cfg.order_u, forgetting=cfg.cff)
    if cfg.scaling != 'none':
        arx = ScaledIdentifier(arx, cfg.replace(order_y=1, order_u=1), P, M)
    return {'persistence': run_online(Persistence(P, M), u, y),
            'arx_rls': run_online(arx, u, y)}


def plot(path, runs, outputs):
    """Measured output, the SERNN's and the baselines' predictions and errors, health signals."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    run = runs['sernn']
    k = np.arange(run['y'].shape[0])
    styles = {'sernn': '--', 'persistence': ':', 'arx_rls': '-.'}
    for j, name in enumerate(outputs):
        axes[0].plot(k, run['y'][:, j], lw=1, label=f'{name} measured')
        for model, r in runs.items():
            axes[0].plot(k, r['yhat'][:, j], styles[model], lw=1, label=f'{name} {model}')
            axes[1].plot(k, r['error'][:, j], styles[model], lw=0.8, label=f'{name} {model}')
    for ln, arr in run['forgetting'].items():
        axes[2].plot(k, arr, lw=0.8, label=ln)
    for ln, arr in run['trace'].items():
        axes[3].semilogy(k, arr, lw=0.8, label=ln)
    for ax, lab in zip(axes, ('output', 'one-step error', 'forgetting factor', 'trace P')):
        ax.set_ylabel(lab)
        if ax.lines:
            ax.legend(fontsize=7)
    axes[-1].set_xlabel('usable sample')
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _figures(run):
    s = score(run)
    return dict(nrmse_last_30pct=nrmse(run), rmse=s['rmse'], ss_error_max=s['ss_error_max'],
                initial_rmse=s['initial_rmse'], diverged_at=s['diverged_at'],
                clip_count=s['clip_count'], score=s)


def _parser():
    parser = argparse.ArgumentParser(prog='sernn-identify', description=__doc__.split('\n')[0])
    parser.add_argument('--csv', required=True, help='input CSV with a header row')
    parser.add_argument('--inputs', required=True, help='comma-separated input columns')
    parser.add_argument('--outputs', required=True, help='comma-separated output columns')
    parser.add_argument('--config', default='recommended', help='preset name or YAML path')
    parser.add_argument('--weights', default='I', help='initial weight set I, II, III or '
                        'a seed for random set IV (default I)')
    parser.add_argument('--order', default='auto', help='auto (default), N or NY,NU')
    parser.add_argument('--out', default='ident_out', help='output directory')
    parser.add_argument('--no-plot', action='store_true')
    parser.add_argument('--debug', action='store_true', help='tracebacks on errors')
    return parser


def main(argv=None):
    args = _parser().parse_args(argv)
    try:
        return identify(args)
    except (InputError, ValueError, OSError) as exc:
        if args.debug:
            raise
        print(f'sernn-identify: {exc}'.splitlines()[0], file=sys.stderr)
        return 2


def identify(args):
    """The command; raises :class:`InputError` (or ValueError) for refused input."""
    inputs = [c.strip() for c in args.inputs.split(',') if c.strip()]
    outputs = [c.strip() for c in args.outputs.split(',') if c.strip()]
    if not outputs:
        raise InputError('--outputs names no column')
    make_init = parse_weights(args.weights)
    order = parse_order(args.order)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(f'--out {str(out)!r} is an existing file; expected a folder')
    try:
        cfg = load_preset(args.config)
    except FileNotFoundError as exc:
        raise InputError(f'--config {args.config!r}: {exc.strerror or exc}: '
                         f'{exc.filename or ""}') from None
    except ValueError as exc:
        raise InputError(f'--config {args.config!r}: {exc}') from None
    data = read_columns(args.csv, inputs + outputs)
    ok = usable_rows(data)
    skipped = np.flatnonzero(~ok)
    if ok.sum() < MIN_ROWS:
        raise InputError(f'{args.csv}: {int(ok.sum())} usable rows; need at least {MIN_ROWS}')
    good = data[ok]
    check_channels(good, inputs + outputs, args.csv)
    u, y = good[:, :len(inputs)], good[:, len(inputs):]
    if cfg.scaling == 'auto':
        cfg = cfg.replace(scaling_warmup=max(1, min(cfg.scaling_warmup,
                                                    int(WARMUP_FRACTION * len(y)))))
    order_table = None
    if order is not None:
        cfg = cfg.replace(order_y=order[0], order_u=order[1])
    elif cfg.scaling != 'none':
        n, order_table = select_order(cfg, u, y, make_init)
        cfg = cfg.replace(order_y=n, order_u=n)
    net = build_network(len(outputs), len(inputs), cfg, make_init())
    print(f'identifying {len(y)} samples ({len(skipped)} unusable rows skipped): '
          f'{len(inputs)} inputs -> {len(outputs)} outputs, network {cfg.network}, '
          f'{cfg.estimator}, forgetting {cfg.forgetting}, scaling {cfg.scaling}, order '
          f'n_y={cfg.order_y} n_u={cfg.order_u}', flush=True)
    runs = {'sernn': run_online(net, u, y)}
    runs.update(baselines(cfg, u, y))
    figures = {m: _figures(r) for m, r in runs.items()}
    s = figures['sernn']['score']
    mine = figures['sernn']['nrmse_last_30pct']
    beats = all(mine < figures[b]['nrmse_last_30pct'] for b in ('persistence', 'arx_rls'))
    out.mkdir(parents=True, exist_ok=True)
    _write_predictions(out / 'predictions.csv', outputs, data[:, len(inputs):], ok, runs['sernn'])
    scales = net.signal_scales() if isinstance(net, ScaledIdentifier) else None
    summary = dict(
        csv=str(args.csv), inputs=inputs, outputs=outputs, config=cfg.to_dict(),
        n_rows=int(len(data)), n_samples=int(len(y)),
        skipped_rows=dict(count=int(len(skipped)), rows=[int(i) + 2 for i in skipped[:100]],
                          policy='non-finite or outlier cells: no update, prediction kept, '
                          'not scored'),
        order=dict(n_y=cfg.order_y, n_u=cfg.order_u, rule='auto' if order_table else 'given',
                   candidates=order_table),
        scaling=dict(mode=cfg.scaling, **({k: v.tolist() for k, v in scales.items()}
                                          if scales else {})),
        nrmse_last_30pct=mine, rmse=s['rmse'], ss_error_max=s['ss_error_max'],
        initial_rmse=s['initial_rmse'],
        diverged=s['diverged_at'] is not None or s['covariance_windup'],
        diverged_at=s['diverged_at'], identifiable=s['identifiable'], clip_count=s['clip_count'],
        time_per_sample_s=s['time_per_sample_s'],
        baselines={m: {k: v for k, v in f.items() if k != 'score'}
                   for m, f in figures.items() if m != 'sernn'},
        beats_baselines=bool(beats),
        final_weights={k: v.tolist() for k, v in net.weights.items()} if net.is_finite()
        else None)
    strict_json.write(out / 'summary.json', summary)
    if not args.no_plot:
        plot(out / 'identification.png', runs, outputs)
    _print_report(figures, cfg, summary, s, out, args.no_plot, len(skipped))
    return 0


def _write_predictions(path, outputs, y_all, ok, run):
    """One row per CSV row; unusable rows keep their measurement, empty prediction/error."""
    where = np.flatnonzero(ok)
    with open(path, 'w', newline='') as fh:
        w = csv.writer(fh)
        w.writerow(['sample'] + outputs + [f'{c}_pred' for c in outputs]
                   + [f'{c}_err' for c in outputs])
        pred = np.full_like(y_all, np.nan)
        err = np.full_like(y_all, np.nan)
        pred[where], err[where] = run['yhat'], run['error']
        for k in range(len(y_all)):
            w.writerow([k] + [_cell(v) for v in y_all[k]] + [_cell(v) for v in pred[k]]
                       + [_cell(v) for v in err[k]])


def _cell(v):
    return repr(float(v)) if np.isfinite(v) else ''


def _print_report(figures, cfg, summary, s, out, no_plot, n_skipped):
    names = {'sernn': f'SERNN ({cfg.network})', 'persistence': 'persistence y(k+1) = y(k)',
             'arx_rls': f'ARX-RLS (n_y={cfg.order_y}, n_u={cfg.order_u}, '
                        f'lambda={cfg.cff:g})'}
    print(f'{"model":40s} {"NRMSE last 30 %":>16s} {"RMS error":>12s} {"clipped":>8s}')
    for m, f in figures.items():
        print(f'{names[m]:40s} {f["nrmse_last_30pct"]:16.4g} {f["rmse"]:12.4g} '
              f'{f["clip_count"]:8d}')
    print('the SERNN ' + ('beats both baselines' if summary['beats_baselines'] else
                          'does NOT beat both baselines') + ' on this record (NRMSE last 30 %)')
    print(f'one-step-ahead RMS error      : {s["rmse"]:.6g}')
    print(f'steady-state max error (30 %) : {s["ss_error_max"]:.6g}')
    print(f'diverged                      : {summary["diverged"]}'
          + (f' (at sample {s["diverged_at"]})' if s['diverged_at'] is not None else ''))
    if n_skipped:
        print(f'unusable rows skipped         : {n_skipped} (non-finite or outlier cells; '
              'no update, prediction kept, not scored)')
    print(f'time per sample (median)      : {s["time_per_sample_s"] * 1e6:.1f} us')
    print(f'written: {out}/predictions.csv, summary.json'
          + ('' if no_plot else ', identification.png'))


if __name__ == '__main__':
    sys.exit(main())
