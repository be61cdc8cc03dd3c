"""The report of ``sernn-bench reproduce``: the tables of ``report.md``.

:func:`report_markdown` writes the tables of the chapter-6 reproduction
(per method the entries of tables 6.1-6.10, the random-seed success rates,
the ablation and the readings of the MRLS term and the VFF rule, the PUMA
identification of 5.4.6) from the summary that
:func:`sernn_bench.bench.reproduce` collects (``summary.json`` is written by
:mod:`sernn_ident.strict_json`: a non-finite number is ``null``).
"""

import numpy as np

from sernn_ident.benchmarks import PLANTS
from sernn_ident.weights import WEIGHT_SETS

__all__ = ['METHODS', 'THESIS_CLAIM', 'fmt', 'report_markdown']

#: The compared methods, in the report's order.
METHODS = ('conventional', 'proposed', 'recommended')
#: Successes out of 20 (5 plants x weight sets I-IV) the thesis claims (tables 6.1-6.10).
THESIS_CLAIM = {'proposed': 20, 'conventional': 7}


def _label_tracking(x):
    return 'Good' if x < 0.1 else ('Not Bad' if x < 0.3 else 'Bad')


def _label_ss(s):
    if not s['identifiable']:
        return 'Divergent'
    return 'Excellent' if s['ss_error_max'] < 0.05 else (
        'Good' if s['ss_error_max'] < 0.1 else 'Bad')


def fmt(x, nd=3):
    if x is None:
        return '-'
    if isinstance(x, float) and not np.isfinite(x):
        return 'inf'
    return f'{x:.{nd}g}'


def report_markdown(summary):
    """``report.md`` of a chapter-6 reproduction summary (Markdown text)."""
    lines = ['# Chapter 6 reproduction', '']
    for m in METHODS:
        cases = summary['cases'][m]
        n_ok = sum(cases[str(p)][w]['success'] for p in PLANTS for w in WEIGHT_SETS)
        n_id = sum(cases[str(p)][w]['identifiable'] for p in PLANTS for w in WEIGHT_SETS)
        claim = THESIS_CLAIM.get(m)
        lines += [f'## {m}: {n_ok}/20 identified with ss error < 0.1, {n_id}/20 identifiable'
                  + (f' (thesis claims {claim}/20)' if claim else ''), '',
                  '| plant | set | identifiable | initial rms | ss max err | rmse | '
                  'trace out (ss min..max) | trace hid | alert | Q sum (out) |',
                  '|---|---|---|---|---|---|---|---|---|---|']
        for p in PLANTS:
            for w in WEIGHT_SETS:
                s = cases[str(p)][w]
                lo = s['layers']['output']
                hi = s['layers'].get('hidden', {})
                lines.append(
                    f'| {p} | {w} | {"O.K." if s["identifiable"] else "Wind-up/lost"} | '
                    f'{fmt(s["initial_rmse"])} ({_label_tracking(s["initial_rmse"])}) | '
                    f'{fmt(s["ss_error_max"])} ({_label_ss(s)}) | {fmt(s["rmse"])} | '
                    f'{fmt(lo["trace_min"])}..{fmt(lo["trace_max"])} | '
                    f'{fmt(hi.get("trace_min"))}..{fmt(hi.get("trace_max"))} | '
                    f'{"Alert" if lo["alert"] and hi.get("alert", True) else "Poorly"} | '
                    f'{fmt(lo["q_sum_final"][0]) if lo["q_sum_final"] else "-"} |')
        lines.append('')
    lines += ['## Random weight sets (set IV): success rate (ss max error < 0.1) per plant', '',
              '| method | ' + ' | '.join(f'plant {p}' for p in PLANTS) + ' |',
              '|---|' + '---|' * len(PLANTS)]
    for m in METHODS:
        r = summary['random_seeds'][m]
        lines.append(f'| {m} | ' + ' | '.join(
            f'{r[str(p)]["success_rate"]:.2f} (id {r[str(p)]["identifiable_rate"]:.2f})'
            for p in PLANTS) + ' |')
    lines += ['', '## Ablation (random seeds, all plants): success rate', '',
              '| network | estimator | forgetting | reset | success | identifiable | '
              'per plant 1..5 |', '|---|---|---|---|---|---|---|']
    for row in summary['ablation']:
        lines.append(f'| {row["network"]} | {row["estimator"]} | {row["forgetting"]} | '
                     f'{row["reset_period"]} | {row["success_rate"]:.2f} | '
                     f'{row["identifiable_rate"]:.2f} | '
                     + ' '.join(f'{v:.2f}' for v in row['success_per_plant'].values()) + ' |')
    lines += ['', '## Readings of the MRLS term (proposed preset otherwise)', '',
              '| forgetting | mrls_error | mrls_scale | Q reset | success | identifiable | '
              'per plant 1..5 |', '|---|---|---|---|---|---|---|']
    for row in summary['mrls_readings']:
        lines.append(f'| {row["forgetting"]} | {row["mrls_error"]} | {row["mrls_scale"]} | '
                     f'{row["mrls_q_reset"]} | {row["success_rate"]:.2f} | '
                     f'{row["identifiable_rate"]:.2f} | '
                     + ' '.join(f'{v:.2f}' for v in row['success_per_plant'].values()) + ' |')
    lines += ['', '## Readings of the VFF rule (SRLS, proposed preset otherwise)', '',
              '| vff_rule | success | identifiable | per plant 1..5 |', '|---|---|---|---|']
    for row in summary['vff_readings']:
        lines.append(f'| {row["vff_rule"]} | {row["success_rate"]:.2f} | '
                     f'{row["identifiable_rate"]:.2f} | '
                     + ' '.join(f'{v:.2f}' for v in row['success_per_plant'].values()) + ' |')
    p = summary.get('puma_5_4_6')
    if isinstance(p, dict):
        lines += ['', '## PUMA joint-velocity identification (5.4.6, single layer, SRLS)', '',
                  '| forgetting | rms per joint | first 100 rms | max err 100 after pickup | '
                  'last 30 % rms |', '|---|---|---|---|---|']
        for k, v in p.items():
            lines.append(f'| {k} | ' + ' | '.join(
                ' '.join(f'{x:.2g}' for x in v[f]) for f in (
                    'rmse_per_joint', 'initial_rms_first_100', 'max_error_after_pickup',
                    'rms_last_30pct')) + ' |')
    return '\n'.join(lines) + '\n'
