"""Read rosbag2 MCAP bags (a bag directory or a bare ``.mcap`` file), without rclpy.

:func:`read_messages` yields every message with its raw CDR payload and,
by default, decoded with ``mcap_ros2`` from the schema stored in the bag.
It also reads files that were never closed (a recorder killed with SIGKILL):
such a file has no summary and ends inside a record; it is read in file order
up to its last complete record, and :func:`bag_info` reports it as truncated.

Example
-------
>>> for msg in read_messages('out/my_bag'):                   # doctest: +SKIP
...     print(msg.topic, msg.log_time, msg.message)
"""

from collections import namedtuple
from pathlib import Path

from mcap.exceptions import EndOfFile
from mcap.records import Channel, Chunk, Footer, Header, Message, Schema, Statistics
from mcap.stream_reader import breakup_chunk, StreamReader
from mcap_ros2.decoder import DecoderFactory
import yaml

__all__ = ['BagMessage', 'bag_files', 'bag_info', 'read_messages', 'read_metadata_yaml']

BagMessage = namedtuple('BagMessage', [
    'topic', 'type', 'data', 'log_time', 'publish_time', 'sequence', 'message'])
BagMessage.__doc__ = """One message of a bag.

Attributes
----------
topic : str
type : str
    Schema name, ``pkg/msg/Type``.
data : bytes
    The CDR payload exactly as stored.
log_time, publish_time : int
    Receive and send time, ns.
sequence : int
message : object or None
    Decoded by ``mcap_ros2`` (``None`` if ``decode=False``).
"""


class _StrictStream:
    """Read-only file wrapper: a short read is end of file (a truncated record)."""

    def __init__(self, stream):
        self._stream = stream

    def read(self, length=-1):
        data = self._stream.read(length)
        if length is not None and length > 0 and len(data) < length:
            raise EndOfFile()
        return data


def bag_files(path):
    """The MCAP files of a bag, in order.

    Parameters
    ----------
    path : str or os.PathLike
        A bag directory (its ``metadata.yaml`` names the files; without one,
        every ``*.mcap`` in it, sorted) or an ``.mcap`` file.

    Returns
    -------
    list of pathlib.Path
    """
    path = Path(path)
    if path.is_file():
        return [path]
    if not path.is_dir():
        raise FileNotFoundError(f'no bag at {path}')
    metadata = read_metadata_yaml(path)
    if metadata is not None:
        files = [path / name for name in metadata.get('relative_file_paths', [])]
        if files and all(f.is_file() for f in files):
            return files
    files = sorted(path.glob('*.mcap'))
    if not files:
        raise FileNotFoundError(f'no .mcap file in bag directory {path}')
    return files


def read_metadata_yaml(path):
    """``rosbag2_bagfile_information`` of a bag directory's metadata.yaml, or None."""
    path = Path(path)
    metadata_path = path / 'metadata.yaml' if path.is_dir() else path
    if not metadata_path.is_file():
        return None
    return yaml.safe_load(metadata_path.read_text())['rosbag2_bagfile_information']


def _iter_records(path, state):
    """Records of one MCAP file in file order; sets ``state['truncated']``."""
    with open(path, 'rb') as stream:
        reader = StreamReader(_StrictStream(stream), emit_chunks=False)
        try:
            for record in reader.records:
                yield record
        except EndOfFile:
            state['truncated'] = True


def read_messages(path, topics=None, decode=True, log_time_order=False):
    """Yield the messages of a bag.

    Parameters
    ----------
    path : str or os.PathLike
        Bag directory or ``.mcap`` file.
    topics : iterable of str, optional
        Only these topics (default: all).
    decode : bool, optional
        Decode each payload with ``mcap_ros2`` (default True).
    log_time_order : bool, optional
        Sort by log (receive) time; default False: file (= recording) order.

    Yields
    ------
    BagMessage
    """
    topics = None if topics is None else set(topics)
    factory = DecoderFactory()

    def generate():
        for file_path in bag_files(path):
            schemas, channels, decoders = {}, {}, {}
            for record in _iter_records(file_path, {}):
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message):
                    channel = channels[record.channel_id]
                    if topics is not None and channel.topic not in topics:
                        continue
                    schema = schemas.get(channel.schema_id)
                    message = None
                    if decode:
                        decoder = decoders.get(channel.schema_id)
                        if decoder is None:
                            decoder = factory.decoder_for(channel.message_encoding, schema)
                            if decoder is None:
                                raise ValueError(
                                    f'no decoder for {channel.message_encoding!r} on '
                                    f'{channel.topic}')
                            decoders[channel.schema_id] = decoder
                        message = decoder(record.data)
                    yield BagMessage(
                        channel.topic, schema.name if schema else '', record.data,
                        record.log_time, record.publish_time, record.sequence, message)

    if log_time_order:
        yield from sorted(generate(), key=lambda m: m.log_time)
    else:
        yield from generate()


def bag_info(path):
    """What a bag holds, from one pass over its files.

    Parameters
    ----------
    path : str or os.PathLike
        Bag directory or ``.mcap`` file.

    Returns
    -------
    dict
        ``files``, ``profile``, ``library``, ``message_count``,
        ``start_time``/``end_time`` (ns, log time), ``chunk_count``,
        ``has_summary`` (every file has a footer and statistics),
        ``truncated`` (a file ends inside a record), ``statistics`` (of the
        files' summaries, where present), ``metadata_yaml`` (or None) and
        ``topics``: ``{topic: {type, count, schema_encoding,
        message_encoding, offered_qos_profiles, topic_type_hash, definition}}``
        (``definition``: the schema text).
    """
    info = {'files': [], 'profile': None, 'library': None, 'message_count': 0,
            'start_time': None, 'end_time': None, 'chunk_count': 0, 'has_summary': True,
            'truncated': False, 'statistics': [], 'topics': {},
            'metadata_yaml': read_metadata_yaml(path) if Path(path).is_dir() else None}
    for file_path in bag_files(path):
        info['files'].append(str(file_path))
        state = {'truncated': False}
        schemas, channels = {}, {}
        footer = statistics = None
        with open(file_path, 'rb') as stream:
            reader = StreamReader(_StrictStream(stream), emit_chunks=True)
            try:
                for record in reader.records:
                    if isinstance(record, Chunk):
                        info['chunk_count'] += 1
                        chunk_records = _chunk_records(record)
                    else:
                        chunk_records = [record]
                    for item in chunk_records:
                        _info_record(info, item, schemas, channels)
                        if isinstance(item, Statistics):
                            statistics = item
                        elif isinstance(item, Footer):
                            footer = item
            except EndOfFile:
                state['truncated'] = True
        info['truncated'] = info['truncated'] or state['truncated']
        info['has_summary'] = info['has_summary'] and footer is not None and statistics is not None
        if statistics is not None:
            info['statistics'].append({
                'message_count': statistics.message_count,
                'channel_message_counts': {
                    channels[k].topic: v for k, v in statistics.channel_message_counts.items()},
                'message_start_time': statistics.message_start_time,
                'message_end_time': statistics.message_end_time,
                'chunk_count': statistics.chunk_count,
                'schema_count': statistics.schema_count,
                'channel_count': statistics.channel_count,
            })
    return info


def _chunk_records(chunk):
    return breakup_chunk(chunk, validate_crc=True)


def _info_record(info, record, schemas, channels):
    if isinstance(record, Header):
        info['profile'] = record.profile
        info['library'] = record.library
    elif isinstance(record, Schema):
        schemas[record.id] = record
    elif isinstance(record, Channel):
        channels[record.id] = record
        schema = schemas.get(record.schema_id)
        topic = info['topics'].setdefault(record.topic, {'count': 0})
        topic.update({
            'type': schema.name if schema else '',
            'schema_encoding': schema.encoding if schema else '',
            'message_encoding': record.message_encoding,
            'offered_qos_profiles': record.metadata.get('offered_qos_profiles'),
            'topic_type_hash': record.metadata.get('topic_type_hash'),
            'definition': schema.data.decode() if schema else '',
        })
    elif isinstance(record, Message):
        info['topics'][channels[record.channel_id].topic]['count'] += 1
        info['message_count'] += 1
        if info['start_time'] is None or record.log_time < info['start_time']:
            info['start_time'] = record.log_time
        if info['end_time'] is None or record.log_time > info['end_time']:
            info['end_time'] = record.log_time


def main(argv=None):
    """``bag_reader PATH``: print :func:`bag_info` as YAML."""
    import argparse
    parser = argparse.ArgumentParser(description='Summarise a rosbag2 MCAP bag.')
    parser.add_argument('path', help='bag directory or .mcap file')
    args = parser.parse_args(argv)
    info = bag_info(args.path)
    info.pop('metadata_yaml')
    for topic in info['topics'].values():
        topic.pop('definition')
    print(yaml.safe_dump(info, sort_keys=False))
    return 0
