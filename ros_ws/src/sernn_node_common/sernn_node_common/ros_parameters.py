"""A parameter table (:mod:`.parameter_table`) declared on an rclpy node.

:func:`declare_table` declares every spec with a ``ParameterDescriptor``
(description, range, choices, read-only unless run-time), so that ``ros2
param describe`` shows them.  The value a params file gives is validated by
:func:`~sernn_node_common.parameter_table.check_value` *before* it is
declared: a wrong type (``max_abs_velocity: fast``) or range ends the node
with :class:`NodeParameterError` (exit 2, one line, no traceback: see
:func:`sernn_node_common.lifecycle.spin_node`), and an int where a float
belongs is taken as that float.  :func:`warn_undeclared` names the
parameters of the params file that the node does not declare (a typo would
otherwise be ignored silently), and a params file that has no section for
the node (written for another node name).  :func:`add_set_callback` validates run-time
changes with the same table and refuses read-only ones with a reason.
"""

import re
import sys

import yaml
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)

from .parameter_table import ParameterError, check_value


class NodeParameterError(ValueError):
    """A node cannot start with its parameters; the message is one line."""


def _ros_value(spec, value):
    """``value`` (from :func:`check_value`) as a ROS parameter value."""
    if spec.kind == 'double_array':
        return [float(x) for x in value]
    return value


def descriptor(spec, n=None):
    """``ParameterDescriptor`` of one spec (closed numeric ranges as ROS ranges)."""
    result = ParameterDescriptor(description=spec.description, read_only=not spec.runtime,
                                 additional_constraints=spec.allowed(n))
    closed = spec.low is not None and spec.high is not None \
        and not (spec.low_open or spec.high_open)
    if spec.kind == 'double' and closed:
        result.floating_point_range = [FloatingPointRange(
            from_value=float(spec.low), to_value=float(spec.high), step=0.0)]
    elif spec.kind == 'int' and closed:
        result.integer_range = [IntegerRange(
            from_value=int(spec.low), to_value=int(spec.high), step=1)]
    return result


def declare_table(node, specs, n=None):
    """Declare ``specs`` on ``node``; return ``{name: validated value}``.

    Raises
    ------
    NodeParameterError
        naming the parameter, the value the params file gave and what is allowed.
    """
    overrides = node._parameter_overrides        # rclpy keeps the params file's values here
    values = {}
    for spec in specs:
        value = overrides[spec.name].value if spec.name in overrides else spec.default
        try:
            value = check_value(spec, value, n)
        except ParameterError as error:
            raise NodeParameterError(f'parameter {error}') from None
        node.declare_parameter(spec.name, _ros_value(spec, value), descriptor(spec, n),
                               ignore_override=True)
        values[spec.name] = value
    return values


def params_files(argv):
    """The ``--params-file`` paths of the ROS arguments in ``argv``."""
    paths, ros = [], False
    for i, arg in enumerate(argv):
        if arg == '--ros-args':
            ros = True
        elif arg == '--':
            ros = False
        elif ros and arg == '--params-file' and i + 1 < len(argv):
            paths.append(argv[i + 1])
    return paths


def sections_for(document, fully_qualified_name):
    """Keys of a params-file ``document`` that apply to the node, by rcl's rule: a
    key is a fully qualified node name (a bare name is in the root namespace, so
    ``sernn_ident`` does not apply to ``/arm1/sernn_ident``) where ``*`` matches
    one name token and ``**`` any number (``/**`` applies to every node)."""
    keys = []
    for key in (document or {}) if isinstance(document, dict) else ():
        pattern = '/' + str(key).lstrip('/')
        regex = re.escape(pattern).replace(r'/\*\*', '(/[^/]+)*').replace(r'\*', '[^/]*')
        if re.fullmatch(regex, fully_qualified_name):
            keys.append(key)
    return keys


def warn_undeclared(node, argv=None):
    """Log one warning naming the params-file parameters ``node`` did not declare,
    and one per params file that holds no section for this node (written for
    another node name: every value in it would be ignored)."""
    unknown = sorted(set(node._parameter_overrides) - set(node._parameters))
    if unknown:
        node.get_logger().warn(
            f'parameters {unknown} are not parameters of this node and are ignored '
            f'(declared: {sorted(node._parameters)})')
    for path in params_files(sys.argv if argv is None else argv):
        try:
            with open(path) as stream:
                document = yaml.safe_load(stream)
        except (OSError, yaml.YAMLError):
            continue                    # rcl has refused such a file already
        if isinstance(document, dict) and not sections_for(
                document, node.get_fully_qualified_name()):
            node.get_logger().warn(
                f'params file {path!r} has no section for this node '
                f'({node.get_fully_qualified_name()!r}; it has {sorted(map(str, document))}): '
                "none of its values apply; key it by the node's name or '/**'")
    return unknown


def add_set_callback(node, specs, on_change, n=None):
    """Validate run-time changes with the table; then ``on_change(name, value)`` each.

    Parameters the table does not hold (``use_sim_time``) pass unchecked;
    read-only ones are refused (rclpy refuses them first; the reason is
    repeated here for one that is declared without a descriptor).
    ``on_change`` may raise ``ValueError`` to refuse a change.
    """
    by_name = {spec.name: spec for spec in specs}

    def callback(parameters):
        accepted = []
        for parameter in parameters:
            spec = by_name.get(parameter.name)
            if spec is None:
                continue
            if not spec.runtime:
                allowed = [s.name for s in specs if s.runtime]
                return SetParametersResult(
                    successful=False,
                    reason=f"'{spec.name}' cannot change at run time (only {allowed})")
            try:
                accepted.append((spec.name, check_value(spec, parameter.value, n)))
            except ParameterError as error:
                return SetParametersResult(successful=False, reason=str(error))
        try:
            for name, value in accepted:
                on_change(name, value)
        except ValueError as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(callback)
