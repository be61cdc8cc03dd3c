"""The recorder as a process: nothing lost at 1 kHz, clean SIGINT, readable after SIGKILL.

Publishers live in the harness's test node; ``sernn_recorder`` runs from the
colcon install in the test's ROS domain (LOCALHOST discovery).  The
publishing loop is paced at the target rate with the monotonic clock (pacing,
not synchronisation); every wait is on a predicate with a timeout.
"""

import json
from pathlib import Path
import signal
import subprocess
import sys
import threading
import time

import pytest

PACKAGE_DIR = Path(__file__).resolve().parents[1] / 'ros_ws' / 'src' / 'sernn_experiment'
sys.path.insert(0, str(PACKAGE_DIR))

from ros_harness import executable, wait_for  # noqa: E402
from sernn_experiment.bag_reader import bag_info, read_messages  # noqa: E402
from sernn_experiment.message_definitions import type_description_hash  # noqa: E402

RATE_HZ = 1000.0
DURATION_S = 5.0


def make_topics():
    """{topic: (type, type name, make(k) -> message carrying k)}."""
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray

    names = [f'joint_{i}' for i in range(1, 7)]

    def joint_state(k, effort=True):
        msg = JointState(name=names, velocity=[float(k)] * 6,
                         effort=[0.5] * 6 if effort else [])
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k, 1000)
        msg.header.stamp.nanosec *= 1_000_000
        return msg

    def clock(k):
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = divmod(k * 1_000_000, 1_000_000_000)
        return msg

    return {
        '/joint_states': (JointState, 'sensor_msgs/msg/JointState', joint_state),
        '/sernn/prediction': (JointState, 'sensor_msgs/msg/JointState',
                              lambda k: joint_state(k, effort=False)),
        '/effort_controller/commands': (Float64MultiArray, 'std_msgs/msg/Float64MultiArray',
                                        lambda k: Float64MultiArray(data=[float(k)] * 6)),
        '/clock': (Clock, 'rosgraph_msgs/msg/Clock', clock),
    }


def index_of(topic, message):
    """The k a message of :func:`make_topics` carries."""
    if topic == '/effort_controller/commands':
        return int(message.data[0])
    if topic == '/clock':
        return (message.clock.sec * 1_000_000_000 + message.clock.nanosec) // 1_000_000
    return int(message.velocity[0])


def keep_all_publishers(test_node, topics):
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE)
    return {t: test_node.node.create_publisher(spec[0], t, qos) for t, spec in topics.items()}


def publish_at_rate(publishers, topics, count, rate, stop=None):
    """Publish message k = 0..count-1 on every topic at ``rate`` Hz; return how many."""
    start = time.monotonic()
    for k in range(count):
        if stop is not None and stop.is_set():
            return k
        for topic, publisher in publishers.items():
            publisher.publish(topics[topic][2](k))
        delay = start + (k + 1) / rate - time.monotonic()
        if delay > 0:
            time.sleep(delay)  # pacing the publishing rate
    return count


def wait_matched(publishers, timeout=20.0):
    wait_for(lambda: all(p.get_subscription_count() >= 1 for p in publishers.values()),
             timeout, what='the recorder subscribed to every topic')


def stopped_counts(process):
    for line in process.output().splitlines():
        if line.startswith('sernn_recorder: stopped '):
            return json.loads(line[len('sernn_recorder: stopped '):])
    return None


def test_records_every_message_at_1khz_and_sigint_completes_the_file(
        launch, test_node, tmp_path):
    from rclpy.duration import Duration
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import get_types_from_msg, get_typestore, Stores
    from test_bag_writer import rosbags_decode

    topics = make_topics()
    publishers = keep_all_publishers(test_node, topics)
    bag = tmp_path / 'count_bag'
    recorder = launch('sernn_experiment', 'sernn_recorder', args=['-o', bag, *topics])
    wait_matched(publishers)

    count = int(RATE_HZ * DURATION_S)
    start = time.monotonic()
    published = publish_at_rate(publishers, topics, count, RATE_HZ)
    elapsed = time.monotonic() - start
    for publisher in publishers.values():
        assert publisher.wait_for_all_acked(Duration(seconds=20.0))
    recorder.process.send_signal(signal.SIGINT)
    assert recorder.wait(timeout=30) == 0

    counts = stopped_counts(recorder)
    metadata = bag_info(bag)
    per_topic = {t: [] for t in topics}
    log_before_publish = 0
    for message in read_messages(bag):
        per_topic[message.topic].append(index_of(message.topic, message.message))
        log_before_publish += message.log_time < message.publish_time
    # second reader: rosbags, with a type store built from the bag's schemas
    typestore = get_typestore(Stores.EMPTY)
    rosbags_indices = {t: [] for t in topics}
    padded = {}
    with Reader(bag) as reader:
        rosbags_counts = {t: info.msgcount for t, info in reader.topics.items()}
        for connection in reader.connections:
            typestore.register(get_types_from_msg(connection.msgdef.data, connection.msgtype))
        for connection, _, raw in reader.messages():
            decoded, after = rosbags_decode(typestore, raw, connection.msgtype)
            rosbags_indices[connection.topic].append(index_of(connection.topic, decoded))
            if after > 3:
                padded[connection.topic] = padded.get(connection.topic, 0) + 1
    yaml_counts = {t['topic_metadata']['name']: t['message_count']
                   for t in metadata['metadata_yaml']['topics_with_message_count']}

    print(f'\ncount check: {len(topics)} topics x {published} messages published in '
          f'{elapsed:.2f} s ({published / elapsed:.0f} Hz per topic, '
          f'{len(topics) * published / elapsed:.0f} msg/s in all)')
    print(f'  recorder says {counts}')
    print(f'  metadata.yaml {yaml_counts}; rosbags {rosbags_counts}; '
          f'chunks {metadata["chunk_count"]}')
    print(f'  rosbags: payloads with > 3 bytes after the last field (as received): {padded}')

    expected = {t: published for t in topics}
    assert counts == expected
    assert yaml_counts == expected
    assert rosbags_counts == expected
    for topic, indices in per_topic.items():
        assert indices == list(range(published)), f'{topic}: lost, duplicated or reordered'
    assert rosbags_indices == per_topic
    assert log_before_publish == 0, 'log (receive) time before publish (send) time'
    # SIGINT: complete file, summary, metadata.yaml
    assert metadata['has_summary'] and not metadata['truncated']
    assert metadata['metadata_yaml']['message_count'] == len(topics) * published
    for topic, (_, type_name, _) in topics.items():
        entry = metadata['topics'][topic]
        assert entry['type'] == type_name and entry['schema_encoding'] == 'ros2msg'
        # the hash rclpy reports for the publishers = the one rosidl installed
        assert entry['topic_type_hash'] == type_description_hash(type_name)
        assert 'reliability: reliable' in entry['offered_qos_profiles']


def test_sigkill_leaves_a_file_readable_up_to_its_last_complete_chunk(
        launch, test_node, tmp_path):
    from rosbags.rosbag2 import Reader

    topics = dict(list(make_topics().items())[:2])
    publishers = keep_all_publishers(test_node, topics)
    bag = tmp_path / 'killed_bag'
    recorder = launch('sernn_experiment', 'sernn_recorder',
                      args=['-o', bag, '--flush-period', '0.2', '--chunk-size', '100000000',
                            *topics])
    wait_matched(publishers)
    stop = threading.Event()
    result = {}
    thread = threading.Thread(target=lambda: result.setdefault(
        'published', publish_at_rate(publishers, topics, 100_000, RATE_HZ, stop)))
    thread.start()
    try:
        mcap_file = bag / 'killed_bag_0.mcap'
        wait_for(lambda: mcap_file.is_file() and bag_info(mcap_file)['chunk_count'] >= 8,
                 timeout=30.0, interval=0.05, what='eight chunks written')
        recorder.process.send_signal(signal.SIGKILL)
        recorder.wait(timeout=10)
    finally:
        stop.set()
        thread.join(timeout=10)

    assert not (bag / 'metadata.yaml').exists()
    info = bag_info(bag)
    assert not info['has_summary']
    per_topic = {t: [] for t in topics}
    for message in read_messages(bag):
        per_topic[message.topic].append(index_of(message.topic, message.message))
    try:
        with Reader(bag / 'killed_bag_0.mcap') as reader:
            rosbags_result = f'{reader.message_count} messages'
    except Exception as error:  # noqa: BLE001 -- only reported
        rosbags_result = f'{type(error).__name__}: {error}'
    print(f'\nkill test: published {result["published"]} per topic; SIGKILL after '
          f'{info["chunk_count"]} complete chunks; readable '
          f'{ {t: len(v) for t, v in per_topic.items()} } (truncated={info["truncated"]}); '
          f'rosbags on the killed file: {rosbags_result}')
    for topic, indices in per_topic.items():
        assert len(indices) > 0
        assert indices == list(range(len(indices))), f'{topic}: not a prefix'

    # recover: a complete copy that rosbags reads too
    recovered = tmp_path / 'recovered_bag'
    cli = subprocess.run(
        [str(executable('sernn_experiment', 'sernn-experiment')), 'recover', str(bag),
         str(recovered)], capture_output=True, text=True, timeout=60)
    assert cli.returncode == 0, cli.stderr
    readable = sum(len(v) for v in per_topic.values())
    with Reader(recovered) as reader:
        assert reader.message_count == readable
    assert bag_info(recovered)['has_summary']
    assert [m.data for m in read_messages(recovered)] == [m.data for m in read_messages(bag)]


def test_recorder_thread_in_process(test_node, ros_domain, tmp_path):
    import rclpy
    from sernn_experiment.recorder_node import RecorderThread

    from std_msgs.msg import Float64MultiArray
    publisher = test_node.publisher('/effort_controller/commands', Float64MultiArray, depth=500)
    context = rclpy.context.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    try:
        recorder = RecorderThread(tmp_path / 'inproc', ['/effort_controller/commands'],
                                  types={'/effort_controller/commands':
                                         'std_msgs/msg/Float64MultiArray'},
                                  context=context).start()
        recorder.wait_until_subscribed(10.0)
        wait_for(lambda: publisher.get_subscription_count() >= 1, 20.0, what='match')
        for k in range(200):
            publisher.publish(Float64MultiArray(data=[float(k)]))
        wait_for(lambda: recorder.received['/effort_controller/commands'] == 200, 20.0,
                 what='200 messages recorded')
        metadata = recorder.stop()
    finally:
        rclpy.try_shutdown(context=context)
    assert metadata['message_count'] == 200
    assert [int(m.message.data[0]) for m in read_messages(tmp_path / 'inproc')] == list(range(200))


@pytest.mark.parametrize('argv, culprit', [
    (['-o'], '-o/--output: expected one argument'), (['/x'], 'required: -o/--output'),
    (['-o', 'bag', '--type', 'nonsense', '/x'], "--type 'nonsense'")],
    ids=['no_topic', 'no_output', 'bad_type'])
def test_recorder_cli_rejects_bad_arguments(argv, culprit):
    """A one-line InputError naming the argument (the CLI prints it, exit 2)."""
    from sernn_experiment.cli_errors import InputError
    from sernn_experiment.recorder_node import _parse_args
    with pytest.raises(InputError, match=culprit):
        _parse_args(argv)


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_given_type_records_a_late_publisher_and_a_signal_completes_the_bag(
        launch, test_node, tmp_path, signum):
    import yaml
    from rclpy.duration import Duration
    from std_msgs.msg import Float64MultiArray

    bag = tmp_path / 'late_bag'
    recorder = launch('sernn_experiment', 'sernn_recorder',
                      args=['-o', bag, '--type', '/late=std_msgs/msg/Float64MultiArray',
                            '/late', '/never_published'])
    test_node.wait_for_subscribers('/late', timeout=20.0)
    publishers = keep_all_publishers(
        test_node, {'/late': (Float64MultiArray, None, None)})
    wait_matched(publishers)
    for k in range(100):
        publishers['/late'].publish(Float64MultiArray(data=[float(k)]))
    assert publishers['/late'].wait_for_all_acked(Duration(seconds=20.0))
    recorder.process.send_signal(signum)
    assert recorder.wait(timeout=30) == 0
    assert stopped_counts(recorder) == {'/late': 100}
    info = bag_info(bag)
    assert info['has_summary'] and info['metadata_yaml']['message_count'] == 100
    # QoS and hash taken from the graph once the publisher existed
    assert info['topics']['/late']['topic_type_hash'] == type_description_hash(
        'std_msgs/msg/Float64MultiArray')
    assert 'reliability: reliable' in info['topics']['/late']['offered_qos_profiles']
    cli = subprocess.run([str(executable('sernn_experiment', 'sernn-experiment')), 'info',
                          str(bag)], capture_output=True, text=True, timeout=60)
    assert cli.returncode == 0, cli.stderr
    printed = yaml.safe_load(cli.stdout)
    assert printed['topics']['/late']['count'] == 100
    assert printed['topics']['/late']['type'] == 'std_msgs/msg/Float64MultiArray'


def test_recorder_command_for_a_runner_round_trips(tmp_path):
    from sernn_experiment.recorder_node import _parse_args, recorder_command
    command = recorder_command(tmp_path / 'bag', ['/joint_states', '/clock'],
                               types={'/clock': 'rosgraph_msgs/msg/Clock'}, flush_period=0.5)
    assert Path(command[0]) == executable('sernn_experiment', 'sernn_recorder')
    args = _parse_args(command[1:])
    assert args.output == str(tmp_path / 'bag')
    assert args.topics == ['/joint_states', '/clock']
    assert args.types == {'/clock': 'rosgraph_msgs/msg/Clock'}
    assert args.flush_period == 0.5
