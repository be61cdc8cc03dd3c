"""Replay: a bag published back by ``sernn_replay`` reaches a subscriber unchanged and in order."""

from pathlib import Path
import sys

import pytest

PACKAGE_DIR = Path(__file__).resolve().parents[1] / 'ros_ws' / 'src' / 'sernn_experiment'
sys.path.insert(0, str(PACKAGE_DIR))

from sernn_experiment.bag_reader import read_messages  # noqa: E402
from sernn_experiment.bag_writer import write_to  # noqa: E402

T0 = 1_765_000_000_000_000_000  # ns, the bag's first log time


def make_bag(path, count=200, period_ns=1_000_000):
    """Bag of three topics, ``count`` messages each (diagnostics every 10th).

    Log times are ``period_ns`` apart.
    """
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray

    rows = []
    for k in range(count):
        log = T0 + k * period_ns
        # velocity only: serialize_message leaves > 3 bytes after the last field
        js = JointState(name=['a', 'b'], velocity=[float(k), -float(k)])
        rows.append(('/joint_states', 'sensor_msgs/msg/JointState', serialize_message(js),
                     log, log - 1000))
        rows.append(('/effort_controller/commands', 'std_msgs/msg/Float64MultiArray',
                     serialize_message(Float64MultiArray(data=[float(k)] * 6)), log + 10, log))
        if k % 10 == 0:
            status = DiagnosticStatus(name='sim', message=f'step {k}')
            rows.append(('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray',
                         serialize_message(DiagnosticArray(status=[status])), log + 20, log))
    write_to(path, rows)
    return rows


def message_types():
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray
    return {'/joint_states': JointState, '/effort_controller/commands': Float64MultiArray,
            '/diagnostics': DiagnosticArray}


def expected_payloads(bag):
    out = {}
    for message in read_messages(bag, decode=False, log_time_order=True):
        out.setdefault(message.topic, []).append(message.data)
    return out


def test_lockstep_replay_gives_the_same_payloads_in_order_and_the_clock(
        launch, test_node, tmp_path):
    from rosgraph_msgs.msg import Clock

    bag = tmp_path / 'replay_bag'
    rows = make_bag(bag)
    expected = expected_payloads(bag)
    collectors = {t: test_node.collect(t, typ, depth=10_000, raw=True)
                  for t, typ in message_types().items()}
    clock = test_node.collect('/clock', Clock, depth=10_000)
    player = launch('sernn_experiment', 'sernn_replay',
                    args=[bag, '--lockstep', '--wait-for-subscribers', '20'])
    for topic, payloads in expected.items():
        collectors[topic].wait_for_count(len(payloads), timeout=30, what=f'{topic} messages')
    clock.wait_for_count(len(rows), timeout=30, what='clock messages')
    assert player.wait(timeout=20) == 0
    for topic, payloads in expected.items():
        assert collectors[topic].messages == payloads, f'{topic}: payloads differ'
    stamps = [m.clock.sec * 1_000_000_000 + m.clock.nanosec for m in clock.messages]
    assert stamps == sorted(r[3] for r in rows)
    print(f'\nreplay (lockstep): {({t: len(p) for t, p in expected.items()})} payloads '
          f'identical and in order; {len(stamps)} /clock messages = the log times')


def test_timed_replay_delivers_every_payload_in_order(launch, test_node, tmp_path):
    bag = tmp_path / 'timed_bag'
    make_bag(bag, count=100, period_ns=10_000_000)  # 0.99 s of log time
    expected = expected_payloads(bag)
    collectors = {t: test_node.collect(t, typ, depth=1000, raw=True)
                  for t, typ in message_types().items()}
    player = launch('sernn_experiment', 'sernn_replay',
                    args=[bag, '--rate', '2.0', '--clock', 'none',
                          '--wait-for-subscribers', '20'])
    collectors['/joint_states'].wait_for_count(100, timeout=30, what='100 joint states')
    assert player.wait(timeout=20) == 0
    assert collectors['/joint_states'].messages == expected['/joint_states']


def test_timed_replay_publishes_each_message_at_its_log_time_over_rate(
        ros_domain, tmp_path, monkeypatch):
    """The pacing, on a stand-in steady clock: message i goes out at start + (t_i - t_0) / rate.

    The stand-in clock advances only when the player sleeps, so the test reads
    the player's schedule itself (no wall-clock measurement); each message is
    preceded by a /clock message carrying its log time (``--clock log_time``).
    """
    import rclpy
    from rclpy.clock import ClockType
    from rclpy.time import Time

    from sernn_experiment import replay

    start = 5_000_000_000
    now = [start]

    class SteadyClock:
        def __init__(self, clock_type=None):
            assert clock_type == ClockType.STEADY_TIME

        def now(self):
            return Time(nanoseconds=now[0], clock_type=ClockType.STEADY_TIME)

        def sleep_until(self, until):
            now[0] = max(now[0], until.nanoseconds)

    bag = tmp_path / 'paced_bag'
    rows = sorted(make_bag(bag, count=30, period_ns=10_000_000), key=lambda r: r[3])
    monkeypatch.setattr(replay, 'Clock', SteadyClock)
    context = rclpy.context.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    player = None
    sent = []
    try:
        player = replay.BagPlayer(bag, rate=2.0, clock='log_time', ack_timeout=1.0,
                                  context=context)
        player._publish = lambda publisher, data: sent.append(
            (publisher.topic_name, now[0], data))
        counts = player.play()
    finally:
        if player is not None:
            player.destroy_node()
        rclpy.try_shutdown(context=context)
    assert counts == {'/diagnostics': 3, '/effort_controller/commands': 30, '/joint_states': 30}
    expected = []
    for topic, _, payload, log_time, _ in rows:
        at = start + (log_time - T0) // 2                # rate 2.0: half the recorded spacing
        expected += [('/clock', at, divmod(log_time, 1_000_000_000)), (topic, at, payload)]
    got = [(topic, at, (data.clock.sec, data.clock.nanosec) if topic == '/clock' else data)
           for topic, at, data in sent]
    assert got == expected


def test_player_rejects_bad_options(tmp_path):
    from sernn_experiment.cli_errors import InputError
    from sernn_experiment.replay import _parse_args
    with pytest.raises(InputError, match='--lockstep: not allowed with argument --rate'):
        _parse_args(['bag', '--rate', '2', '--lockstep'])
    with pytest.raises(InputError, match="--rate: '0' is not allowed"):
        _parse_args(['bag', '--rate', '0'])


def test_replay_into_the_recorder_reproduces_the_bag(launch, tmp_path):
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock

    source = tmp_path / 'source_bag'
    rows = []
    for k in range(300):
        log = T0 + k * 1_000_000
        clock = Clock()
        clock.clock.sec, clock.clock.nanosec = divmod(k * 1_000_000, 1_000_000_000)
        rows.append(('/clock', 'rosgraph_msgs/msg/Clock', serialize_message(clock), log, log))
    bag_rows = make_bag(tmp_path / 'tmp_bag', count=300)
    rows = sorted(rows + bag_rows, key=lambda r: r[3])
    write_to(source, rows)
    topics = sorted({r[0] for r in rows})
    copy = tmp_path / 'copy_bag'
    recorder = launch('sernn_experiment', 'sernn_recorder', args=['-o', copy, *topics])
    player = launch('sernn_experiment', 'sernn_replay',
                    args=[source, '--lockstep', '--wait-for-subscribers', '30'])
    assert player.wait(timeout=60) == 0
    recorder.stop()
    assert recorder.returncode == 0
    expected, got = expected_payloads(source), expected_payloads(copy)
    print(f'\nrecord -> replay -> record: {({t: len(v) for t, v in got.items()})}')
    assert got == expected  # a recorded /clock is replayed as it is, not synthesised
