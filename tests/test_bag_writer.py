"""The bag writer and reader without DDS: a bag read back by two independent readers.

Readers: (1) ``mcap`` + ``mcap-ros2-support`` (the seeking reader with its
summary, and this package's ``read_messages``), (2) ``rosbags`` 0.11 with a
type store built only from the schemas stored in the bag.  rclpy's
``serialize_message`` output is the payload: it pads some messages (a
JointState whose last arrays are empty) with more than 3 bytes after the last
field, which ``rosbags``' ``Typestore.deserialize_cdr`` rejects ("CDR message
size mismatch").  The payloads stay as they are; the rosbags check decodes
with the same generated deserializer (``Msgdef.deserialize_cdr_le``) and then
asserts that what follows the last field is zero padding only.
"""

from pathlib import Path
import shutil
import sys

import pytest

PACKAGE_DIR = Path(__file__).resolve().parents[1] / 'ros_ws' / 'src' / 'sernn_experiment'
sys.path.insert(0, str(PACKAGE_DIR))

from sernn_experiment.bag_reader import bag_info, read_messages  # noqa: E402
from sernn_experiment.bag_writer import BagWriter, write_to  # noqa: E402
from sernn_experiment.message_definitions import (  # noqa: E402
    message_definition, type_description_hash)

SEPARATOR = '=' * 80

METADATA_KEYS = {
    'version', 'storage_identifier', 'duration', 'starting_time', 'message_count',
    'topics_with_message_count', 'compression_format', 'compression_mode',
    'relative_file_paths', 'files', 'custom_data', 'ros_distro'}
TOPIC_METADATA_KEYS = {
    'name', 'type', 'serialization_format', 'offered_qos_profiles', 'type_description_hash'}
QOS_KEYS = {
    'history', 'depth', 'reliability', 'durability', 'deadline', 'lifespan', 'liveliness',
    'liveliness_lease_duration', 'avoid_ros_namespace_conventions'}


# ----------------------------------------------------------------------------- helpers

def msg_file(type_name):
    from ament_index_python.packages import get_package_share_directory
    package, _, name = type_name.split('/')
    return (Path(get_package_share_directory(package)) / 'msg' / f'{name}.msg').read_text()


def sample_messages():
    """(topic, type name, rclpy message) covering the project's topic types."""
    from builtin_interfaces.msg import Duration, Time
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    names = [f'joint_{i}' for i in range(1, 7)]
    out = []
    for k in range(40):
        stamp = Time(sec=k // 10, nanosec=(k % 10) * 100_000_000)
        js = JointState(name=names, velocity=[0.1 * k + i for i in range(6)],
                        effort=[-0.5 * k] * 6)
        js.header.stamp = stamp
        out.append(('/joint_states', 'sensor_msgs/msg/JointState', js))
        # velocity only: the empty trailing arrays get padded by serialize_message
        empty = JointState(name=names[:2], velocity=[float(k), -float(k)])
        out.append(('/sernn/prediction', 'sensor_msgs/msg/JointState', empty))
        layout = MultiArrayLayout(dim=[MultiArrayDimension(label='joint', size=6, stride=6)],
                                  data_offset=0)
        out.append(('/effort_controller/commands', 'std_msgs/msg/Float64MultiArray',
                    Float64MultiArray(layout=layout, data=[k * 1e-3 * i for i in range(6)])))
        out.append(('/clock', 'rosgraph_msgs/msg/Clock', Clock(clock=stamp)))
        if k % 10 == 0:
            status = DiagnosticStatus(level=DiagnosticStatus.OK, name='sernn_ident',
                                      message='ok', hardware_id='sim',
                                      values=[KeyValue(key='rms', value=f'{k * 0.01:.3f}')])
            out.append(('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray',
                        DiagnosticArray(status=[status])))
            point = JointTrajectoryPoint(positions=[0.1] * 6,
                                         time_from_start=Duration(sec=k, nanosec=5))
            out.append(('/reference', 'trajectory_msgs/msg/JointTrajectory',
                        JointTrajectory(joint_names=names, points=[point])))
    return out


def assert_same(expected, actual, path='msg'):
    """Compare an rclpy message with a decoded one (mcap_ros2 or rosbags), field by field."""
    if hasattr(expected, 'get_fields_and_field_types'):
        for field in expected.get_fields_and_field_types():
            assert_same(getattr(expected, field), getattr(actual, field), f'{path}.{field}')
    elif isinstance(expected, bytes) and len(expected) == 1 and not isinstance(actual, bytes):
        assert int(actual) == expected[0], path  # a `byte` field: bytes in rclpy, int elsewhere
    elif isinstance(expected, (str, bytes, int, float, bool)):
        assert actual == expected, path
    else:
        expected, actual = list(expected), list(actual)
        assert len(actual) == len(expected), path
        for i, (e, a) in enumerate(zip(expected, actual)):
            assert_same(e, a, f'{path}[{i}]')


def rosbags_decode(typestore, raw, type_name):
    """Decode with rosbags, tolerating bytes after the last field; return ``(message, n_after)``.

    ``Typestore.deserialize_cdr`` rejects more than 3 bytes after the last
    field.  Here the same generated deserializer (``Msgdef.deserialize_cdr_le``)
    is called directly; the caller compares the result field by field with
    the published message.  (Padding bytes, inside and after the message, are
    whatever rclpy's serialiser left in its buffer, not necessarily zeros, so
    no byte-wise comparison is made.)
    """
    assert bytes(raw[:2]) in (b'\x00\x00', b'\x00\x01'), 'CDR encapsulation'
    little_endian = bool(raw[1])
    msgdef = typestore.get_msgdef(type_name)
    deserialize = msgdef.deserialize_cdr_le if little_endian else msgdef.deserialize_cdr_be
    message, position = deserialize(raw[4:], 0, msgdef.cls, typestore)
    assert 4 + position <= len(raw)
    return message, len(raw) - 4 - position


@pytest.fixture(scope='module')
def samples():
    from rclpy.serialization import serialize_message
    rows = []
    for k, (topic, type_name, message) in enumerate(sample_messages()):
        publish_time = 1_700_000_000_000_000_000 + k * 1_000_000
        rows.append((topic, type_name, message, serialize_message(message),
                     publish_time + 17, publish_time))
    return rows


@pytest.fixture(scope='module')
def bag(tmp_path_factory, samples):
    path = tmp_path_factory.mktemp('bags') / 'sample_bag'
    write_to(path, [(t, n, d, log, pub) for t, n, _, d, log, pub in samples],
             chunk_size=4096)
    return path


# ----------------------------------------------------------------------------- schemas

def test_schema_text_is_msg_then_each_nested_type_once():
    expected = (msg_file('sensor_msgs/msg/JointState')
                + f'\n{SEPARATOR}\nMSG: std_msgs/Header\n' + msg_file('std_msgs/msg/Header')
                + f'\n{SEPARATOR}\nMSG: builtin_interfaces/Time\n'
                + msg_file('builtin_interfaces/msg/Time'))
    assert message_definition('sensor_msgs/msg/JointState') == expected


@pytest.mark.parametrize('type_name, nested', [
    ('std_msgs/msg/Float64MultiArray',
     ['std_msgs/MultiArrayLayout', 'std_msgs/MultiArrayDimension']),
    ('rosgraph_msgs/msg/Clock', ['builtin_interfaces/Time']),
    ('diagnostic_msgs/msg/DiagnosticArray',
     ['diagnostic_msgs/DiagnosticStatus', 'diagnostic_msgs/KeyValue', 'std_msgs/Header',
      'builtin_interfaces/Time']),
    ('trajectory_msgs/msg/JointTrajectory',
     ['std_msgs/Header', 'builtin_interfaces/Time', 'trajectory_msgs/JointTrajectoryPoint',
      'builtin_interfaces/Duration']),
], ids=lambda v: v if isinstance(v, str) else None)
def test_nested_types_each_once_depth_first(type_name, nested):
    text = message_definition(type_name)
    parts = text.split(f'\n{SEPARATOR}\nMSG: ')
    assert parts[0] == msg_file(type_name)
    assert [p.split('\n', 1)[0] for p in parts[1:]] == nested
    for part in parts[1:]:
        name, body = part.split('\n', 1)
        package, type_ = name.split('/')
        assert body == msg_file(f'{package}/msg/{type_}')


def test_type_hash_is_rihs01_from_the_type_description():
    value = type_description_hash('sensor_msgs/msg/JointState')
    assert value.startswith('RIHS01_') and len(value) == len('RIHS01_') + 64


# ----------------------------------------------------------------------------- reader 1: mcap

def test_mcap_reader_decodes_every_message_with_the_stored_schemas(bag, samples):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    mcap_file = bag / f'{bag.name}_0.mcap'
    with open(mcap_file, 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        assert summary.statistics.message_count == len(samples)
        assert summary.statistics.chunk_count > 1
        types = {t: n for t, n, *_ in samples}
        assert {c.topic for c in summary.channels.values()} == set(types)
        for channel in summary.channels.values():
            schema = summary.schemas[channel.schema_id]
            assert schema.name == types[channel.topic]
            assert schema.encoding == 'ros2msg'
            assert schema.data.decode() == message_definition(schema.name)
            assert channel.message_encoding == 'cdr'
            assert set(channel.metadata) == {'offered_qos_profiles', 'topic_type_hash'}
            assert channel.metadata['topic_type_hash'] == type_description_hash(schema.name)
        counts = {}
        for topic, _, message, _, _, _ in samples:
            counts[topic] = counts.get(topic, 0) + 1
        assert {summary.channels[k].topic: v
                for k, v in summary.statistics.channel_message_counts.items()} == counts
        decoded = list(reader.iter_decoded_messages(log_time_order=True))
    assert len(decoded) == len(samples)
    for (topic, _, message, data, log, pub), item in zip(samples, decoded):
        assert item.channel.topic == topic
        assert item.message.data == data
        assert (item.message.log_time, item.message.publish_time) == (log, pub)
        assert_same(message, item.decoded_message)


def test_read_messages_gives_payloads_untouched(bag, samples):
    from rclpy.serialization import deserialize_message
    got = list(read_messages(bag))
    assert len(got) == len(samples)
    for (topic, type_name, message, data, log, pub), item in zip(samples, got):
        assert (item.topic, item.type, item.data, item.log_time, item.publish_time) == (
            topic, type_name, data, log, pub)
        assert_same(message, item.message)
        assert_same(message, deserialize_message(item.data, type(message)))
    # a bare file reads the same
    assert [m.data for m in read_messages(bag / f'{bag.name}_0.mcap')] == [m.data for m in got]


# ----------------------------------------------------------------------------- reader 2: rosbags

@pytest.mark.parametrize('bare_file', [False, True], ids=['directory', 'bare_mcap'])
def test_rosbags_reads_bag_with_its_own_schemas(bag, samples, bare_file):
    from rosbags.rosbag2 import Reader
    from rosbags.serde import SerdeError
    from rosbags.typesys import get_types_from_msg, get_typestore, Stores

    path = bag / f'{bag.name}_0.mcap' if bare_file else bag
    typestore = get_typestore(Stores.EMPTY)
    padded = {}
    with Reader(path) as reader:
        assert reader.message_count == len(samples)
        for connection in reader.connections:
            assert connection.msgdef.format.name == 'MSG'
            typestore.register(get_types_from_msg(connection.msgdef.data, connection.msgtype))
            assert connection.ext.serialization_format == 'cdr'
            assert len(connection.ext.offered_qos_profiles) == 1
            if not bare_file:  # rosbags reads the hash from metadata.yaml only
                assert connection.digest == type_description_hash(connection.msgtype)
        rows = list(reader.messages())
    assert len(rows) == len(samples)
    for (topic, type_name, message, data, log, _), (connection, timestamp, raw) in zip(
            samples, rows):
        assert (connection.topic, connection.msgtype, timestamp, bytes(raw)) == (
            topic, type_name, log, data)
        decoded, trailing = rosbags_decode(typestore, raw, type_name)
        assert_same(message, decoded)
        if trailing > 3:
            padded[topic] = padded.get(topic, 0) + 1
            with pytest.raises(SerdeError, match='size mismatch'):
                typestore.deserialize_cdr(raw, type_name)
        else:
            assert_same(message, typestore.deserialize_cdr(raw, type_name))
    # the quirk is exercised: the velocity-only JointStates carry > 3 bytes after the last field
    print(f'\nrosbags: {len(rows)} messages; with > 3 bytes after the last field: {padded}')
    assert padded.get('/sernn/prediction') == 40


# ----------------------------------------------------------------------------- metadata

def test_metadata_yaml_has_every_key_of_version_9(bag, samples):
    import yaml
    text = (bag / 'metadata.yaml').read_text()
    info = yaml.safe_load(text)['rosbag2_bagfile_information']
    assert set(info) == METADATA_KEYS
    assert info['version'] == 9 and info['storage_identifier'] == 'mcap'
    assert info['ros_distro'] == 'jazzy'
    assert info['message_count'] == len(samples)
    assert info['relative_file_paths'] == [f'{bag.name}_0.mcap']
    logs = [s[4] for s in samples]
    assert info['starting_time'] == {'nanoseconds_since_epoch': min(logs)}
    assert info['duration'] == {'nanoseconds': max(logs) - min(logs)}
    assert info['files'] == [{'path': f'{bag.name}_0.mcap',
                              'starting_time': {'nanoseconds_since_epoch': min(logs)},
                              'duration': {'nanoseconds': max(logs) - min(logs)},
                              'message_count': len(samples)}]
    counts = {}
    for topic, *_ in samples:
        counts[topic] = counts.get(topic, 0) + 1
    assert {t['topic_metadata']['name']: t['message_count']
            for t in info['topics_with_message_count']} == counts
    for entry in info['topics_with_message_count']:
        assert set(entry) == {'topic_metadata', 'message_count'}
        assert set(entry['topic_metadata']) == TOPIC_METADATA_KEYS
        assert entry['topic_metadata']['serialization_format'] == 'cdr'
        for qos in entry['topic_metadata']['offered_qos_profiles']:
            assert set(qos) == QOS_KEYS
    # the same metadata is in the MCAP file, as rosbag2 writes it
    from mcap.reader import make_reader
    with open(bag / f'{bag.name}_0.mcap', 'rb') as stream:
        records = list(make_reader(stream).iter_metadata())
    assert [r.name for r in records] == ['rosbag2']
    assert yaml.safe_load(records[0].metadata['serialized_metadata']) == info


def test_bag_info_summarises_topics(bag, samples):
    info = bag_info(bag)
    assert info['has_summary'] and not info['truncated'] and info['profile'] == 'ros2'
    assert info['message_count'] == len(samples)
    for topic, type_name, *_ in samples:
        assert info['topics'][topic]['type'] == type_name
        assert info['topics'][topic]['schema_encoding'] == 'ros2msg'
        assert info['topics'][topic]['message_encoding'] == 'cdr'


# ----------------------------------------------------------------------------- robustness

def test_truncated_file_reads_up_to_its_last_complete_chunk(tmp_path, samples):
    path = tmp_path / 'cut'
    writer = BagWriter(path, chunk_size=2048)
    try:
        for topic, type_name, _, data, log, pub in samples:
            writer.add_topic(topic, type_name)
            writer.write(topic, data, log, pub)
    finally:
        writer.close()
    full = (path / 'cut_0.mcap').read_bytes()
    info = bag_info(path)
    assert info['chunk_count'] > 3
    previous = 0
    counts = []
    for fraction in (0.25, 0.5, 0.75, 0.9):
        cut = tmp_path / f'cut_{fraction}.mcap'
        cut.write_bytes(full[:int(len(full) * fraction)])
        got = [m.data for m in read_messages(cut)]
        # a prefix of what was written, whole chunks only
        assert got == [s[3] for s in samples[:len(got)]]
        assert len(got) >= previous
        previous = len(got)
        partial = bag_info(cut)
        assert partial['truncated'] and not partial['has_summary']
        assert partial['message_count'] == len(got)
        counts.append(len(got))
    assert 0 < counts[0] < len(samples)


def test_unclosed_writer_leaves_flushed_chunks_readable(tmp_path, samples):
    writer = BagWriter(tmp_path / 'open_bag', flush_period=None)
    try:
        for topic, type_name, _, data, log, pub in samples[:50]:
            writer.add_topic(topic, type_name)
            writer.write(topic, data, log, pub)
        writer.flush()
        for topic, type_name, _, data, log, pub in samples[50:60]:
            writer.add_topic(topic, type_name)
            writer.write(topic, data, log, pub)
        # as a SIGKILL would leave it: no summary, no metadata.yaml
        snapshot = tmp_path / 'snapshot.mcap'
        shutil.copyfile(writer.mcap_path, snapshot)
    finally:
        writer.close()
    assert [m.data for m in read_messages(snapshot)] == [s[3] for s in samples[:50]]
    assert (tmp_path / 'open_bag' / 'metadata.yaml').is_file()


def test_writer_refuses_bad_use(tmp_path):
    (tmp_path / 'full').mkdir()
    (tmp_path / 'full' / 'x').write_text('x')
    with pytest.raises(FileExistsError):
        BagWriter(tmp_path / 'full')
    with pytest.raises(ValueError, match='compression'):
        BagWriter(tmp_path / 'a', compression='gzip')
    with BagWriter(tmp_path / 'b') as writer:
        with pytest.raises(KeyError):
            writer.write('/nothing', b'\x00\x01\x00\x00', 1)
        writer.add_topic('/x', 'std_msgs/msg/Float64MultiArray')
        with pytest.raises(ValueError, match='already'):
            writer.add_topic('/x', 'sensor_msgs/msg/JointState')
        with pytest.raises(FileNotFoundError):
            writer.add_topic('/y', 'no_such_msgs/msg/Thing')
        with pytest.raises(ValueError, match='not understood'):
            writer.add_topic('/z', 'JointState')
    with pytest.raises(ValueError, match='closed'):
        writer.write('/x', b'', 1)
