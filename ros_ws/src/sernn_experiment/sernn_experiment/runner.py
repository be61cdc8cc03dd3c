"""``sernn-experiment run SCENARIO``: the closed-loop experiment over DDS, recorded.

Starts the recorder, ``sernn_ident``, ``loq_controller`` and ``puma_sim`` as
separate processes in the ROS domain ``ROS_DOMAIN_ID`` names when
it is set (so that ``ros2 topic echo`` or a plotter can watch the run live;
:func:`experiment_domain`), else in a free domain of their own (the
scenario's ``sim.mode``: lockstep unless it says realtime; the console says
which; a realtime run's processes get ``SERNN_LOCK_MEMORY=1`` and
``SERNN_THREAD_PRIORITY=50`` unless the environment sets them,
:mod:`sernn_node_common.memory_lock`, :mod:`sernn_node_common.thread_priority`;
the recorder keeps the normal priority); shows progress
(sim time, rate) while the sim runs the scenario's duration, stops
everything cleanly (controller and identifier first, the recorder last, so
that it takes every message), then writes the experiment folder::

    DIR/bag/            rosbag2 MCAP bag (metadata.yaml holds the scenario)
    DIR/params/         the params files the nodes ran with
    DIR/logs/           each process's stdout/stderr
    DIR/statistics/     each node's publication counts
    DIR/plots/*.png     tracking, errors, torques, forgetting, covariance
    DIR/summary.json    scenario, seed, versions, metrics, messages per topic
                        (strict JSON: null for a missing or non-finite number)
    DIR/report.md       the headline numbers and the plots
    DIR/.sernn-experiment-run   the marker: this folder was made by the runner

``--force`` replaces an existing folder only if it holds that marker (a
folder the runner made); any other non-empty folder, a file or a link is
refused. The default folder ``results/<name>_seed<seed>`` stays inside
``results/``: a scenario name must be a plain name (no ``/``, no ``..``).

SIGINT or SIGTERM (once or more) during ``run`` stops the run: every process
it started is stopped as at a normal end (the recorder last, its bag closed),
no report or summary is written, a line on stderr says so, and the exit
status is 0 without a traceback (issue 10: every executable).  Before, a
SIGTERM killed the runner alone and left its four processes running.
"""

import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import yaml

from sernn_experiment.cli_errors import CommandParser, InputError, non_negative_int, \
    positive_float
from sernn_experiment.experiment_report import SCENARIO_KEY, report_from_bag
from sernn_experiment.node_params import EXPERIMENT_TOPICS, write_node_params
from sernn_experiment.realtime_timing import realtime_timing, timing_lines
from sernn_experiment.scenario import check_name, load_scenario
from sernn_ident import strict_json
from sernn_node_common.memory_lock import LOCK_ENV
from sernn_node_common.stop_request import StopRequest
from sernn_node_common.thread_priority import DEFAULT_PRIORITY, PRIORITY_ENV

#: The file that marks a folder as made by the runner (``--force`` replaces only those).
RUN_MARKER = '.sernn-experiment-run'
#: Parent of the default experiment folders.
RESULTS_ROOT = Path('results')


#: Topics whose publishers are transient-local (the recorder must discover them).
TRANSIENT_LOCAL_TOPICS = ('/loq_controller/reference',)

#: Publishers per topic of the identifier and the controller.
NODE_TOPICS = {'/sernn/weights': 1, '/sernn/prediction': 1, '/effort_controller/commands': 1,
               '/loq_controller/reference': 1, '/loq_controller/state_estimate': 1,
               '/diagnostics': 2}


def _recorder_matched(output, expected):
    """True when the recorder's last ``matched`` line has ``expected`` publishers per topic."""
    lines = [line for line in output.splitlines() if line.startswith('sernn_recorder: matched ')]
    if not lines:
        return False
    matched = json.loads(lines[-1][len('sernn_recorder: matched '):])
    return all(matched.get(topic, 0) >= count for topic, count in expected.items())


class ExperimentError(RuntimeError):
    """A process of the experiment failed; the message says which and where its log is."""


class ExperimentInterrupted(Exception):
    """SIGINT or SIGTERM asked the run to stop (see the module docstring)."""


#: Set by the signal handlers of :func:`main` (never raise: the run stops its processes
#: itself, and a second signal cannot interrupt that); the run's waits check it.
STOP_REQUESTED = StopRequest()


def executable(package, name):
    """A node executable of the colcon install, found through the ament index."""
    from ament_index_python.packages import get_package_prefix
    path = Path(get_package_prefix(package)) / 'lib' / package / name
    if not path.exists():
        raise ExperimentError(f'{path} not found: build the workspace (make build)')
    return str(path)


class Process:
    """One process of the experiment with its output in ``logs/<name>.log``."""

    def __init__(self, name, command, env, log_dir):
        self.name = name
        self.log_path = Path(log_dir) / f'{name}.log'
        self._log = open(self.log_path, 'wb')
        self.popen = subprocess.Popen(command, stdout=self._log, stderr=subprocess.STDOUT,
                                      stdin=subprocess.DEVNULL, env=env)

    def running(self):
        return self.popen.poll() is None

    def output(self):
        self._log.flush()
        return self.log_path.read_text(errors='replace')

    def stop(self, timeout=15.0):
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            if self.popen.poll() is not None:
                break
            self.popen.send_signal(sig)
            try:
                self.popen.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                continue
        self._log.close()
        return self.popen.returncode


def _wait(predicate, timeout, what, processes=()):
    deadline = time.monotonic() + timeout
    while not predicate():
        if STOP_REQUESTED.is_set():
            raise ExperimentInterrupted(f'interrupted while waiting for {what}')
        for process in processes:
            if not process.running():
                raise ExperimentError(
                    f'{process.name} exited with {process.popen.returncode} while waiting for '
                    f'{what}; its log: {process.log_path}\n{process.output()[-2000:]}')
        if time.monotonic() > deadline:
            raise ExperimentError(f'timed out after {timeout:.0f} s waiting for {what}')
        time.sleep(0.05)


class Progress:
    """Prints sim time and rate from /clock once a second (its own rclpy context)."""

    def __init__(self, domain_id, duration, stream=sys.stdout):
        import rclpy
        from sernn_node_common.executor import make_executor
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock

        self.duration = duration
        self.stream = stream
        self.sim_time = 0.0
        self.context = rclpy.context.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node('sernn_experiment_progress', context=self.context)
        self.node.create_subscription(
            Clock, '/clock', self._on_clock,
            QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
        self.executor = make_executor(context=self.context)
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _on_clock(self, msg):
        self.sim_time = msg.clock.sec + msg.clock.nanosec * 1e-9

    def _run(self):
        last = (time.monotonic(), 0.0)
        next_print = time.monotonic() + 1.0
        while not self._stop.is_set():
            self.executor.spin_once(timeout_sec=0.1)
            now = time.monotonic()
            if now >= next_print:
                rate = (self.sim_time - last[1]) / (now - last[0])
                last = (now, self.sim_time)
                next_print = now + 1.0
                print(f'  sim time {self.sim_time:7.2f} / {self.duration:.2f} s   '
                      f'({rate:5.2f} x real time, {rate * 100:5.0f} samples/s)',
                      file=self.stream, flush=True)

    def close(self):
        self._stop.set()
        self._thread.join(timeout=5.0)
        self.executor.shutdown(timeout_sec=2.0)
        self.node.destroy_node()
        import rclpy
        rclpy.try_shutdown(context=self.context)


def versions():
    """Versions of the project and of the libraries the result depends on."""
    from importlib import metadata
    result = {'python': sys.version.split()[0]}
    for dist in ('ros-jazzy-rclpy', 'numpy', 'pin', 'mcap', 'sernn_experiment',
                 'sernn_ident', 'loq_controller', 'puma_sim'):
        try:
            result[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            result[dist] = None
    try:
        root = Path(__file__).resolve().parents[3]
        result['git'] = subprocess.run(['git', '-C', str(root), 'rev-parse', '--short', 'HEAD'],
                                       capture_output=True, text=True,
                                       timeout=5).stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        result['git'] = None
    return result


def _prepare(out, force):
    """Create the experiment folder ``out`` with its marker; replace only a runner's folder."""
    out = Path(out)
    if out.is_symlink() or (out.exists() and not out.is_dir()):
        raise InputError(f'--out {out}: exists and is not a folder; expected a new or empty '
                         'folder, or with --force one that sernn-experiment run made')
    if out.exists() and any(out.iterdir()):
        if not force:
            raise InputError(f'--out {out}: exists and is not empty; use --force to replace '
                             'it (only a folder that sernn-experiment run made)')
        if not (out / RUN_MARKER).is_file():
            raise InputError(f'--out {out}: not made by sernn-experiment run (no {RUN_MARKER} '
                             'in it); --force replaces only such folders: choose another '
                             '--out or empty it yourself')
        shutil.rmtree(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / RUN_MARKER).write_text('made by sernn-experiment run; run --force may replace '
                                  'this folder\n')
    for sub in ('params', 'logs', 'statistics'):
        (out / sub).mkdir()
    return out


def default_out(scenario, root=RESULTS_ROOT):
    """``root/<name>_seed<seed>``; refused if the name would leave ``root``."""
    check_name(scenario.name)
    out = Path(root) / f'{scenario.name}_seed{scenario.seed}'
    if Path(root).resolve() not in out.resolve().parents:
        raise InputError(f'scenario name={scenario.name!r} is not allowed; the folder {out} '
                         f'would leave {root}')
    return out


def _store_scenario(bag, scenario):
    """Put the scenario into the bag's metadata.yaml (custom_data), for `report BAG`."""
    path = Path(bag) / 'metadata.yaml'
    document = yaml.safe_load(path.read_text())
    info = document['rosbag2_bagfile_information']
    custom = info.get('custom_data') or {}
    custom[SCENARIO_KEY] = yaml.safe_dump(scenario.to_dict())
    info['custom_data'] = custom
    path.write_text(yaml.safe_dump(document, sort_keys=False))


#: Domain ids ROS 2 accepts (rmw: 0-232; 0-101 are safe with the default ports on Linux).
DOMAIN_RANGE = (0, 232)


def user_domain(environ=None):
    """``ROS_DOMAIN_ID`` of ``environ`` (default ``os.environ``) as an int; None if unset
    or empty.

    Raises
    ------
    InputError
        it is not an integer in :data:`DOMAIN_RANGE`.
    """
    text = (os.environ if environ is None else environ).get('ROS_DOMAIN_ID', '').strip()
    if not text:
        return None
    low, high = DOMAIN_RANGE
    if not text.isdigit() or not low <= int(text) <= high:
        raise InputError(f'ROS_DOMAIN_ID = {text!r} is not allowed: an integer in '
                         f'[{low}, {high}], or unset for a private domain')
    return int(text)


@contextlib.contextmanager
def experiment_domain(environ=None):
    """The run's ROS domain: ``(id, where it came from)``.

    The user's (:func:`user_domain`) when ``ROS_DOMAIN_ID`` is set, so that the
    run can be watched live; else a free domain locked for the run
    (``domain_coordinator``), so that nothing else on the machine joins it.
    """
    domain = user_domain(environ)
    if domain is not None:
        yield domain, 'from ROS_DOMAIN_ID: watch it live there'
        return
    from domain_coordinator import domain_id as locked_domain_id
    with locked_domain_id() as domain:
        yield domain, 'a private domain; set ROS_DOMAIN_ID to watch the run live'


def node_environment(scenario, domain, environ=None):
    """The environment of a run's processes: ``environ`` (default ``os.environ``) with
    the run's ``ROS_DOMAIN_ID``, discovery on this host only, unbuffered output, and
    for a realtime scenario ``SERNN_LOCK_MEMORY=1`` and ``SERNN_THREAD_PRIORITY=50``
    unless ``environ`` sets them (:mod:`sernn_node_common.memory_lock`: fewer missed
    deadlines under page reclaim; :mod:`sernn_node_common.thread_priority`: the nodes
    before a CPU hog).
    """
    env = dict(os.environ if environ is None else environ, ROS_DOMAIN_ID=str(domain),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1')
    if scenario.sim.get('mode') == 'realtime':
        env.setdefault(LOCK_ENV, '1')
        env.setdefault(PRIORITY_ENV, str(DEFAULT_PRIORITY))
    return env


def run_experiment(scenario, out, force=False, stream=sys.stdout, node_parameters=None,
                   environ=None):
    """Run ``scenario`` (a Scenario, name or path) over DDS into folder ``out``.

    ``node_parameters``: ROS parameters set on top of the scenario's, per node,
    e.g. ``{'loq_controller': {'snapshot_wait': 0.0}}`` (each node checks them).
    ``environ``: the environment the run's processes start from (default
    ``os.environ``; :func:`node_environment`), e.g. with ``SERNN_THREAD_PRIORITY``.

    Returns
    -------
    dict
        The summary (also written to ``out/summary.json``).
    """
    if isinstance(scenario, (str, Path)):
        scenario = load_scenario(scenario)
    user_domain(environ)                # a bad ROS_DOMAIN_ID fails before any folder is made
    out = _prepare(out, force)
    say = lambda text: print(text, file=stream, flush=True)  # noqa: E731
    paths = write_node_params(scenario, out / 'params', state_readers=3, truth_readers=1,
                              statistics_dir=out / 'statistics', overrides=node_parameters)
    processes = []
    with experiment_domain(environ) as (domain, origin):
        env = node_environment(scenario, domain, environ)
        say(f'[experiment] {scenario.name}: seed {scenario.seed}, {scenario.duration} s, '
            f'ROS_DOMAIN_ID {domain} ({origin}), output {out}')
        progress = None
        try:
            # Every topic is subscribed at once (types given), so that the sim sees
            # the recorder among its subscribers and waits for it; only the
            # transient-local reference is left to discovery, so that its
            # subscription takes the publisher's durability (reference(0)).
            recorder_command = [executable('sernn_experiment', 'sernn_recorder'),
                                '-o', str(out / 'bag')]
            for topic, type_name in EXPERIMENT_TOPICS.items():
                if topic not in TRANSIENT_LOCAL_TOPICS:
                    recorder_command += ['--type', f'{topic}={type_name}']
            recorder_command += list(EXPERIMENT_TOPICS)
            recorder = Process('recorder', recorder_command, env, out / 'logs')
            processes.append(recorder)
            _wait(lambda: 'sernn_recorder: subscribed /diagnostics' in recorder.output(), 60,
                  'the recorder to start', [recorder])
            for node in ('sernn_ident', 'loq_controller'):
                processes.append(Process(node, [executable(node, node), '--ros-args',
                                                '--params-file', str(paths[node])],
                                         env, out / 'logs'))
            # The recorder must have matched every publisher of the two nodes before
            # the sim starts the data flow (a volatile message sent earlier is lost).
            _wait(lambda: _recorder_matched(recorder.output(), NODE_TOPICS), 60,
                  'the recorder to match the identifier and controller', processes)
            progress = Progress(domain, scenario.duration, stream)
            sim = Process('puma_sim', [executable('puma_sim', 'puma_sim'), '--ros-args',
                                       '--params-file', str(paths['puma_sim'])],
                          env, out / 'logs')
            processes.append(sim)
            say(f"[experiment] nodes started; running ({scenario.sim.get('mode', 'lockstep')})")
            started = time.monotonic()
            _wait(lambda: not sim.running(), max(600.0, 60.0 * scenario.duration),
                  'the simulation to finish', [p for p in processes if p is not sim])
            if sim.popen.returncode != 0:
                raise ExperimentError(f'puma_sim exited with {sim.popen.returncode}; '
                                      f'its log: {sim.log_path}\n{sim.output()[-2000:]}')
            say(f'[experiment] simulation done in {time.monotonic() - started:.1f} s wall')
        finally:
            if progress is not None:
                progress.close()
            # controller and identifier first, the recorder last: it drains what they sent
            for process in sorted(processes, key=lambda p: p.name == 'recorder'):
                process.stop()
    if STOP_REQUESTED.is_set():
        raise ExperimentInterrupted('interrupted')
    _store_scenario(out / 'bag', scenario)
    published = {}
    for stats in (out / 'statistics').glob('*.json'):
        for topic, count in json.loads(stats.read_text()).get('published', {}).items():
            published[topic] = published.get(topic, 0) + count   # /diagnostics: 3 nodes
    say('[experiment] computing metrics and plots from the bag')
    summary = report_from_bag(out / 'bag', out, published=published)
    summary['scenario'] = dict(scenario.to_dict(), **summary['scenario'])
    summary['versions'] = versions()
    sim_statistics = out / 'statistics' / 'puma_sim.json'
    timing = realtime_timing(json.loads(sim_statistics.read_text())) \
        if sim_statistics.is_file() else None
    if timing is not None:
        summary['realtime'] = timing
        with open(out / 'report.md', 'a') as report:
            report.write('\n'.join(timing_lines(timing)))
    strict_json.write(out / 'summary.json', summary)
    return summary


def main(argv=None):
    """``sernn-experiment run SCENARIO [--out DIR] [--seed N] [--duration S] [--force]``."""
    parser = CommandParser(
        prog='sernn-experiment run',
        description='Run a closed-loop scenario over DDS with the three nodes, recorded.')
    parser.add_argument('scenario', help='scenario name (config/scenarios) or YAML path')
    parser.add_argument('--out', help='experiment folder (default results/<name>_seed<seed>)')
    parser.add_argument('--seed', type=non_negative_int, help="override the scenario's seed")
    parser.add_argument('--duration', type=positive_float,
                        help="override the scenario's duration [s]")
    parser.add_argument('--force', action='store_true',
                        help='replace an existing folder that sernn-experiment run made')
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario)
    if args.seed is not None or args.duration is not None:
        scenario = scenario.with_changes(seed=args.seed, duration=args.duration)
    out = Path(args.out) if args.out else default_out(scenario)
    STOP_REQUESTED.install()
    try:
        summary = run_experiment(scenario, out, force=args.force)
    except ExperimentInterrupted as error:
        print(f'[experiment] {error}: every process stopped; no report (the bag in {out} '
              'holds the run so far)', file=sys.stderr)
        return 0
    except ExperimentError as error:
        print(f'[experiment] FAILED: {error}', file=sys.stderr)
        return 1
    m = summary['metrics']
    print(f'[experiment] bag:     {out / "bag"}')
    print(f'[experiment] report:  {out / "report.md"}  (plots in {out / "plots"})')
    print(f'[experiment] summary: {out / "summary.json"}')
    print(f"[experiment] diverged {m['diverged']}; after 0.5 s RMS: true position "
          f"{m['rms_true_position']:.4f} rad, integrated position "
          f"{m['rms_estimated_position']:.4f} rad, true velocity "
          f"{m['rms_true_velocity']:.4f} rad/s; dead-reckoning floor "
          f"{m['dead_reckoning_floor']:.4f} rad")
    lost = {t: row for t, row in summary['messages'].items()
            if 'published' in row and row['published'] != row['recorded']}
    timing = summary.get('realtime')
    if timing is not None:
        latency = timing['latency_ms'] or {'p50': float('nan'), 'p99': float('nan')}
        print(f"[experiment] realtime: sense-to-command latency p50 {latency['p50']:.2f} ms, "
              f"p99 {latency['p99']:.2f} ms; missed deadlines {timing['missed_deadlines']} of "
              f"{timing['samples']} samples")
    print('[experiment] every published message recorded' if not lost else
          f'[experiment] WARNING: published != recorded on {lost}')
    return 0
