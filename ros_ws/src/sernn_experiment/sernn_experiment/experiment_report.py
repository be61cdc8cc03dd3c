"""Metrics, plots and ``report.md`` of one experiment, from its bag alone.

:func:`load_run` turns the recorded topics into per-sample arrays (the same
``log`` layout as :mod:`sernn_experiment.closed_loop`), aligned on the
``/puma/ground_truth`` stamps (of the loop in the namespace given or
detected, :mod:`sernn_experiment.bag_namespace`); :func:`summarize` computes the metrics of
:mod:`sernn_experiment.metrics` plus per-joint RMS errors;
:func:`write_plots` and :func:`write_report` make the PNGs and the Markdown.
The scenario (for the torque limits and the payload time) is read from the
bag directory's ``metadata.yaml`` (``custom_data.sernn_scenario``), where the
runner puts it. A bag without it (recorded by hand, recovered, or truncated
before metadata.yaml was written) is reported with the default torque
limits and no payload event, and ``report.md`` says so; a truncated bag is
read up to its last complete record (``summary['bag']['truncated']``).
``summary.json`` is strict JSON (:mod:`sernn_ident.strict_json`: ``null``
for a missing or non-finite number).
"""

import json
from pathlib import Path
import warnings

import numpy as np
import yaml

from sernn_experiment.bag_namespace import choose_namespace, loop_topic, relative_name
from sernn_experiment.bag_reader import bag_info, read_messages, read_metadata_yaml
from sernn_experiment.metrics import compute_metrics
from sernn_ident import strict_json

SCENARIO_KEY = 'sernn_scenario'


def _stamp_ns(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def load_run(bag, namespace='/'):
    """Per-sample arrays of the run recorded under ``namespace`` (topics named below
    as in the root namespace).

    Returns
    -------
    dict
        ``t`` (K,); ``q``, ``qd`` (true, from /puma/ground_truth), ``ydot`` and
        ``applied`` (/joint_states), ``Y`` (controller's integrated position),
        ``u`` (command), ``q_d``, ``qd_d`` (reference), ``E_o``, ``yhat``,
        ``gamma``, ``trace`` (identifier), each (K, P), NaN where a topic had
        no message for a sample; ``counts``: messages per topic of the bag
        (recorded names).
    """
    by_topic, counts = {}, {}
    for record in read_messages(bag):
        counts[record.topic] = counts.get(record.topic, 0) + 1
        relative = relative_name(record.topic, namespace)
        if relative is not None:
            by_topic.setdefault('/' + relative, []).append(record.message)
    truth = by_topic.get('/puma/ground_truth', [])
    if not truth:
        raise ValueError(f"{bag}: no {loop_topic(namespace, 'puma/ground_truth')} message; "
                         'expected an experiment bag (as sernn-experiment run records it)')
    stamps = np.array([_stamp_ns(m) for m in truth])
    order = np.argsort(stamps, kind='stable')
    stamps = stamps[order]
    index = {int(s): i for i, s in enumerate(stamps)}
    K, P = len(stamps), len(truth[0].position)
    log = {name: np.full((K, P), np.nan) for name in
           ('q', 'qd', 'ydot', 'applied', 'Y', 'u', 'q_d', 'qd_d', 'E_o', 'yhat', 'gamma',
            'trace')}
    log['t'] = (stamps - stamps[0]) / 1e9
    log['sample_time'] = float(np.median(np.diff(stamps))) / 1e9 if K > 1 else float('nan')

    def fill(topic, fields):
        for msg in by_topic.get(topic, []):
            i = index.get(_stamp_ns(msg))
            if i is None:
                continue
            for name, attribute in fields:
                values = getattr(msg, attribute)
                if len(values) == P:
                    log[name][i] = values

    fill('/puma/ground_truth', (('q', 'position'), ('qd', 'velocity')))
    fill('/joint_states', (('ydot', 'velocity'), ('applied', 'effort')))
    fill('/loq_controller/state_estimate', (('Y', 'position'), ('u', 'effort')))
    fill('/loq_controller/reference', (('q_d', 'position'), ('qd_d', 'velocity')))
    # /sernn/prediction stamped k holds yhat(k+1)
    for msg in by_topic.get('/sernn/prediction', []):
        i = index.get(_stamp_ns(msg))
        if i is not None and i + 1 < K and len(msg.velocity) == P:
            log['yhat'][i + 1] = msg.velocity
    from sernn_node_common.weight_snapshot import SnapshotError, decode_snapshot
    for msg in by_topic.get('/sernn/weights', []):
        try:
            snapshot = decode_snapshot(msg)
        except SnapshotError:
            continue
        i = index.get(snapshot.stamp_ns)
        if i is None:
            continue
        for name, block in (('E_o', 'E_o'), ('gamma', 'forgetting_output'),
                            ('trace', 'covariance_trace_output')):
            if block in snapshot.matrices and snapshot[block].size == P:
                log[name][i] = snapshot[block].ravel()
    log['counts'] = counts
    return log


def scenario_of(bag):
    """The scenario mapping the runner stored with the bag, or None (none stored).

    Raises ``ValueError`` (a :class:`~sernn_experiment.bag_reader.BagError`)
    if ``metadata.yaml`` is unreadable or its stored scenario is not a mapping.
    """
    bag = Path(bag)
    if not bag.is_dir():
        return None
    metadata = read_metadata_yaml(bag)
    if not metadata:
        return None
    custom = metadata.get('custom_data') or {}
    text = custom.get(SCENARIO_KEY) if isinstance(custom, dict) else None
    if not text:
        return None
    try:
        scenario = yaml.safe_load(text)
    except yaml.YAMLError:
        scenario = None
    if not isinstance(scenario, dict):
        raise ValueError(f'{bag / "metadata.yaml"}: custom_data.{SCENARIO_KEY} is not a YAML '
                         'mapping; expected the scenario the runner stored')
    return scenario


def _rms_per_joint(x):
    """RMS over time per joint; NaN where no sample is there (no warning)."""
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', RuntimeWarning)     # "mean of empty slice"
        return np.sqrt(np.nanmean(np.asarray(x) ** 2, axis=0))


def summarize(log, torque_limit, pickup_time=None, settle_time=0.5):
    """Metrics of :mod:`sernn_experiment.metrics` plus per-joint RMS after ``settle_time``."""
    complete = ~np.any(np.isnan(log['u']), axis=1) & ~np.any(np.isnan(log['Y']), axis=1)
    K = int(np.count_nonzero(complete))
    cut = {name: value[:K] for name, value in log.items() if isinstance(value, np.ndarray)}
    Ts = log['sample_time']
    metrics = compute_metrics(cut, Ts, np.asarray(torque_limit, dtype=float),
                              pickup_time=pickup_time)
    after = cut['t'] >= settle_time
    per_joint = {
        'rms_true_position': _rms_per_joint(cut['q'][after] - cut['q_d'][after]),
        'rms_estimated_position': _rms_per_joint(cut['Y'][after] - cut['q_d'][after]),
        'rms_true_velocity': _rms_per_joint(cut['qd'][after] - cut['qd_d'][after]),
        'dead_reckoning_floor': _rms_per_joint(cut['Y'][after] - cut['q'][after]),
        'max_true_position_error': np.nanmax(np.abs(cut['q'] - cut['q_d']), axis=0),
    }
    for name in ('du_rms', 'torque_rate_rms', 'power_above', 'limit_fraction'):
        per_joint[name] = [metrics.pop(f'{name}_j{j + 1}') for j in range(cut['u'].shape[1])]
    metrics['per_joint'] = {k: [float(x) for x in v] for k, v in per_joint.items()}
    metrics['samples'] = K
    metrics['sample_time'] = Ts
    return {k: _plain(v) for k, v in metrics.items()}


def _plain(value):
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


def write_plots(log, directory, title=''):
    """Tracking, errors, torques, identification; return the PNG paths."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    t = log['t']
    P = log['q'].shape[1]
    paths = []

    def save(fig, name):
        fig.suptitle(f'{title}: {name.replace("_", " ")}' if title else name)
        fig.tight_layout()
        path = directory / f'{name}.png'
        fig.savefig(path, dpi=90)
        plt.close(fig)
        paths.append(path)

    fig, axes = plt.subplots(P, 2, figsize=(11, 2.6 * P), sharex=True, squeeze=False)
    for j in range(P):
        ax = axes[j][0]
        ax.plot(t, log['q_d'][:, j], 'k--', lw=1, label='reference')
        ax.plot(t, log['q'][:, j], lw=1, label='true')
        ax.plot(t, log['Y'][:, j], lw=0.8, alpha=0.8, label='integrated (controller)')
        ax.set_ylabel(f'joint {j + 1} position [rad]')
        ax = axes[j][1]
        ax.plot(t, log['qd_d'][:, j], 'k--', lw=1, label='reference')
        ax.plot(t, log['ydot'][:, j], lw=0.5, alpha=0.5, label='measured')
        ax.plot(t, log['qd'][:, j], lw=1, label='true')
        ax.set_ylabel(f'joint {j + 1} velocity [rad/s]')
    axes[0][0].legend(fontsize=7)
    axes[0][1].legend(fontsize=7)
    axes[-1][0].set_xlabel('t [s]')
    axes[-1][1].set_xlabel('t [s]')
    save(fig, 'tracking')

    fig, axes = plt.subplots(3, 1, figsize=(11, 7), sharex=True)
    for j in range(P):
        axes[0].plot(t, log['q'][:, j] - log['q_d'][:, j], lw=1, label=f'joint {j + 1}')
        axes[1].plot(t, log['Y'][:, j] - log['q_d'][:, j], lw=1)
        axes[2].plot(t, log['Y'][:, j] - log['q'][:, j], lw=1)
    axes[0].set_ylabel('true q - q_d [rad]')
    axes[1].set_ylabel('integrated Y - q_d [rad]')
    axes[2].set_ylabel('Y - q (dead reckoning) [rad]')
    axes[2].set_xlabel('t [s]')
    axes[0].legend(fontsize=7)
    save(fig, 'errors')

    fig, axes = plt.subplots(2, 1, figsize=(11, 5), sharex=True)
    for j in range(P):
        axes[0].plot(t, log['u'][:, j], lw=0.8, label=f'joint {j + 1}')
        axes[1].plot(t, log['E_o'][:, j], lw=0.6)
    axes[0].set_ylabel('torque command [N m]')
    axes[1].set_ylabel('prediction error E_o [rad/s]')
    axes[1].set_xlabel('t [s]')
    axes[0].legend(fontsize=7)
    save(fig, 'torque_and_identification')

    fig, axes = plt.subplots(2, 1, figsize=(11, 5), sharex=True)
    for j in range(P):
        axes[0].plot(t, log['gamma'][:, j], lw=0.8, label=f'output neuron {j + 1}')
        axes[1].semilogy(t, log['trace'][:, j], lw=0.8)
    axes[0].set_ylabel('forgetting factor')
    axes[1].set_ylabel('trace P')
    axes[1].set_xlabel('t [s]')
    axes[0].legend(fontsize=7)
    save(fig, 'forgetting_and_covariance')
    return paths


def write_report(summary, plots, directory):
    """``report.md``: the headline numbers and the plots."""
    directory = Path(directory)
    m = summary['metrics']
    scenario = summary['scenario']
    seed = 'n/a' if scenario.get('seed') is None else scenario['seed']
    duration = 'n/a' if scenario.get('duration') is None else scenario['duration']
    lines = [f"# Experiment `{scenario['name']}` (seed {seed})", '']
    if scenario.get('description'):
        lines += [str(scenario['description']), '']
    bag = summary.get('bag', {})
    if bag.get('namespace', '/') != '/':
        lines += [f"The loop of namespace `{bag['namespace']}` of the bag.", '']
    if not bag.get('scenario_stored', True):
        lines += ['No scenario is stored with the bag (custom_data of metadata.yaml): '
                  'default torque limits, no payload event.', '']
    if bag.get('truncated'):
        lines += ['The bag is truncated (never closed): read up to its last complete '
                  'record.', '']
    lines += [f"Duration {duration} s sim time, "
              f"{m['samples']} samples of {m['sample_time']} s. "
              f"Diverged: **{m['diverged']}**. Torque saturation fraction: "
              f"{m['saturation_fraction']:.3f}.", '',
              '| after 0.5 s, RMS | all joints | per joint |', '|---|---|---|']
    for key, label in (('rms_true_position', 'true position error [rad]'),
                       ('rms_estimated_position', 'integrated position error [rad]'),
                       ('rms_true_velocity', 'true velocity error [rad/s]'),
                       ('dead_reckoning_floor', 'dead-reckoning floor [rad]')):
        per = ', '.join(f'{v:.4f}' for v in m['per_joint'][key])
        lines.append(f'| {label} | {m[key]:.4f} | {per} |')
    lines += ['', "Torque smoothness (command, after 0.5 s; "
              "`sernn_experiment/smoothness.py`):", '',
              '| torque | all joints | per joint |', '|---|---|---|']
    cutoff = m.get('power_cutoff', 10.0)
    for key, label, fmt in (('du_rms', 'change per sample dU, RMS [N m]', '.3g'),
                            ('torque_rate_rms', 'rate, RMS [N m/s]', '.4g'),
                            ('power_above', f'share of power above {cutoff:g} Hz '
                             '(all: worst joint)', '.3f'),
                            ('limit_fraction', 'share of samples at a limit (whole run; '
                             'all: any joint)', '.3f')):
        if key in m:
            per = ', '.join(_num(v, fmt) for v in m['per_joint'][key])
            lines.append(f'| {label} | {_num(m[key], fmt)} | {per} |')
    lines += ['', f"Time to first reach 0.05 rad: {m['time_to_reach']} s; torque RMS "
              f"{m['torque_rms']:.2f} N m; payload compensation time "
              f"{m.get('payload_compensation_time')} s.", '',
              '| topic | published | recorded |', '|---|---|---|']
    for topic, row in sorted(summary['messages'].items()):
        lines.append(f"| `{topic}` | {row.get('published', 'n/a')} | {row['recorded']} |")
    lines.append('')
    for path in plots:
        lines += [f'![{Path(path).stem}]({Path(path).relative_to(directory)})', '']
    (directory / 'report.md').write_text('\n'.join(lines))
    return directory / 'report.md'


def _num(value, fmt):
    return 'n/a' if value is None else format(value, fmt)


def report_from_bag(bag, directory=None, published=None, namespace=None):
    """Recompute metrics, plots and report of a recorded experiment; return the summary.

    ``namespace``: the loop to report (default: the bag's only loop, see
    :func:`~sernn_experiment.bag_namespace.choose_namespace`);
    ``summary['bag']`` has ``namespace`` and ``namespace_detected``.
    """
    bag = Path(bag)
    directory = Path(directory) if directory else bag.parent
    stored = scenario_of(bag)
    scenario = stored or {}
    info = bag_info(bag)
    namespace, detected = choose_namespace(info['topics'], namespace, bag)
    log = load_run(bag, namespace)
    complete = int(np.count_nonzero(~np.any(np.isnan(log['u']), axis=1)
                                    & ~np.any(np.isnan(log['Y']), axis=1)))
    if complete < 2:
        raise ValueError(
            f'{bag}: {complete} samples have a state estimate and a command '
            f"({loop_topic(namespace, 'loq_controller/state_estimate')}) at a "
            f"{loop_topic(namespace, 'puma/ground_truth')} stamp; expected at least 2")
    sim = scenario.get('sim') or {}
    torque_limit = sim.get('effort_limit')
    if not torque_limit:                 # the arm's own limits (URDF or built in)
        from puma_sim.config import arm_of
        torque_limit = arm_of(sim).effort_limit.tolist()
    pickup = sim.get('payload_pickup_time', 3.0) if sim.get('payload_mass', 0.0) > 0 else None
    metrics = summarize(log, torque_limit, pickup_time=pickup)
    messages = {topic: {'recorded': count} for topic, count in log['counts'].items()}
    for topic, count in (published or {}).items():
        messages.setdefault(topic, {'recorded': 0})['published'] = count
    summary = {'scenario': {k: scenario.get(k) for k in ('name', 'seed', 'duration',
                                                         'description')},
               'metrics': metrics, 'messages': messages}
    summary['scenario']['name'] = summary['scenario']['name'] or bag.stem
    summary['bag'] = {'path': str(bag), 'truncated': bool(info['truncated']),
                      'has_summary': bool(info['has_summary']),
                      'scenario_stored': stored is not None, 'namespace': namespace,
                      'namespace_detected': detected}
    plots = write_plots(log, directory / 'plots', title=summary['scenario']['name'])
    write_report(summary, plots, directory)
    return summary


def _previous_publication_counts(out):
    """The runner's counts from ``out/summary.json``; refuse files that are not ours.

    ``report`` overwrites ``summary.json`` and ``report.md`` only where
    ``summary.json`` is one of this package's summaries (``metrics`` and
    ``messages``), or where neither file exists.
    """
    previous, markdown = out / 'summary.json', out / 'report.md'
    if not previous.exists():
        if markdown.exists():
            raise ValueError(f'--out {out}: holds a report.md but no summary.json of '
                             'sernn-experiment; expected a folder without them (not '
                             'overwritten)')
        return {}
    try:
        old = json.loads(previous.read_text())
    except (ValueError, UnicodeDecodeError) as error:
        raise ValueError(f'{previous}: not valid JSON ({error}); expected a summary.json of '
                         'sernn-experiment (not overwritten)') from None
    if not (isinstance(old, dict) and isinstance(old.get('metrics'), dict)
            and isinstance(old.get('messages'), dict)):
        raise ValueError(f'{previous}: not a summary of sernn-experiment (no metrics and '
                         'messages); not overwritten: choose another --out')
    return {t: row['published'] for t, row in old['messages'].items()
            if isinstance(row, dict) and isinstance(row.get('published'), int)}


def main(argv=None):
    """``sernn-experiment report BAG [--out DIR]``."""
    from sernn_experiment.cli_errors import CommandParser
    parser = CommandParser(prog='sernn-experiment report',
                           description='Metrics, plots and report.md from a bag.')
    parser.add_argument('bag')
    parser.add_argument('--namespace', metavar='NS',
                        help="the loop's namespace in the bag, e.g. /arm1 (default: the "
                        "bag's only loop, detected)")
    parser.add_argument('--out', help='folder for summary.json, plots/, report.md '
                        "(default: the bag's parent folder)")
    args = parser.parse_args(argv)
    out = Path(args.out) if args.out else Path(args.bag).resolve().parent
    if out.exists() and not out.is_dir():
        raise ValueError(f'--out {out}: not a folder; expected a folder for summary.json, '
                         'plots/ and report.md')
    published = _previous_publication_counts(out)
    summary = report_from_bag(args.bag, out, published=published, namespace=args.namespace)
    if summary['bag']['namespace_detected']:
        print(f"report: the loop of namespace {summary['bag']['namespace']} (the bag's only "
              'loop; --namespace NS to name it)')
    strict_json.write(out / 'summary.json', summary)
    print(f'report: {out / "report.md"}\nsummary: {out / "summary.json"}')
    return 0
