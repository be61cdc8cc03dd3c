"""``sernn-bench loop``: the closed loop's rate over DDS beside its floor, and in process.

``sernn-bench loop [--duration S] [--rounds N] [--warmup W] [--repeats R] [--out DIR]``

Measured in one run, interleaved repeat by repeat (ring, recorded loop, in
process), so that load on the machine falls on all three alike:

* **bare ring**: three rclpy processes passing the lockstep chain's messages
  (:mod:`sernn_bench.ring_node`: same topics, types, sizes, QoS and executor
  loop, nothing computed): rounds/s over the rounds after the first W;
* **recorded lockstep loop**: ``sernn-experiment run thesis_7_4_2`` for S
  seconds of sim time (recorder, ``sernn_ident``, ``loq_controller``,
  ``puma_sim``): samples/s = (n - 1) / (last - first receive time of
  ``/joint_states`` in the bag), i.e. while the loop runs, without start-up
  and shut-down;
* **in process**: :func:`sernn_experiment.closed_loop.run` of the same
  scenario: samples / wall seconds of the call.

Printed: each repeat's three rates, their medians and the ratio of the
recorded loop's samples/s to the ring's rounds/s; the load average before
and after.  ``--executors events,single_threaded`` measures the ring and the
recorded loop under each executor of :mod:`sernn_node_common.executor`
(``SERNN_EXECUTOR`` for every process), interleaved within each repeat: a
table per executor (the in-process loop has none and is measured once).
"""

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

SCENARIO = 'thesis_7_4_2'


class RingError(RuntimeError):
    """A ring process failed or the ring did not finish in time; names the log."""


def _json_lines(text):
    out = []
    for line in text.splitlines():
        line = line.strip()
        if line.startswith('{'):
            try:
                out.append(json.loads(line))
            except ValueError:
                pass
    return out


def ring(rounds, warmup, log_dir, timeout=None):
    """Run the bare ring for ``rounds`` rounds in a ROS domain of its own.

    Returns
    -------
    dict
        ``sim``, ``ident``, ``controller``: each process's JSON report
        (the sim's has ``rounds``, ``mismatched``, ``measured``, ``seconds``,
        ``rounds_per_s``; the others ``answered``).
    """
    from domain_coordinator import domain_id
    log_dir = Path(log_dir)
    log_dir.mkdir(parents=True, exist_ok=True)
    timeout = timeout if timeout is not None else 120.0 + rounds / 20.0
    processes = {}
    with domain_id() as domain:
        env = dict(os.environ, ROS_DOMAIN_ID=str(domain),
                   ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1')
        try:
            for role in ('controller', 'ident', 'sim'):
                log = open(log_dir / f'ring_{role}.log', 'wb')
                processes[role] = (subprocess.Popen(
                    [sys.executable, '-m', 'sernn_bench.ring_node', role, '--rounds',
                     str(rounds), '--warmup', str(warmup)], stdout=log,
                    stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env), log)
            deadline = time.monotonic() + timeout
            for role, (popen, _) in processes.items():
                try:
                    code = popen.wait(timeout=max(1.0, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    raise RingError(f'ring {role} did not finish within {timeout:.0f} s; its '
                                    f'log: {log_dir / f"ring_{role}.log"}') from None
                if code != 0:
                    raise RingError(f'ring {role} exited with {code}; its log: '
                                    f'{log_dir / f"ring_{role}.log"}')
        finally:
            for popen, log in processes.values():
                if popen.poll() is None:
                    popen.kill()
                    popen.wait()
                log.close()
    reports = {}
    for role in processes:
        lines = [r for r in _json_lines((log_dir / f'ring_{role}.log').read_text(
            errors='replace')) if r.get('role') == role]
        if not lines:
            raise RingError(f'ring {role} printed no report; its log: '
                            f'{log_dir / f"ring_{role}.log"}')
        reports[role] = lines[-1]
    return reports


def receive_rate(bag, topic='/joint_states'):
    """``(messages, (n - 1) / (last - first log time) [1/s])`` of ``topic`` in ``bag``."""
    from sernn_experiment.bag_reader import read_messages
    times = np.array([m.log_time for m in read_messages(bag, topics=[topic], decode=False)],
                     dtype=float)
    if times.size < 2:
        return times.size, float('nan')
    return times.size, (times.size - 1) / ((times.max() - times.min()) * 1e-9)


def lockstep(duration, out):
    """The recorded lockstep loop of :data:`SCENARIO` for ``duration`` s: /joint_states rate."""
    from sernn_experiment.runner import run_experiment
    from sernn_experiment.scenario import load_scenario
    scenario = load_scenario(SCENARIO).with_changes(duration=duration)
    with open(Path(out).with_suffix('.log'), 'w') as stream:
        t0 = time.perf_counter()
        summary = run_experiment(scenario, out, stream=stream)
        wall = time.perf_counter() - t0
    n, rate = receive_rate(Path(out) / 'bag')
    return {'samples': n, 'samples_per_s': rate, 'command_wall_s': wall,
            'diverged': summary['metrics'].get('diverged')}


def in_process(duration):
    """:func:`sernn_experiment.closed_loop.run` of :data:`SCENARIO`: samples per wall second."""
    from sernn_experiment.closed_loop import run
    from sernn_experiment.scenario import load_scenario
    scenario = load_scenario(SCENARIO).with_changes(duration=duration)
    t0 = time.perf_counter()
    result = run(scenario)
    wall = time.perf_counter() - t0
    n = len(result.log['t'])
    return {'samples': n, 'samples_per_s': n / wall}


def measure(args, out, executors):
    """``args.repeats`` x (executors x (ring, recorded loop), in process); rows of rates."""
    rows = []
    previous = os.environ.get('SERNN_EXECUTOR')
    try:
        for r in range(args.repeats):
            inproc = in_process(args.duration)
            for executor in executors:
                os.environ['SERNN_EXECUTOR'] = executor      # inherited by every process
                tag = f'{executor}_{r}'
                ring_report = ring(args.rounds, args.warmup, out / f'ring_{tag}')
                sim = ring_report['sim']
                if sim['mismatched'] or sim['rounds'] != args.rounds:
                    raise RingError(f'ring miscounted: {ring_report}')
                loop = lockstep(args.duration, out / f'lockstep_{tag}')
                rows.append({'repeat': r, 'executor': executor,
                             'ring_rounds_per_s': sim['rounds_per_s'],
                             'ring_rounds': sim['measured'],
                             'lockstep_samples_per_s': loop['samples_per_s'],
                             'lockstep_samples': loop['samples'],
                             'in_process_samples_per_s': inproc['samples_per_s']})
                print(f'[loop] repeat {r + 1}/{args.repeats}, executor {executor}: ring '
                      f'{sim["rounds_per_s"]:.0f} rounds/s, lockstep '
                      f'{loop["samples_per_s"]:.0f} samples/s, in process '
                      f'{inproc["samples_per_s"]:.0f} samples/s', flush=True)
    finally:
        if previous is None:
            os.environ.pop('SERNN_EXECUTOR', None)
        else:
            os.environ['SERNN_EXECUTOR'] = previous
    return rows


def table(rows):
    """Per executor: medians (and per repeat) of the three rates, lockstep / ring ratio."""
    executors = list(dict.fromkeys(r.get('executor', '') for r in rows))
    return '\n'.join(_table([r for r in rows if r.get('executor', '') == e], e)
                     for e in executors)


def _table(rows, executor):
    ring_rate = float(np.median([r['ring_rounds_per_s'] for r in rows]))
    loop_rate = float(np.median([r['lockstep_samples_per_s'] for r in rows]))
    inproc = float(np.median([r['in_process_samples_per_s'] for r in rows]))
    each = lambda key: ', '.join(f'{r[key]:.0f}' for r in rows)  # noqa: E731
    lines = [f'{"loop, executor " + executor if executor else "loop":58s} {"median":>9s}  '
             'unit        repeats',
             f'{"bare 3-process rclpy ring (same types, QoS, executor)":58s} {ring_rate:9.0f}  '
             f'rounds/s    {each("ring_rounds_per_s")}',
             f'{"recorded lockstep loop over DDS (" + SCENARIO + ")":58s} {loop_rate:9.0f}  '
             f'samples/s   {each("lockstep_samples_per_s")}',
             f'{"in-process closed loop (" + SCENARIO + ")":58s} {inproc:9.0f}  '
             f'samples/s   {each("in_process_samples_per_s")}',
             f'recorded lockstep / bare ring: {loop_rate / ring_rate:.3f} '
             '(medians; per repeat: '
             + ', '.join(f'{r["lockstep_samples_per_s"] / r["ring_rounds_per_s"]:.3f}'
                         for r in rows) + ')']
    return '\n'.join(lines)


def main(args):
    """``sernn-bench loop``: the table of the module docstring."""
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix='sernn_loop_bench_'))
    out.mkdir(parents=True, exist_ok=True)
    load_before = os.getloadavg()
    print(f'[loop] {args.repeats} repeat(s): ring {args.rounds} rounds ({args.warmup} warm-up), '
          f'{SCENARIO} {args.duration:g} s recorded and in process; load average '
          f'{load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}; files in {out}',
          flush=True)
    from sernn_node_common.executor import EXECUTORS, executor_name
    executors = args.executors.split(',') if args.executors else [executor_name()]
    unknown = [e for e in executors if e not in EXECUTORS]
    if unknown:
        print(f'sernn-bench loop: --executors {args.executors!r}: {unknown} not in '
              f'{list(EXECUTORS)}', file=sys.stderr)
        return 2
    rows = measure(args, out, executors)
    load_after = os.getloadavg()
    text = table(rows)
    print(text)
    print(f'load average after: {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f}; '
          f'{os.cpu_count()} CPUs')
    (out / 'loop.json').write_text(json.dumps({'rows': rows, 'load_before': load_before,
                                               'load_after': load_after}, indent=1))
    return 0


def add_parser(sub):
    """Register ``loop`` on the ``sernn-bench`` sub-parsers."""
    lp = sub.add_parser('loop', help='lockstep loop over DDS vs a bare rclpy ring, in process')
    lp.set_defaults(command=main)
    lp.add_argument('--duration', type=float, default=5.0,
                    help='sim seconds of the recorded and in-process loops (default 5)')
    lp.add_argument('--rounds', type=int, default=1000, help='ring rounds (default 1000)')
    lp.add_argument('--warmup', type=int, default=50,
                    help='ring rounds not timed (default 50)')
    lp.add_argument('--repeats', type=int, default=1, help='interleaved repeats (default 1)')
    lp.add_argument('--executors', default=None,
                    help='comma-separated executors to measure, interleaved (events, '
                    'single_threaded; default: SERNN_EXECUTOR or events)')
    lp.add_argument('--out', default=None, help='folder for the bags and logs (default: a '
                    'new temporary folder)')
    return lp
