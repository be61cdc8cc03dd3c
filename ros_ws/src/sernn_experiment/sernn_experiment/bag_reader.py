"""Read rosbag2 MCAP bags (a bag directory or a bare ``.mcap`` file), without rclpy.

:func:`read_messages` yields every message with its raw CDR payload and,
by default, decoded with ``mcap_ros2`` from the schema stored in the bag.
It also reads files that were never closed (a recorder killed with SIGKILL):
such a file has no summary and ends inside a record; it is read in file order
up to its last complete record, and :func:`bag_info` reports it as truncated.

What is not a readable bag raises :class:`BagError` naming the file and the
reason: a missing path, a folder without ``.mcap`` files, bytes that are not
MCAP, a ``metadata.yaml`` that is not YAML or not rosbag2 metadata, and a
``metadata.yaml`` naming a file outside the bag folder (an absolute path or
``..``: a bag never reads outside its folder).

Example
-------
>>> for msg in read_messages('out/my_bag'):                   # doctest: +SKIP
...     print(msg.topic, msg.log_time, msg.message)
"""

from collections import namedtuple
from pathlib import Path
import sys

from mcap.exceptions import EndOfFile, InvalidMagic, McapError
from mcap.records import Channel, Chunk, Footer, Header, Message, Schema, Statistics
from mcap.stream_reader import breakup_chunk, StreamReader
from mcap_ros2.decoder import DecoderFactory
import yaml

__all__ = ['BagError', 'BagMessage', 'bag_files', 'bag_info', 'read_messages',
           'read_metadata_yaml']


class BagError(ValueError):
    """Not a readable bag; the message names the file and the reason."""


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

    Raises
    ------
    BagError
        No such path, no ``.mcap`` file, bad metadata, or a listed file
        outside the bag folder.
    """
    path = Path(path)
    if path.is_file():
        return [path]
    if not path.is_dir():
        raise BagError(f'{path}: no such file or folder; expected a bag folder or an .mcap '
                       'file')
    metadata = read_metadata_yaml(path)
    if metadata is not None:
        files = [_inside(path, name, 'metadata.yaml lists')
                 for name in _listed_files(path, metadata)]
        if files and all(f.is_file() for f in files):
            return files
    files = sorted(_inside(path, p.name, 'a link in the folder points to')
                   for p in path.glob('*.mcap') if p.is_file())
    if not files:
        raise BagError(f'{path}: no .mcap file in this folder; expected a bag folder '
                       '(metadata.yaml and <name>_0.mcap) or an .mcap file')
    return files


def _listed_files(path, metadata):
    """``relative_file_paths`` and ``files[].path`` of the metadata (checked to be names)."""
    listed = metadata.get('relative_file_paths') or []
    listed = list(listed) + [f.get('path') for f in (metadata.get('files') or [])
                             if isinstance(f, dict) and f.get('path') is not None]
    if not all(isinstance(name, str) for name in listed):
        raise BagError(f'{path / "metadata.yaml"}: relative_file_paths={listed!r} is not '
                       'allowed; expected file names')
    names = []
    for name in listed:
        if name not in names:
            names.append(name)
    return names


def _inside(folder, name, how):
    """``folder / name``, refused unless it stays inside ``folder`` (no absolute, no ``..``)."""
    candidate = (folder / name).resolve()
    if Path(name).is_absolute() or folder.resolve() not in candidate.parents:
        raise BagError(f'{folder}: {how} {name!r}, outside the bag folder; not allowed '
                       '(a bag is read only from files inside its folder)')
    return folder / name


def read_metadata_yaml(path):
    """``rosbag2_bagfile_information`` of a bag directory's metadata.yaml, or None.

    Raises :class:`BagError` if the file is not YAML or not rosbag2 metadata.
    """
    path = Path(path)
    metadata_path = path / 'metadata.yaml' if path.is_dir() else path
    if not metadata_path.is_file():
        return None
    try:
        document = yaml.safe_load(metadata_path.read_text())
    except (yaml.YAMLError, UnicodeDecodeError) as error:
        mark = getattr(error, 'problem_mark', None)
        where = f' (line {mark.line + 1}, column {mark.column + 1})' if mark else ''
        problem = getattr(error, 'problem', None) or ' '.join(str(error).split())
        raise BagError(f'{metadata_path}: not valid YAML: {problem}{where}') from None
    info = document.get('rosbag2_bagfile_information') if isinstance(document, dict) else None
    if not isinstance(info, dict):
        raise BagError(f'{metadata_path}: not rosbag2 metadata; expected a mapping with key '
                       'rosbag2_bagfile_information')
    return info


def _not_mcap(path, error):
    """The BagError for a file the MCAP parser fails on."""
    if isinstance(error, InvalidMagic):
        reason = 'it does not start with the MCAP magic bytes'
    else:
        text = ' '.join(str(error).split())
        reason = text if isinstance(error, McapError) else f'{type(error).__name__}: {text}'
        reason = f'corrupt data: {reason}' if reason else 'corrupt data'
    return BagError(f'{path}: not a readable MCAP file ({reason}); expected a rosbag2 MCAP '
                    'bag')


def _iter_records(path, state):
    """Records of one MCAP file in file order; sets ``state['truncated']``."""
    with open(path, 'rb') as stream:
        reader = StreamReader(_StrictStream(stream), emit_chunks=False)
        try:
            for record in reader.records:
                yield record
        except EndOfFile:
            state['truncated'] = True
        except Exception as error:      # what other bytes make the parser (or zstd) raise
            raise _not_mcap(path, error) from None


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
                    channel = channels.get(record.channel_id)
                    if channel is None:
                        raise BagError(f'{file_path}: a message on channel {record.channel_id}'
                                       ', which no channel record defines; not a valid bag')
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
                        try:
                            message = decoder(record.data)
                        except Exception as error:      # a payload that is not its type
                            raise BagError(
                                f'{file_path}: a message on {channel.topic} does not decode '
                                f'as {schema.name if schema else "its schema"} '
                                f'({type(error).__name__}: {error})') from None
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
                        _info_record(info, item, schemas, channels, file_path)
                        if isinstance(item, Statistics):
                            statistics = item
                        elif isinstance(item, Footer):
                            footer = item
            except EndOfFile:
                state['truncated'] = True
            except BagError:
                raise
            except Exception as error:  # what other bytes make the parser (or zstd) raise
                raise _not_mcap(file_path, error) from None
        info['truncated'] = info['truncated'] or state['truncated']
        info['has_summary'] = info['has_summary'] and footer is not None and statistics is not None
        if statistics is not None:
            info['statistics'].append({
                'message_count': statistics.message_count,
                'channel_message_counts': {
                    (channels[k].topic if k in channels else str(k)): v
                    for k, v in statistics.channel_message_counts.items()},
                'message_start_time': statistics.message_start_time,
                'message_end_time': statistics.message_end_time,
                'chunk_count': statistics.chunk_count,
                'schema_count': statistics.schema_count,
                'channel_count': statistics.channel_count,
            })
    return info


def _chunk_records(chunk):
    return breakup_chunk(chunk, validate_crc=True)


def _info_record(info, record, schemas, channels, file_path):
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
        if record.channel_id not in channels:
            raise BagError(f'{file_path}: a message on channel {record.channel_id}, which no '
                           'channel record defines; not a valid bag')
        info['topics'][channels[record.channel_id].topic]['count'] += 1
        info['message_count'] += 1
        if info['start_time'] is None or record.log_time < info['start_time']:
            info['start_time'] = record.log_time
        if info['end_time'] is None or record.log_time > info['end_time']:
            info['end_time'] = record.log_time


def main(argv=None):
    """``bag_reader PATH [--namespace NS]``: print :func:`bag_info` as YAML.

    ``loop_namespaces`` lists the namespaces of the bag's loops; with
    ``--namespace NS`` only that loop's topics (and those of no loop, such as
    ``/diagnostics``) are listed; without it, a bag of one loop outside the root
    is said to be so on stderr.
    """
    from sernn_experiment.bag_namespace import (choose_namespace, loop_namespaces,
                                                relative_name)
    from sernn_experiment.cli_errors import CommandParser
    parser = CommandParser(prog='sernn-experiment info',
                           description='Summarise a rosbag2 MCAP bag.')
    parser.add_argument('path', help='bag directory or .mcap file')
    parser.add_argument('--namespace', metavar='NS',
                        help="list only the topics of the loop in this namespace (and those "
                        "of no loop)")
    args = parser.parse_args(argv)
    info = bag_info(args.path)
    info.pop('metadata_yaml')
    found = loop_namespaces(info['topics'])
    info['loop_namespaces'] = found
    if args.namespace is not None:
        namespace, _ = choose_namespace(info['topics'], args.namespace, args.path)
        info['topics'] = {
            t: v for t, v in info['topics'].items()
            if relative_name(t, namespace) is not None
            or not any(relative_name(t, ns) is not None for ns in found)}
    elif len(found) == 1 and found[0] != '/':
        print(f'sernn-experiment info: the loop of namespace {found[0]} (the bag\'s only '
              'loop)', file=sys.stderr)
    for topic in info['topics'].values():
        topic.pop('definition')
    print(yaml.safe_dump(info, sort_keys=False))
    return 0
