"""Write rosbag2-compatible MCAP bags from serialized (CDR) messages, without rclpy.

What ``ros2 bag record -s mcap`` writes in ROS 2 Jazzy, and what this module
writes too:

* MCAP profile ``ros2``; one schema per message type, named ``pkg/msg/Type``,
  encoding ``ros2msg``, whose data is the type's ``.msg`` text followed by each
  nested type once, as ``"\\n" + "=" * 80 + "\\nMSG: pkg/Type\\n" + text``
  (:func:`sernn_experiment.message_definitions.message_definition`);
* one channel per topic, message encoding ``cdr``, channel metadata
  ``offered_qos_profiles`` (the YAML that rosbag2 writes for a list of QoS
  profiles, :mod:`sernn_experiment.offered_qos`) and ``topic_type_hash``
  (``RIHS01_<sha256 hex>``,
  :func:`sernn_experiment.message_definitions.type_description_hash`);
* per message: log time = receive time, publish time = send time (ns since the
  epoch), the payload untouched;
* chunked, zstd-compressed, with message indexes, a summary and statistics;
* next to the ``<name>_0.mcap`` file a ``metadata.yaml`` (rosbag2 BagMetadata
  version 9, every key present), and the same metadata, serialized, in an MCAP
  metadata record named ``rosbag2``.

A chunk is written to the operating system as soon as it is complete (the
stream is unbuffered) and the open chunk is closed at least every
``flush_period`` seconds, so a recorder killed with SIGKILL leaves a file
whose complete chunks are readable (:func:`sernn_experiment.bag_reader.read_messages`
reads such a file up to its last complete record).

Example
-------
>>> with BagWriter('out/my_bag') as bag:                      # doctest: +SKIP
...     bag.add_topic('/chatter', 'std_msgs/msg/String')
...     bag.write('/chatter', cdr_bytes, log_time_ns, publish_time_ns)
"""

import os
import threading
import time
from pathlib import Path

import mcap
from mcap.writer import CompressionType, Writer
import yaml

from sernn_experiment.message_definitions import (
    message_definition, split_type_name, type_description_hash)
from sernn_experiment.offered_qos import DEFAULT_OFFERED_QOS, offered_qos_yaml, qos_profile_to_dict

__all__ = ['BagWriter', 'METADATA_VERSION', 'recover', 'write_to']

#: rosbag2 BagMetadata version written (the one of ROS 2 Jazzy).
METADATA_VERSION = 9
#: ``ros_distro`` written into metadata.yaml.
ROS_DISTRO = 'jazzy'


# --------------------------------------------------------------------------- writer

class _UnbufferedFile:
    """Write-only file whose every ``write`` reaches the operating system at once.

    A plain stream object on purpose: ``mcap.writer.Writer`` would wrap an
    ``io.RawIOBase`` in a ``BufferedWriter``, keeping the tail of a finished
    chunk in the process, where a SIGKILL loses it.
    """

    def __init__(self, path):
        self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        self._position = 0
        self.closed = False

    def write(self, data):
        view = memoryview(data).cast('B')
        size = len(view)
        while view:
            written = os.write(self._fd, view)
            view = view[written:]
            self._position += written
        return size

    def tell(self):
        return self._position

    def flush(self):
        pass

    def fsync(self):
        os.fsync(self._fd)

    def close(self):
        if not self.closed:
            self.closed = True
            os.close(self._fd)


class _TopicRecord:
    __slots__ = ('name', 'type', 'channel_id', 'offered_qos', 'type_hash', 'count', 'sequence')

    def __init__(self, name, type_name, channel_id, offered_qos, type_hash):
        self.name = name
        self.type = type_name
        self.channel_id = channel_id
        self.offered_qos = offered_qos
        self.type_hash = type_hash
        self.count = 0
        self.sequence = 0


class BagWriter:
    """A rosbag2 bag directory (``metadata.yaml`` + ``<name>_0.mcap``) being written.

    Thread-safe: topics may be added and messages written from several threads.

    Parameters
    ----------
    path : str or os.PathLike
        The bag directory to create (its parents are created too; it must not
        exist or be empty).  Its last component is the bag's name.
    chunk_size : int, optional
        Uncompressed size in bytes at which a chunk is closed and written
        (default 768 KiB, the MCAP C++ writer's default that rosbag2 uses).
    compression : {'zstd', 'lz4', 'none'}, optional
        Chunk compression (default ``'zstd'``, like rosbag2's MCAP writer).
    flush_period : float or None, optional
        Close the open chunk when a message arrives this many seconds (wall
        clock) after the last chunk was written, bounding what a SIGKILL can
        lose (default 1.0; ``None``: only by size).
    custom_data : dict of str to str, optional
        rosbag2 ``custom_data`` of metadata.yaml.

    Attributes
    ----------
    path : pathlib.Path
        The bag directory.
    mcap_path : pathlib.Path
        The MCAP file inside it.
    """

    def __init__(self, path, chunk_size=768 * 1024, compression='zstd', flush_period=1.0,
                 custom_data=None):
        self.path = Path(path)
        if self.path.exists() and (not self.path.is_dir() or any(self.path.iterdir())):
            raise FileExistsError(f'bag directory {self.path} exists and is not empty')
        compressions = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
                        'none': CompressionType.NONE}
        if compression not in compressions:
            raise ValueError(f'compression {compression!r} is not one of {sorted(compressions)}')
        if flush_period is not None and not flush_period > 0:
            raise ValueError(f'flush_period must be > 0 s or None, got {flush_period!r}')
        if custom_data is not None and not all(
                isinstance(k, str) and isinstance(v, str) for k, v in custom_data.items()):
            raise ValueError('custom_data must map str to str')
        self.path.mkdir(parents=True, exist_ok=True)
        self.name = self.path.name
        self.mcap_path = self.path / f'{self.name}_0.mcap'
        self._custom_data = dict(custom_data) if custom_data else None
        self._flush_period_ns = None if flush_period is None else int(flush_period * 1e9)
        self._lock = threading.Lock()
        self._topics = {}
        self._schemas = {}
        self._first_log_time = None
        self._last_log_time = None
        self._message_count = 0
        self._closed = False
        self._stream = _UnbufferedFile(self.mcap_path)
        try:
            self._writer = Writer(self._stream, chunk_size=int(chunk_size),
                                  compression=compressions[compression])
            self._writer.start(profile='ros2',
                               library=f'sernn_experiment; python mcap {mcap.__version__}')
        except BaseException:
            self._stream.close()
            raise
        self._last_flush_ns = time.monotonic_ns()

    # ----------------------------------------------------------------- topics
    def add_topic(self, topic, type_name, offered_qos_profiles=None, type_hash=None,
                  definition=None):
        """Create the topic's channel (and its type's schema, once per type).

        Parameters
        ----------
        topic : str
            Topic name, e.g. ``/joint_states``.
        type_name : str
            ``pkg/msg/Type``.
        offered_qos_profiles : sequence of dict or QoSProfile, optional
            The publishers' offered QoS (default: one :data:`DEFAULT_OFFERED_QOS`).
        type_hash : str, optional
            ``RIHS01_...``; default: :func:`type_description_hash`.
        definition : str, optional
            Schema text; default: :func:`message_definition`.
        """
        package, namespace, name = split_type_name(type_name)
        type_name = f'{package}/{namespace}/{name}'
        if offered_qos_profiles is None:
            offered_qos_profiles = [DEFAULT_OFFERED_QOS]
        offered = [qos_profile_to_dict(p) for p in offered_qos_profiles]
        if type_hash is None:
            type_hash = type_description_hash(type_name)
        with self._lock:
            self._check_open()
            if topic in self._topics:
                existing = self._topics[topic]
                if existing.type != type_name:
                    raise ValueError(
                        f'topic {topic} is already in the bag as {existing.type}, not {type_name}')
                return
            schema_id = self._schemas.get(type_name)
            if schema_id is None:
                text = definition if definition is not None else message_definition(type_name)
                schema_id = self._writer.register_schema(
                    name=type_name, encoding='ros2msg', data=text.encode())
                self._schemas[type_name] = schema_id
            channel_id = self._writer.register_channel(
                topic=topic, message_encoding='cdr', schema_id=schema_id,
                metadata={'offered_qos_profiles': offered_qos_yaml(offered),
                          'topic_type_hash': type_hash})
            self._topics[topic] = _TopicRecord(topic, type_name, channel_id, offered, type_hash)

    @property
    def topics(self):
        """``{topic: type_name}`` of the topics in the bag."""
        with self._lock:
            return {t.name: t.type for t in self._topics.values()}

    @property
    def message_counts(self):
        """``{topic: messages written}``."""
        with self._lock:
            return {t.name: t.count for t in self._topics.values()}

    # ----------------------------------------------------------------- messages
    def write(self, topic, data, log_time_ns, publish_time_ns=None, sequence=None):
        """Append one serialized message.

        Parameters
        ----------
        topic : str
            A topic added with :meth:`add_topic`.
        data : bytes
            The CDR payload, as received (``raw=True``); written unchanged.
        log_time_ns : int
            Receive time, ns since the epoch.
        publish_time_ns : int, optional
            Send (source) time, ns since the epoch (default: ``log_time_ns``).
        sequence : int, optional
            Publisher's sequence number (default: per-topic counter from 1).
        """
        log_time_ns = int(log_time_ns)
        publish_time_ns = log_time_ns if publish_time_ns is None else int(publish_time_ns)
        with self._lock:
            self._check_open()
            record = self._topics.get(topic)
            if record is None:
                raise KeyError(f'topic {topic} was not added to the bag')
            record.sequence += 1
            sequence = record.sequence if sequence is None else int(sequence)
            self._writer.add_message(
                channel_id=record.channel_id, log_time=log_time_ns, data=bytes(data),
                publish_time=publish_time_ns, sequence=sequence & 0xFFFFFFFF)
            record.count += 1
            self._message_count += 1
            if self._first_log_time is None or log_time_ns < self._first_log_time:
                self._first_log_time = log_time_ns
            if self._last_log_time is None or log_time_ns > self._last_log_time:
                self._last_log_time = log_time_ns
            if self._flush_period_ns is not None:
                now = time.monotonic_ns()
                if now - self._last_flush_ns >= self._flush_period_ns:
                    self._writer.flush()
                    self._last_flush_ns = now

    def flush(self):
        """Close the open chunk and hand everything written so far to the OS."""
        with self._lock:
            self._check_open()
            self._writer.flush()
            self._last_flush_ns = time.monotonic_ns()

    # ----------------------------------------------------------------- closing
    def metadata(self):
        """The rosbag2 BagMetadata (version 9) of what was written so far.

        Returns
        -------
        dict
            The content of ``rosbag2_bagfile_information``.
        """
        with self._lock:
            return self._metadata_locked()

    def _metadata_locked(self):
        start = self._first_log_time or 0
        duration = (self._last_log_time - self._first_log_time) if self._message_count else 0
        file_name = self.mcap_path.name
        return {
            'version': METADATA_VERSION,
            'storage_identifier': 'mcap',
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': self._message_count,
            'topics_with_message_count': [
                {'topic_metadata': {
                    'name': t.name,
                    'type': t.type,
                    'serialization_format': 'cdr',
                    'offered_qos_profiles': [dict(p) for p in t.offered_qos],
                    'type_description_hash': t.type_hash,
                }, 'message_count': t.count}
                for t in self._topics.values()],
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [file_name],
            'files': [{
                'path': file_name,
                'starting_time': {'nanoseconds_since_epoch': start},
                'duration': {'nanoseconds': duration},
                'message_count': self._message_count,
            }],
            'custom_data': dict(self._custom_data) if self._custom_data else None,
            'ros_distro': ROS_DISTRO,
        }

    def close(self):
        """Write the summary, close the file and write ``metadata.yaml``.

        Idempotent.  Returns the metadata written (see :meth:`metadata`).
        """
        with self._lock:
            if self._closed:
                return self._metadata_locked()
            self._closed = True
            metadata = self._metadata_locked()
            try:
                self._writer.add_metadata('rosbag2', {'serialized_metadata': yaml.safe_dump(
                    metadata, sort_keys=False, default_flow_style=False)})
                self._writer.finish()
                self._stream.fsync()
            finally:
                self._stream.close()
            text = yaml.safe_dump({'rosbag2_bagfile_information': metadata},
                                  sort_keys=False, default_flow_style=False)
            tmp = self.path / 'metadata.yaml.tmp'
            tmp.write_text(text)
            tmp.replace(self.path / 'metadata.yaml')
            return metadata

    @property
    def closed(self):
        return self._closed

    def _check_open(self):
        if self._closed:
            raise ValueError(f'bag {self.path} is closed')

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self.close()


def write_to(path, messages, topics=None, **writer_options):
    """Write a bag from an iterable of serialized messages.

    Parameters
    ----------
    path : str or os.PathLike
        Bag directory to create.
    messages : iterable of tuple
        ``(topic, type_name, data, log_time_ns, publish_time_ns)``; a topic is
        added on its first message.
    topics : dict, optional
        ``{topic: {'offered_qos_profiles': ..., 'type_hash': ...}}`` options
        for :meth:`BagWriter.add_topic`.
    **writer_options
        Passed to :class:`BagWriter`.

    Returns
    -------
    dict
        The bag's metadata (see :meth:`BagWriter.metadata`).
    """
    topics = topics or {}
    bag = BagWriter(path, **writer_options)
    try:
        for topic, type_name, data, log_time_ns, publish_time_ns in messages:
            bag.add_topic(topic, type_name, **topics.get(topic, {}))
            bag.write(topic, data, log_time_ns, publish_time_ns)
    finally:
        metadata = bag.close()
    return metadata


def recover(path, output, **writer_options):
    """Rewrite a bag that was never closed (e.g. SIGKILL) as a complete bag.

    Every message readable from ``path`` (up to its last complete record) is
    copied, unchanged and in file order, with the stored schemas and channel
    metadata, into a new bag directory with a summary and ``metadata.yaml``.

    Parameters
    ----------
    path : str or os.PathLike
        The damaged bag (directory or ``.mcap`` file).
    output : str or os.PathLike
        Bag directory to create.
    **writer_options
        Passed to :class:`BagWriter`.

    Returns
    -------
    dict
        The new bag's metadata.
    """
    from sernn_experiment.bag_reader import bag_info, read_messages
    info = bag_info(path)
    bag = BagWriter(output, **writer_options)
    try:
        for topic, entry in info['topics'].items():
            offered = yaml.safe_load(entry['offered_qos_profiles'] or '') or None
            bag.add_topic(topic, entry['type'], offered_qos_profiles=offered,
                          type_hash=entry['topic_type_hash'] or '',
                          definition=entry['definition'])
        for message in read_messages(path, decode=False):
            bag.write(message.topic, message.data, message.log_time, message.publish_time,
                      message.sequence)
    finally:
        metadata = bag.close()
    return metadata
