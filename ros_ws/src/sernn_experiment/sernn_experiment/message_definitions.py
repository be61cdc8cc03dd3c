"""Message definitions and type hashes of installed ROS 2 message types, as rosbag2 stores them.

* :func:`message_definition`: the ``ros2msg`` schema text of a type, its
  ``.msg`` text followed by each nested type once, as
  ``"\\n" + "=" * 80 + "\\nMSG: pkg/Type\\n" + text`` (the same walk as
  rosbag2_storage_mcap's ``MessageDefinitionCache``);
* :func:`type_description_hash`: the ``RIHS01_<sha256 hex>`` type hash that
  rclpy reports as an endpoint's ``topic_type_hash``.

Both read the files rosidl installs under ``<prefix>/share/<pkg>/msg/``
(``.msg`` and ``.json``), found through the ament index or ``AMENT_PREFIX_PATH``;
no rclpy import.
"""

import functools
import json
import os
import re
from pathlib import Path

__all__ = ['message_definition', 'split_type_name', 'type_description_hash']

_SEPARATOR = '=' * 80
# rosbag2_storage_mcap's patterns: a type name, and a field's type in a .msg.
_TYPENAME_RE = re.compile(r'^([a-zA-Z][a-zA-Z0-9_]*)/((?:msg|srv)/)?([a-zA-Z][a-zA-Z0-9_]*)$')
_MSG_FIELD_TYPE_RE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')
_PRIMITIVE_TYPES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string'})


def split_type_name(type_name):
    """``'pkg/msg/Type'`` or ``'pkg/Type'`` -> ``('pkg', 'msg', 'Type')``."""
    match = _TYPENAME_RE.match(type_name)
    if match is None:
        raise ValueError(
            f'message type name {type_name!r} not understood: expected pkg/msg/Type')
    package, namespace, name = match.groups()
    return package, (namespace or 'msg/').rstrip('/'), name


def _share_directories(package):
    """Candidate ``share/<package>`` directories: ament index first, then AMENT_PREFIX_PATH."""
    found = []
    try:
        from ament_index_python.packages import (
            get_package_share_directory, PackageNotFoundError)
        try:
            found.append(Path(get_package_share_directory(package)))
        except PackageNotFoundError:
            pass
    except ImportError:
        pass
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            candidate = Path(prefix) / 'share' / package
            if candidate not in found:
                found.append(candidate)
    return found


def _interface_file(type_name, suffix):
    package, namespace, name = split_type_name(type_name)
    for share in _share_directories(package):
        path = share / namespace / f'{name}{suffix}'
        if path.is_file():
            return path
    raise FileNotFoundError(
        f'no {namespace}/{name}{suffix} for {type_name!r} in the share/{package} directories '
        f'of AMENT_PREFIX_PATH (is the package installed and the environment sourced?)')


def _msg_dependencies(text, package):
    """Nested type names of a .msg text, sorted (as rosbag2's std::set)."""
    dependencies = set()
    for match in _MSG_FIELD_TYPE_RE.finditer(text):
        field_type = match.group(1)
        if field_type in _PRIMITIVE_TYPES:
            continue
        dependencies.add(field_type if '/' in field_type else f'{package}/{field_type}')
    return sorted(dependencies)


@functools.lru_cache(maxsize=None)
def message_definition(type_name):
    """Full ``ros2msg`` schema text of a message type, as rosbag2 writes it.

    The type's ``.msg`` text, then every nested type once (depth first, in
    sorted order at each level) as ``"\\n" + "=" * 80 + "\\nMSG: pkg/Type\\n"``
    followed by its ``.msg`` text.  The ``.msg`` files are those installed
    under ``<prefix>/share/<pkg>/msg/``.

    Parameters
    ----------
    type_name : str
        ``pkg/msg/Type`` (or ``pkg/Type``).

    Returns
    -------
    str
        The schema text.

    Raises
    ------
    FileNotFoundError
        If a ``.msg`` file of the type or of a nested type is not installed.
    """
    seen = set()

    def append(name, depth):
        if depth <= 0:
            raise RecursionError(f'nested types of {type_name!r} are too deep')
        text = _interface_file(name, '.msg').read_text()
        package = split_type_name(name)[0]
        result = text
        for dependency in _msg_dependencies(text, package):
            if dependency not in seen:
                seen.add(dependency)
                result += f'\n{_SEPARATOR}\nMSG: {dependency}\n' + append(dependency, depth - 1)
        return result

    return append(type_name, 50)


def type_description_hash(type_name):
    """``RIHS01_...`` type description hash of an installed message type.

    Read from the ``share/<pkg>/msg/<Type>.json`` that rosidl generates next to
    the ``.msg`` (the hash rclpy reports as an endpoint's ``topic_type_hash``).

    Parameters
    ----------
    type_name : str
        ``pkg/msg/Type``.

    Returns
    -------
    str
        The hash string, or ``''`` if the type has no type description file.
    """
    package, namespace, name = split_type_name(type_name)
    full_name = f'{package}/{namespace}/{name}'
    try:
        description = json.loads(_interface_file(type_name, '.json').read_text())
    except FileNotFoundError:
        return ''
    for entry in description.get('type_hashes', ()):
        if entry.get('type_name') == full_name:
            return entry['hash_string']
    return ''
