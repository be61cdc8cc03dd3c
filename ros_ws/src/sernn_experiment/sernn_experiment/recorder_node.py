"""Record topics into a rosbag2 MCAP bag: the ``sernn_recorder`` node.

The node subscribes raw (serialized CDR, ``raw=True``) to a list of topics,
each as soon as its type is known (given, or discovered from the ROS graph),
and writes every message with its receive time (log time) and its source
time (publish time) through :class:`sernn_experiment.bag_writer.BagWriter`.

QoS: each subscription keeps all samples (``KEEP_ALL``) and is reliable
unless a publisher offers only best effort, and transient-local when all
publishers offer it (rosbag2's adaptation rule), so that a reliable publisher
is slowed down rather than a message lost.  Messages received are counted per
topic.

Stopping: SIGINT or SIGTERM ends the recording cleanly: the messages already
delivered to the recorder's subscriptions are taken and written, then the
file is completed (summary, statistics) and ``metadata.yaml`` written.  A
SIGKILL leaves a file whose complete chunks are readable (chunks are closed
at least every ``--flush-period`` seconds).

Command line (thin; everything else is :class:`BagRecorder`)::

    sernn_recorder -o BAG_DIR [--type TOPIC=pkg/msg/Type ...] TOPIC [TOPIC ...]
        [--chunk-size BYTES] [--compression zstd|lz4|none] [--flush-period S]
        [--ros-args ...]

It prints one line ``sernn_recorder: subscribed <topic> [<type>]`` per
subscription, ``sernn_recorder: recording`` once every topic is subscribed,
``sernn_recorder: matched <json {topic: matched publishers}>`` whenever
those counts change,
and at exit ``sernn_recorder: stopped <json counts>``.

In a Python process, :class:`RecorderThread` runs the same node in a
background executor (``start()``, ``wait_until_subscribed()``, ``stop()``).
"""

import functools
import json
import os
from pathlib import Path
import sys
import threading
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from sernn_experiment.bag_writer import BagWriter
from sernn_experiment.offered_qos import qos_profile_to_dict
from sernn_node_common.executor import create_subscription_with_info, make_executor
from sernn_node_common.stop_request import StopRequest

__all__ = ['BagRecorder', 'RecorderThread', 'import_message_type', 'main', 'recorder_command',
           'subscription_qos']


def subscription_qos(offered_profiles):
    """QoS to request from publishers offering ``offered_profiles`` (rosbag2's rule).

    Parameters
    ----------
    offered_profiles : list of rclpy.qos.QoSProfile

    Returns
    -------
    rclpy.qos.QoSProfile
        ``KEEP_ALL``; reliable unless some publisher is best effort;
        transient local only if every publisher is.
    """
    reliable = all(p.reliability != ReliabilityPolicy.BEST_EFFORT for p in offered_profiles)
    transient = bool(offered_profiles) and all(
        p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered_profiles)
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL, depth=1,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if transient
                    else DurabilityPolicy.VOLATILE))


class BagRecorder(Node):
    """A node that records topics into a bag directory.

    Parameters
    ----------
    output : str or os.PathLike
        Bag directory to create (see :class:`BagWriter`).
    topics : sequence of str
        Topics to record (fully qualified names).
    types : dict of str to str, optional
        ``{topic: 'pkg/msg/Type'}`` for topics not to wait for in the graph.
    node_name : str, optional
    discovery_period : float, optional
        Seconds between graph look-ups for topics not subscribed yet.
    context : rclpy.context.Context, optional
    **writer_options
        ``chunk_size``, ``compression``, ``flush_period``, ``custom_data``
        for :class:`BagWriter`.

    Attributes
    ----------
    bag : BagWriter
    """

    def __init__(self, output, topics, types=None, node_name='sernn_recorder',
                 discovery_period=0.1, context=None, **writer_options):
        super().__init__(node_name, context=context, start_parameter_services=False)
        if not topics:
            raise ValueError('no topic to record')
        self._wanted = [self.resolve_topic_name(t) for t in topics]
        self._given_types = {self.resolve_topic_name(t): v for t, v in (types or {}).items()}
        unknown = set(self._given_types) - set(self._wanted)
        if unknown:
            raise ValueError(f'--type given for topics not recorded: {sorted(unknown)}')
        self._count_lock = threading.Lock()
        self._topic_subscriptions = {}
        self._topic_types = {}
        self._received = {t: 0 for t in self._wanted}
        self.bag = BagWriter(output, **writer_options)
        self._discovery_timer = self.create_timer(discovery_period, self._discover)
        self._matched = {}
        self._match_timer = self.create_timer(discovery_period, self._report_matches)
        self._discover()

    # ------------------------------------------------------------------ graph
    def _discover(self):
        missing = [t for t in self._wanted if t not in self._topic_subscriptions]
        if not missing:
            self._discovery_timer.cancel()
            return
        graph = dict(self.get_topic_names_and_types())
        for topic in missing:
            type_name = self._given_types.get(topic)
            if type_name is None:
                if not self.get_publishers_info_by_topic(topic):
                    # Only subscribers so far: wait for a publisher, whose offered
                    # QoS (durability) the subscription must take.
                    continue
                names = graph.get(topic, [])
                if len(names) > 1:
                    self.get_logger().warn(
                        f'{topic} has several types {names}; not recorded', once=True)
                    continue
                if not names:
                    continue
                type_name = names[0]
            self._subscribe(topic, type_name)
        if all(t in self._topic_subscriptions for t in self._wanted):
            self._discovery_timer.cancel()
            print('sernn_recorder: recording', flush=True)

    def _report_matches(self):
        """Print ``sernn_recorder: matched {topic: publishers}`` whenever it changes.

        A runner waits on this line before it starts the publishers' data flow:
        a publisher that the graph shows is not necessarily matched yet.
        """
        matched = {topic: subscription.get_publisher_count()
                   for topic, subscription in self._topic_subscriptions.items()}
        if matched != self._matched:
            self._matched = matched
            print(f'sernn_recorder: matched {json.dumps(matched)}', flush=True)

    def _offers(self, topic):
        return [info for info in self.get_publishers_info_by_topic(topic)]

    def _subscribe(self, topic, type_name):
        message_type = import_message_type(type_name)
        offers = self._offers(topic)
        if offers:
            self._add_to_bag(topic, type_name, offers)
        self._topic_types[topic] = type_name
        self._topic_subscriptions[topic] = create_subscription_with_info(
            self, message_type, topic, functools.partial(self._on_message, topic),
            subscription_qos([o.qos_profile for o in offers]), raw=True)
        print(f'sernn_recorder: subscribed {topic} [{type_name}]', flush=True)

    def _add_to_bag(self, topic, type_name, offers):
        if topic in self.bag.topics:
            return
        type_hash = ''
        for info in offers:
            text = str(info.topic_type_hash)
            if text.startswith('RIHS'):
                type_hash = text
        self.bag.add_topic(
            topic, type_name,
            offered_qos_profiles=[qos_profile_to_dict(o.qos_profile) for o in offers] or None,
            type_hash=type_hash or None)

    # ------------------------------------------------------------------ data
    def _on_message(self, topic, data, info):
        if topic not in self.bag.topics:
            self._add_to_bag(topic, self._topic_types[topic], self._offers(topic))
        received = info.get('received_timestamp') or time.time_ns()
        source = info.get('source_timestamp') or received
        self.bag.write(topic, data, received, source, info.get('publication_sequence_number'))
        with self._count_lock:
            self._received[topic] += 1

    @property
    def received(self):
        """``{topic: messages received}`` (every one of them is in the bag)."""
        with self._count_lock:
            return dict(self._received)

    @property
    def subscribed(self):
        """True once every topic has a subscription."""
        return all(t in self._topic_subscriptions for t in self._wanted)

    def drain(self, executor, timeout=5.0, idle=0.05):
        """Take the messages already delivered to the subscriptions.

        Spins ``executor`` until no message arrives for ``idle`` seconds, or
        ``timeout`` seconds in all.
        """
        self._discovery_timer.cancel()
        deadline = time.monotonic() + timeout
        last_total, last_change = sum(self.received.values()), time.monotonic()
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=idle / 5)
            total = sum(self.received.values())
            if total != last_total:
                last_total, last_change = total, time.monotonic()
            elif time.monotonic() - last_change >= idle:
                break

    def close(self):
        """Stop recording, complete the file and write metadata.yaml; return the metadata."""
        self._discovery_timer.cancel()
        self._match_timer.cancel()
        for subscription in self._topic_subscriptions.values():
            self.destroy_subscription(subscription)
        self._topic_subscriptions.clear()
        for topic, type_name in self._topic_types.items():
            if topic not in self.bag.topics:
                self.bag.add_topic(topic, type_name)
        return self.bag.close()


def import_message_type(type_name):
    """The Python class of ``pkg/msg/Type``."""
    import importlib
    parts = type_name.split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or parts[1] != 'msg':
        raise ValueError(f'message type name {type_name!r} not understood: expected pkg/msg/Type')
    module = importlib.import_module(f'{parts[0]}.msg')
    return getattr(module, parts[2])


class RecorderThread:
    """A :class:`BagRecorder` spun by its own executor in a background thread.

    For a Python process (the experiment runner, tests) that wants to record
    without a subprocess.  ``context`` must be initialised (``rclpy.init``).

    Parameters
    ----------
    output, topics, types, **options
        As for :class:`BagRecorder`.
    context : rclpy.context.Context, optional
    """

    def __init__(self, output, topics, types=None, context=None, **options):
        self.node = BagRecorder(output, topics, types=types, context=context, **options)
        self._executor = make_executor(context=context)
        self._executor.add_node(self.node)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True, name='recorder')
        self.metadata = None

    def _spin(self):
        try:
            while not self._stop.is_set():
                self._executor.spin_once(timeout_sec=0.05)
            self.node.drain(self._executor)
        except ExternalShutdownException:
            pass

    def start(self):
        self._thread.start()
        return self

    def wait_until_subscribed(self, timeout):
        """Wait until every topic has a subscription; raise TimeoutError otherwise."""
        deadline = time.monotonic() + timeout
        while not self.node.subscribed:
            if time.monotonic() > deadline:
                raise TimeoutError(f'recorder not subscribed to all topics after {timeout} s')
            time.sleep(0.01)

    @property
    def received(self):
        return self.node.received

    def stop(self, timeout=10.0):
        """Drain, close the bag, destroy the node; return the bag's metadata."""
        self._stop.set()
        self._thread.join(timeout)
        try:
            self.metadata = self.node.close()
        finally:
            self._executor.shutdown(timeout_sec=1.0)
            self.node.destroy_node()
        return self.metadata

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc_info):
        if self.metadata is None:
            self.stop()


def recorder_command(output, topics, types=None, chunk_size=None, compression=None,
                     flush_period=None, node_name=None):
    """The command line that starts ``sernn_recorder`` as a subprocess.

    For a runner: start it with :class:`subprocess.Popen` (in the experiment's
    environment: ROS_DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), wait
    for the line ``sernn_recorder: recording`` (or for a subscriber on each
    topic), run the experiment, then send SIGINT and wait for exit code 0.

    Parameters
    ----------
    output : str or os.PathLike
        Bag directory to create.
    topics : sequence of str
    types : dict of str to str, optional
        ``{topic: 'pkg/msg/Type'}``.
    chunk_size, compression, flush_period, node_name : optional
        As the command-line options of the same names.

    Returns
    -------
    list of str
    """
    from ament_index_python.packages import get_package_prefix
    executable = os.path.join(
        get_package_prefix('sernn_experiment'), 'lib', 'sernn_experiment', 'sernn_recorder')
    command = [executable, '-o', str(output)]
    for topic, type_name in (types or {}).items():
        command += ['--type', f'{topic}={type_name}']
    for flag, value in (('--chunk-size', chunk_size), ('--compression', compression),
                        ('--flush-period', flush_period), ('--node-name', node_name)):
        if value is not None:
            command += [flag, str(value)]
    return command + [str(t) for t in topics]


def _parse_args(argv, prog='sernn_recorder'):
    from sernn_experiment.cli_errors import CommandParser
    parser = CommandParser(prog=prog, description='Record ROS 2 topics into a rosbag2 MCAP bag.')
    parser.add_argument('topics', nargs='+', help='topics to record')
    parser.add_argument('-o', '--output', required=True,
                        help='bag directory to create (must not exist or be empty)')
    parser.add_argument('--type', action='append', default=[], metavar='TOPIC=pkg/msg/Type',
                        help="a topic's type (otherwise discovered from its publishers)")
    parser.add_argument('--chunk-size', type=int, default=768 * 1024,
                        help='chunk size in bytes (default %(default)s)')
    parser.add_argument('--compression', choices=('zstd', 'lz4', 'none'), default='zstd')
    parser.add_argument('--flush-period', type=float, default=1.0,
                        help='close a chunk at least every so many seconds (default %(default)s)')
    parser.add_argument('--node-name', default='sernn_recorder')
    args = parser.parse_args(argv)
    types = {}
    for item in args.type:
        topic, sep, type_name = item.partition('=')
        if not sep or not topic or not type_name:
            parser.error(f'--type {item!r}: expected TOPIC=pkg/msg/Type')
        types[topic] = type_name
    args.types = types
    return args


def record_command(argv):
    """``sernn_recorder`` with ``argv`` (``argv[0]``: the program); bad input raises."""
    options = _parse_args(rclpy.utilities.remove_ros_args(argv)[1:],
                          prog=Path(argv[0]).name if argv else 'sernn_recorder')
    # Own signal handling: SIGINT/SIGTERM stop the loop, then the bag is drained and closed.
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    stop = StopRequest().install()
    node = None
    executor = make_executor()
    try:
        node = BagRecorder(
            options.output, options.topics, types=options.types, node_name=options.node_name,
            chunk_size=options.chunk_size, compression=options.compression,
            flush_period=options.flush_period)
        executor.add_node(node)
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.1)
        node.drain(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            metadata = node.close()
            counts = {t['topic_metadata']['name']: t['message_count']
                      for t in metadata['topics_with_message_count']}
            print(f'sernn_recorder: stopped {json.dumps(counts)}', flush=True)
            executor.shutdown(timeout_sec=1.0)
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def main(args=None):
    """Entry point of ``sernn_recorder`` (see the module docstring); bad input: exit 2."""
    from sernn_experiment.cli_errors import run_command, split_debug
    argv, debug = split_debug(sys.argv if args is None else args)
    return run_command('sernn_recorder', record_command, argv, debug=debug)


if __name__ == '__main__':
    sys.exit(main())
