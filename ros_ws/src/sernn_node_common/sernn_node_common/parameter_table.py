"""One parameter table per node or config: what each parameter is and may be.

A :class:`ParameterSpec` names a parameter's kind, default, description,
what is allowed (a numeric range, open or closed at each end, or a set of
choices) and whether it may change at run time.  :func:`check_value` is the
one validation: it converts a value to the kind (ints where floats belong
become floats; per-joint arrays of 1 value are broadcast to n) or raises
:class:`ParameterError` whose message names the parameter, the value and what
is allowed.  Every number must be finite (one rule for every table).

Plain Python and numpy: the numerical cores' configs (``SimulatorConfig``,
``IdentifierConfig``, ``ControllerConfig``) validate with it as the nodes do
(:mod:`sernn_node_common.ros_parameters` declares a table on an rclpy node).
"""

import math
import os
from dataclasses import dataclass

import numpy as np

#: The kinds; ``output_file``: a string path whose folder must exist ('' = none).
KINDS = ('double', 'int', 'bool', 'string', 'double_array', 'string_array', 'output_file')


class ParameterError(ValueError):
    """A value that a table does not allow; ``str`` names parameter, value, allowed."""

    def __init__(self, name, value, allowed):
        self.name, self.value, self.allowed = name, value, allowed
        super().__init__(f"'{name}' = {value!r} is not allowed; expected {allowed}")


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter.

    ``kind``: one of :data:`KINDS`; ``low``/``high``: bounds (of each element
    for arrays), closed unless ``low_open``/``high_open``; ``choices``: the
    allowed strings; ``runtime``: may change while the node runs;
    ``optional``: ``None`` is allowed too (config options, not ROS parameters).
    """

    name: str
    kind: str
    default: object
    description: str
    low: float = None
    high: float = None
    choices: tuple = None
    runtime: bool = False
    low_open: bool = False
    high_open: bool = False
    optional: bool = False

    def __post_init__(self):
        if self.kind not in KINDS:
            raise AssertionError(f'{self.name}: kind {self.kind!r} not in {KINDS}')

    def range_text(self):
        """The allowed range in interval notation, e.g. ``(0, 1]``; '' if none."""
        if self.low is None and self.high is None:
            return ''
        if self.high is None:
            return f"{self.name} {'>' if self.low_open else '>='} {self.low!r}"
        if self.low is None:
            return f"{self.name} {'<' if self.high_open else '<='} {self.high!r}"
        return (f"{'(' if self.low_open else '['}{self.low!r}, {self.high!r}"
                f"{')' if self.high_open else ']'}")

    def allowed(self, n=None):
        """What is allowed, in words (the end of a :class:`ParameterError` message)."""
        kind, bounds = self.kind, self.range_text()
        if kind == 'bool':
            text = 'true or false'
        elif kind == 'string':
            text = f'one of {list(self.choices)}' if self.choices else 'a string'
        elif kind == 'output_file':
            text = "'' or a file path in an existing folder"
        elif kind == 'string_array':
            text = f'{n} unique non-empty names'
        elif kind == 'double_array':
            text = f'1 or {n} finite numbers (a number or a list of {n})'
            text += f', each {bounds}' if bounds.startswith(self.name) else \
                (f' in {bounds}' if bounds else '')
        else:
            text = 'an integer' if kind == 'int' else 'a finite number'
            text += f', {bounds}' if bounds.startswith(self.name) else \
                (f' in {bounds}' if bounds else '')
        return 'null or ' + text if self.optional else text

    def in_range(self, x):
        """``x`` (a finite number) within the bounds."""
        if self.low is not None and (x <= self.low if self.low_open else x < self.low):
            return False
        return self.high is None or (x < self.high if self.high_open else x <= self.high)


def _is_number(value):
    return isinstance(value, (int, float, np.integer, np.floating)) \
        and not isinstance(value, (bool, np.bool_))


def check_value(spec, value, n=None):
    """``value`` converted to ``spec``'s kind; :class:`ParameterError` if not allowed.

    ``n``: the length of per-joint arrays (``double_array``, ``string_array``; a
    ``string_array`` without ``n`` may have any length >= 1).
    ``double_array`` values come back as float numpy arrays of shape (n,).
    """
    kind = spec.kind

    def fail():
        raise ParameterError(spec.name, value, spec.allowed(n))

    if value is None and spec.optional:
        return None
    if kind == 'bool':
        if not isinstance(value, (bool, np.bool_)):
            fail()
        return bool(value)
    if kind in ('string', 'output_file'):
        if not isinstance(value, str) or (spec.choices and value not in spec.choices):
            fail()
        if kind == 'output_file' and value and not os.path.isdir(
                os.path.dirname(os.path.abspath(value))):
            fail()
        return value
    if kind == 'string_array':
        n = n if n is not None else (len(value) if isinstance(value, (list, tuple)) else 0)
        if (not isinstance(value, (list, tuple)) or not value or len(value) != n
                or not all(isinstance(v, str) and v for v in value) or len(set(value)) != n):
            fail()
        return list(value)
    if kind in ('double', 'int'):
        if not _is_number(value) or not math.isfinite(value) or not spec.in_range(value):
            fail()
        if kind == 'int':
            if float(value) != int(value):
                fail()
            return int(value)
        return float(value)
    if kind == 'double_array':
        if isinstance(value, (bool, str)) or (isinstance(value, (list, tuple)) and any(
                not _is_number(v) for v in value)):
            fail()
        try:
            array = np.array(value, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            fail()
        if array.size not in (1, n) or not np.all(np.isfinite(array)) \
                or not all(spec.in_range(x) for x in array):
            fail()
        return np.broadcast_to(array, (n,)).copy()
    raise AssertionError(kind)


def check_choices(config, choices):
    """Raise :class:`ParameterError` for the first attribute of ``config`` not in its choices.

    ``choices``: ``{attribute: allowed values}``.
    """
    for key, allowed in choices.items():
        value = getattr(config, key)
        if value not in allowed:
            raise ParameterError(key, value, f'one of {list(allowed)}')


def unknown_names(values, specs):
    """The names in ``values`` that no spec of ``specs`` declares, sorted."""
    return sorted(set(values) - {spec.name for spec in specs})


def table_defaults(specs):
    """``{name: default}`` of a table."""
    return {spec.name: spec.default for spec in specs}


#: The parameter every node has: where to write its publication counts at exit.
STATISTICS_FILE = ParameterSpec(
    'statistics_file', 'output_file', '',
    'if set, messages published per topic are written there (JSON) at exit; '
    'its folder must exist')
