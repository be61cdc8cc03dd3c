"""Declared, described, range-checked ROS parameters (shared by the nodes).

Each parameter is a :class:`ParameterSpec`: a name, a default, a description
and what is allowed (a numeric range or a set of choices).  :func:`declare`
declares them all on a node with a ``ParameterDescriptor`` (so that
``ros2 param describe`` shows the description and the range), checks the
values that the params file gave, and raises :class:`ParameterError` naming
the parameter, the value and what is allowed.  :func:`exit_on_parameter_error`
turns that into a clean non-zero exit of the node's ``main``.
"""

import math
import sys
from dataclasses import dataclass

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.exceptions import InvalidParameterValueException


class ParameterError(ValueError):
    """An invalid parameter value; the message names parameter, value and allowed."""


@dataclass(frozen=True)
class ParameterSpec:
    """One node parameter: default, description, allowed values, run-time changeability."""

    name: str
    default: object
    description: str
    low: float = None
    high: float = None
    choices: tuple = None
    dynamic: bool = False     # may be changed at run time

    def allowed(self):
        if self.choices is not None:
            return 'one of ' + ', '.join(repr(c) for c in self.choices)
        if self.low is not None or self.high is not None:
            low = '-inf' if self.low is None else repr(self.low)
            high = 'inf' if self.high is None else repr(self.high)
            return f'a value in [{low}, {high}]'
        return f'a {type(self.default).__name__}'

    def check(self, value):
        """Raise :class:`ParameterError` unless ``value`` is allowed."""
        def fail():
            raise ParameterError(
                f"parameter '{self.name}' = {value!r} is invalid: allowed is {self.allowed()}")
        if self.choices is not None and value not in self.choices:
            fail()
        values = value if isinstance(value, (list, tuple)) else [value]
        for item in values:
            if isinstance(item, bool) or not isinstance(item, (int, float)):
                continue
            if isinstance(item, float) and not math.isfinite(item):
                fail()
            if self.low is not None and item < self.low:
                fail()
            if self.high is not None and item > self.high:
                fail()

    def descriptor(self):
        descriptor = ParameterDescriptor(
            description=self.description, read_only=not self.dynamic)
        if self.choices is not None:
            descriptor.additional_constraints = 'one of: ' + ', '.join(map(str, self.choices))
        elif isinstance(self.default, bool):
            pass
        elif isinstance(self.default, float) and (self.low is not None and self.high is not None):
            descriptor.floating_point_range = [
                FloatingPointRange(from_value=float(self.low), to_value=float(self.high))]
        elif isinstance(self.default, int) and (self.low is not None and self.high is not None):
            descriptor.integer_range = [
                IntegerRange(from_value=int(self.low), to_value=int(self.high))]
        return descriptor


def declare(node, specs):
    """Declare ``specs`` on ``node``; return ``{name: value}`` after checking each.

    Run-time changes are accepted only for specs with ``dynamic=True`` and
    only when allowed (see :func:`add_set_callback`).
    """
    values = {}
    for spec in specs:
        try:
            parameter = node.declare_parameter(spec.name, spec.default, spec.descriptor())
        except InvalidParameterValueException as error:
            raise ParameterError(
                f"parameter '{spec.name}' is invalid ({error}): allowed is {spec.allowed()}"
            ) from None
        value = parameter.value
        if isinstance(spec.default, float) and isinstance(value, int) \
                and not isinstance(value, bool):
            value = float(value)
        if type(value) is not type(spec.default) and not (
                isinstance(spec.default, (list, tuple)) and isinstance(value, (list, tuple))):
            raise ParameterError(
                f"parameter '{spec.name}' = {value!r} has type {type(value).__name__}, "
                f'expected {type(spec.default).__name__}')
        spec.check(value)
        values[spec.name] = value
    return values


def add_set_callback(node, specs, on_change):
    """Accept run-time changes of dynamic parameters; refuse the others with a reason.

    ``on_change(name, value)`` is called for each accepted change; it may raise
    :class:`ParameterError` to refuse it.
    """
    by_name = {spec.name: spec for spec in specs}

    def callback(parameters):
        for parameter in parameters:
            spec = by_name.get(parameter.name)
            if spec is None:
                continue
            if not spec.dynamic:
                return SetParametersResult(
                    successful=False,
                    reason=f"parameter '{spec.name}' cannot be changed at run time")
            try:
                spec.check(parameter.value)
                on_change(spec.name, parameter.value)
            except ParameterError as error:
                return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(callback)


def exit_on_parameter_error(logger_name, error):
    """Print ``error`` as a fatal log line and leave with exit code 2."""
    print(f'[FATAL] [{logger_name}]: {error}', file=sys.stderr, flush=True)
    sys.exit(2)
