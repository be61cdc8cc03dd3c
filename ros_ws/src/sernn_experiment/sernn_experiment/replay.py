"""Replay a bag onto its topics: the ``sernn_replay`` node.

Each message is published unchanged (``Publisher.publish(bytes)``, a raw
serialized publish) on its recorded topic, with the type named by the topic's
schema, in log (receive) time order, either

* with the recorded timing, scaled by ``rate`` (2.0 = twice as fast), paced
  on the steady clock; or
* in lockstep (``--lockstep``): no timing, as fast as the subscribers take
  them.  The publishers are reliable and keep all samples, so DDS flow
  control holds a publisher back while its unacknowledged samples fill its
  history (a subscriber that keeps all samples and does not take them stops
  acknowledging); at the end the player waits until every subscriber has
  acknowledged everything.  (Waiting for the acknowledgement of each single
  message is not done: with Fast DDS in Jazzy an acknowledgement takes up to
  a heartbeat period, and a sample acknowledged that way was seen not to
  wake the subscriber's executor.)

``/clock`` (rosgraph_msgs/Clock): with ``clock='auto'`` (default), a bag
that recorded ``/clock`` has it replayed like any other topic; otherwise a
clock message carrying the message's recorded log time is published before
each message.  ``'log_time'`` always does the latter (and skips a recorded
``/clock``), ``'none'`` publishes no clock.

Namespaces (:mod:`sernn_experiment.bag_namespace`): by default every topic
goes to its recorded name (a loop recorded under ``/arm1`` to
``/arm1/joint_states``, ...). ``namespace='/arm1'`` replays only that loop's
topics; ``to_namespace='/arm2'`` publishes the loop's topics (the one named,
or the bag's only loop, detected) under ``/arm2`` instead. Where a loop is
chosen, its clock is ``<namespace>/clock`` (as ``closed_loop.launch.py``
remaps it), recorded or synthesized.

Command line::

    sernn_replay BAG [--rate R | --lockstep] [--topics T ...] [--clock auto|log_time|none]
        [--namespace NS] [--to-namespace NS] [--wait-for-subscribers SECONDS] [--ros-args ...]

SIGINT and SIGTERM (once or more) stop the player between two messages: it
publishes nothing more, does not wait for acknowledgements, and exits with
status 0 and no traceback (rclpy's own handlers are off: one that shuts the
context down under a publishing loop ended it with an RCLError traceback).
"""

from pathlib import Path
import sys
import time

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.time import Time
import yaml

from sernn_experiment.bag_namespace import (choose_namespace, loop_topic,
                                            normalize_namespace, relative_name)
from sernn_experiment.bag_reader import bag_files, bag_info, read_messages
from sernn_experiment.cli_errors import CommandParser, positive_float, run_command, split_debug
from sernn_experiment.recorder_node import import_message_type
from sernn_node_common.stop_request import StopRequest

__all__ = ['BagPlayer', 'main']

CLOCK_TOPIC = '/clock'


def _publisher_qos(offered_yaml, lockstep):
    """Publisher QoS from a channel's ``offered_qos_profiles`` string."""
    offers = yaml.safe_load(offered_yaml) if offered_yaml else []
    offers = offers or []
    reliable = lockstep or all(o.get('reliability') != 'best_effort' for o in offers)
    transient = bool(offers) and all(o.get('durability') == 'transient_local' for o in offers)
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL if lockstep else HistoryPolicy.KEEP_LAST,
        depth=1000,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if transient else DurabilityPolicy.VOLATILE)


class BagPlayer(Node):
    """A node that publishes a bag's messages.

    Parameters
    ----------
    path : str or os.PathLike
        Bag directory or ``.mcap`` file.
    rate : float, optional
        Playback speed factor for recorded timing (default 1.0).
    lockstep : bool, optional
        Ignore timing; publish as fast as DDS flow control lets the
        subscribers take the messages (default False).
    topics : iterable of str, optional
        Replay only these topics.
    clock : {'auto', 'log_time', 'none'}, optional
        See the module docstring.
    namespace : str, optional
        Replay only the loop recorded in this namespace.
    to_namespace : str, optional
        Publish the loop's topics under this namespace (the loop: ``namespace``,
        or the bag's only loop).
    ack_timeout : float, optional
        Seconds to wait at the end until every subscriber acknowledged
        every message.
    node_name : str, optional
    context : rclpy.context.Context, optional
    """

    def __init__(self, path, rate=1.0, lockstep=False, topics=None, clock='auto',
                 ack_timeout=10.0, node_name='sernn_replay', context=None, namespace=None,
                 to_namespace=None):
        super().__init__(node_name, context=context, start_parameter_services=False)
        if not rate > 0:
            raise ValueError(f'rate must be > 0, got {rate!r}')
        if clock not in ('auto', 'log_time', 'none'):
            raise ValueError(f"clock must be 'auto', 'log_time' or 'none', got {clock!r}")
        self.path = path
        self.rate = float(rate)
        self.lockstep = bool(lockstep)
        self.ack_timeout = Duration(seconds=ack_timeout)
        info = bag_info(path)
        wanted = set(info['topics']) if topics is None else set(topics)
        missing = wanted - set(info['topics'])
        if missing:
            raise ValueError(f'--topics {sorted(missing)}: not in the bag {path}; expected '
                             f"some of {', '.join(sorted(info['topics']))}")
        self.namespace = self.detected = None
        if namespace is not None or to_namespace is not None:
            self.namespace, self.detected = choose_namespace(info['topics'], namespace, path)
            wanted = {t for t in wanted if relative_name(t, self.namespace) is not None}
            if not wanted:
                raise ValueError(f'{path}: no topic of a loop to replay; expected a bag with '
                                 f"{loop_topic(self.namespace, 'puma/ground_truth')}")
        target = self.namespace if to_namespace is None else normalize_namespace(
            to_namespace, '--to-namespace')
        recorded_clock = CLOCK_TOPIC if self.namespace is None else loop_topic(
            self.namespace, 'clock')
        self._synthesize_clock = clock == 'log_time' or (
            clock == 'auto' and recorded_clock not in info['topics'])
        if self._synthesize_clock or clock == 'none':
            wanted.discard(recorded_clock)
        self.topics = sorted(wanted)
        #: ``{recorded topic: published topic}``
        self.published_as = {
            t: t if target is None else loop_topic(target, relative_name(t, self.namespace))
            for t in self.topics}
        self._topic_publishers = {}
        for topic in self.topics:
            entry = info['topics'][topic]
            self._topic_publishers[topic] = self.create_publisher(
                import_message_type(entry['type']), self.published_as[topic],
                _publisher_qos(entry['offered_qos_profiles'], self.lockstep))
        self._clock_publisher = None
        if self._synthesize_clock:
            from rosgraph_msgs.msg import Clock as ClockMessage
            self._clock_message = ClockMessage
            self._clock_publisher = self.create_publisher(
                ClockMessage, CLOCK_TOPIC if target is None else loop_topic(target, 'clock'),
                QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                           history=(HistoryPolicy.KEEP_ALL if self.lockstep
                                    else HistoryPolicy.KEEP_LAST)))
        self.published = {topic: 0 for topic in self.topics}
        #: Set (by a signal handler, or any thread) to stop the player between messages.
        self.stop = StopRequest()

    def _stopping(self):
        return self.stop.is_set() or not self.context.ok()

    def wait_for_subscribers(self, timeout, topics=None):
        """Wait until each of ``topics`` (default: all replayed) has a matched subscriber.

        Returns
        -------
        bool
            False if ``timeout`` seconds passed first.
        """
        topics = self.topics if topics is None else topics
        deadline = time.monotonic() + timeout
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        while any(self._topic_publishers[t].get_subscription_count() < 1 for t in topics):
            if time.monotonic() > deadline or self._stopping():
                return False
            steady.sleep_for(Duration(seconds=0.01))
        return True

    def _publish(self, publisher, data):
        publisher.publish(data)

    def wait_for_acknowledgements(self):
        """Wait until every subscriber acknowledged every message; False on timeout."""
        publishers = list(self._topic_publishers.values())
        if self._clock_publisher is not None:
            publishers.append(self._clock_publisher)
        complete = True
        for publisher in publishers:
            if not publisher.wait_for_all_acked(self.ack_timeout):
                self.get_logger().warn(
                    f'{publisher.topic_name}: not acknowledged by every subscriber within '
                    f'{self.ack_timeout.nanoseconds / 1e9:.1f} s')
                complete = False
        return complete

    def play(self):
        """Publish the bag once, then wait for acknowledgements; return ``{topic: count}``."""
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        start_wall = None
        start_log = None
        for message in read_messages(self.path, topics=self.topics, decode=False,
                                     log_time_order=True):
            if self._stopping():
                break
            if not self.lockstep:
                if start_wall is None:
                    start_wall, start_log = steady.now().nanoseconds, message.log_time
                target = start_wall + int((message.log_time - start_log) / self.rate)
                while not self._stopping() and steady.now().nanoseconds < target:
                    # in slices: a stop request is seen within 50 ms
                    steady.sleep_until(Time(
                        nanoseconds=min(target, steady.now().nanoseconds + 50_000_000),
                        clock_type=ClockType.STEADY_TIME))
                if self._stopping():
                    break
            if self._clock_publisher is not None:
                clock = self._clock_message()
                clock.clock.sec, clock.clock.nanosec = divmod(message.log_time, 1_000_000_000)
                self._publish(self._clock_publisher, clock)
            self._publish(self._topic_publishers[message.topic], message.data)
            self.published[message.topic] += 1
        if not self._stopping():
            self.wait_for_acknowledgements()
        return dict(self.published)


def _parse_args(argv, prog='sernn_replay'):
    parser = CommandParser(prog=prog, description='Publish a bag back onto its topics.')
    parser.add_argument('bag', help='bag directory or .mcap file')
    timing = parser.add_mutually_exclusive_group()
    timing.add_argument('--rate', type=positive_float, default=1.0,
                        help='speed factor for recorded timing (default %(default)s)')
    timing.add_argument('--lockstep', action='store_true',
                        help='ignore timing: as fast as DDS flow control lets the '
                             'subscribers take them')
    parser.add_argument('--topics', nargs='+', help='replay only these topics')
    parser.add_argument('--clock', choices=('auto', 'log_time', 'none'), default='auto')
    parser.add_argument('--namespace', metavar='NS',
                        help="replay only the loop recorded in this namespace (e.g. /arm1)")
    parser.add_argument('--to-namespace', metavar='NS',
                        help="publish the loop's topics under NS (the loop: --namespace or "
                        "the bag's only loop)")
    parser.add_argument('--wait-for-subscribers', type=float, default=0.0, metavar='SECONDS',
                        help='first wait up to SECONDS for a subscriber on every topic')
    parser.add_argument('--node-name', default='sernn_replay')
    return parser.parse_args(argv)


def play_command(argv):
    """``sernn_replay`` with ``argv`` (``argv[0]``: the program); bad input raises."""
    options = _parse_args(rclpy.utilities.remove_ros_args(argv)[1:],
                          prog=Path(argv[0]).name if argv else 'sernn_replay')
    bag_files(options.bag)            # no bag there: refused before rclpy starts
    stop = StopRequest().install()
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    status = 0
    try:
        node = BagPlayer(options.bag, rate=options.rate, lockstep=options.lockstep,
                         topics=options.topics, clock=options.clock,
                         node_name=options.node_name, namespace=options.namespace,
                         to_namespace=options.to_namespace)
        node.stop = stop
        if node.detected:
            print(f"sernn_replay: the loop of namespace {node.namespace} (the bag's only "
                  'loop)', flush=True)
        if options.wait_for_subscribers > 0 and not node.wait_for_subscribers(
                options.wait_for_subscribers):
            if not stop.is_set():
                node.get_logger().error(
                    f'no subscriber on some topics after {options.wait_for_subscribers} s')
                status = 1
        else:
            counts = node.play()
            print(f'sernn_replay: {"stopped after" if stop.is_set() else "published"} '
                  f'{counts}', flush=True)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status


def main(args=None):
    """Entry point of ``sernn_replay`` (see the module docstring); bad input: exit 2."""
    argv, debug = split_debug(sys.argv if args is None else args)
    return run_command('sernn_replay', play_command, argv, debug=debug)


if __name__ == '__main__':
    sys.exit(main())
