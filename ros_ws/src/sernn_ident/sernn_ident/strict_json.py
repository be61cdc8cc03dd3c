"""Strict JSON for every file this project writes (RFC 8259: no NaN, no Infinity).

Python's ``json`` writes ``NaN`` and ``Infinity`` by default, which strict
parsers (and most other languages) reject. Here a non-finite number becomes
``null``; numpy scalars and arrays become numbers and lists; paths become
strings. Readers treat ``null`` as "missing or not finite".
"""

import json
import math
from pathlib import PurePath

import numpy as np


def to_strict(obj):
    """``obj`` with non-finite floats as None and numpy/path values made plain."""
    if isinstance(obj, dict):
        return {str(k): to_strict(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_strict(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_strict(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, PurePath):
        return str(obj)
    return obj


def dumps(obj, indent=1):
    """Strict JSON text of ``obj`` (see :func:`to_strict`)."""
    return json.dumps(to_strict(obj), indent=indent, allow_nan=False)


def write(path, obj, indent=1):
    """Write ``obj`` as strict JSON to ``path`` (with a final newline)."""
    with open(path, 'w') as fh:
        fh.write(dumps(obj, indent) + '\n')
