"""Validation of every incoming message against the configured joint set, in one place.

Plain Python and numpy (no rclpy): each ``*_problem`` function returns None
for a message a node may use, else the *cause* (a short key such as
``'joint_names'``, ``'size_velocity'``, ``'non_finite'``,
``'bound_velocity'``), which the node counts in :class:`Rejections` and
reports in ``/diagnostics`` as ``rejected_<input>.<cause>``.  Nothing of a
message touches a node's state before its check passed, and no node sizes
itself from a message: the joint set (names, hence n) is a parameter.

Stamps are judged by :class:`StampOrder` (one rule set for states at the
identifier and the controller, commands at the simulator): see its
docstring for the rules of duplicate, old, future and restarted stamps, and
docs/wire_protocol.md for the whole protocol.
"""

import numpy as np

from .weight_snapshot import SnapshotError, decode_snapshot

#: Relative slack on a bound that the sender itself enforces (saturated torques).
BOUND_SLACK = 1e-9
#: A stream with no accepted message for this many wall seconds may restart (StampOrder).
QUIET_S = 1.0
#: A stamp more than this many seconds (sim time) after the last accepted is 'future'.
FUTURE_WINDOW_S = 1.0
#: Lockstep: a state waiting for its command is published again this often [wall s].
RESEND_PERIOD_S = 0.5
#: A command above this times the torque limit is implausible (rejected, not saturated).
PLAUSIBLE_TORQUE_RATIO = 10.0
#: Realtime: a command answering a state older than this many samples is 'old'.
MAX_LATE_SAMPLES = 10


class Rejections:
    """Counts of rejected messages per ``(input, cause)``; ``as_values()`` for diagnostics."""

    def __init__(self):
        self.counts = {}

    def reject(self, what, cause):
        """Count one rejected ``what`` (e.g. ``'states'``) for ``cause``; return the key."""
        key = f'rejected_{what}.{cause}'
        self.counts[key] = self.counts.get(key, 0) + 1
        return key

    def total(self, what=None):
        """All rejections, or those of one input."""
        prefix = f'rejected_{what}.' if what else 'rejected_'
        return sum(v for k, v in self.counts.items() if k.startswith(prefix))

    def as_values(self):
        """``{key: count}`` sorted by key (diagnostic key-values)."""
        return dict(sorted(self.counts.items()))


def _array(values):
    try:
        return np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return None


def joint_state_problem(msg, joint_names, bounds, required=('velocity',)):
    """Cause why a ``sensor_msgs/JointState`` is unusable, or None.

    Parameters
    ----------
    joint_names : list of str
        The configured joint set: ``msg.name`` must equal it (same order).
    bounds : dict
        ``{field: bound}`` for ``velocity``, ``position``, ``effort``: each
        value must satisfy ``|x| <= bound`` (None: finite only).
    required : tuple
        Fields that must hold one value per joint; the other fields of
        ``bounds`` must be empty or hold one value per joint.
    """
    n = len(joint_names)
    if list(msg.name) != list(joint_names):
        return 'joint_names'
    for field in ('velocity', 'position', 'effort'):
        values = _array(getattr(msg, field))
        if values is None:
            return f'size_{field}'
        if values.size == 0 and field not in required:
            continue
        if values.size != n:
            return f'size_{field}'
        if not np.isfinite(values).all():
            return 'non_finite'
        bound = bounds.get(field)
        if bound is not None and np.abs(values).max() > bound * (1 + BOUND_SLACK):
            return f'bound_{field}'
    return None


def command_problem(data, n, torque_limit, plausible_ratio):
    """Cause why command torques ``data`` are unusable, or None.

    ``|u_j| > plausible_ratio * torque_limit_j`` is implausible (rejected);
    below that the simulator saturates to the limit as an actuator does.
    """
    values = _array(data)
    if values is None or values.size != n:
        return 'size'
    if not np.isfinite(values).all():
        return 'non_finite'
    if (np.abs(values) > plausible_ratio * np.asarray(torque_limit, dtype=float)).any():
        return 'bound'
    return None


#: Blocks a controller needs, with their shapes for P outputs and M inputs (eq. 7.2).
REQUIRED_BLOCKS = {'A': ('P', 'P'), 'B': ('M', 'P'), 'C': ('P', 'P'), 'E_o': ('P', 1)}


def snapshot_problem(msg, n_outputs, n_inputs, weight_bound=None):
    """``(snapshot, None)`` for a usable ``/sernn/weights`` message, else ``(None, cause)``.

    Checks the layout (:func:`decode_snapshot`), duplicate block labels, the
    required blocks and their dimensions for ``n_outputs`` = P and
    ``n_inputs`` = M (:data:`REQUIRED_BLOCKS`; B with the rows of the
    optional tapped-delay blocks, :func:`taps_problem`), the optional scaling
    blocks (:func:`scales_problem`), and
    ``|w| <= weight_bound`` on A, B, C when given.
    """
    labels = [dim.label for dim in msg.layout.dim]
    if len(set(labels)) != len(labels):
        return None, 'duplicate_block'
    try:
        snapshot = decode_snapshot(msg)
    except SnapshotError:
        return None, 'layout'
    n_delayed, problem = taps_problem(snapshot.matrices, n_outputs, n_inputs)
    if problem:
        return None, problem
    sizes = {'P': n_outputs, 'M': n_inputs, 1: 1}
    for name, (rows, cols) in REQUIRED_BLOCKS.items():
        if name not in snapshot.matrices:
            return None, 'missing_block'
        # B: M rows for u(k), then the tapped delays' rows (sernn_ident.scaling)
        expected = (sizes[rows] + (n_delayed if name == 'B' else 0), sizes[cols])
        if snapshot[name].shape != expected:
            return None, 'block_shape'
        if weight_bound is not None and name != 'E_o' \
                and np.abs(snapshot[name]).max() > weight_bound:
            return None, 'bound_weights'
    problem = scales_problem(snapshot.matrices, n_outputs, n_inputs)
    return (None, problem) if problem else (snapshot, None)


#: The optional tapped-delay blocks (sernn_ident.scaling), both or none.
TAP_BLOCKS = ('input_orders', 'delayed_input')


def taps_problem(matrices, n_outputs, n_inputs):
    """``(rows of d(k), cause or None)`` of the tapped-delay blocks of a snapshot.

    Both or none (none: 0 rows, order 1); ``input_orders`` a column
    ``[n_u, n_y]`` of integers >= 1; ``delayed_input`` a column of
    ``M (n_u - 1) + P (n_y - 1)`` rows (:func:`sernn_ident.scaling.delayed_size`).
    """
    present = [name for name in TAP_BLOCKS if name in matrices]
    if not present:
        return 0, None
    if len(present) != len(TAP_BLOCKS):
        return 0, 'missing_block'
    orders = np.asarray(matrices['input_orders'], dtype=float)
    if orders.shape != (2, 1):
        return 0, 'block_shape'
    if np.any(orders < 1) or np.any(orders != np.round(orders)):
        return 0, 'bound_orders'
    n_u, n_y = (int(v) for v in orders.ravel())
    rows = n_inputs * (n_u - 1) + n_outputs * (n_y - 1)
    if np.shape(matrices['delayed_input']) != (rows, 1) or rows == 0:
        return 0, 'block_shape'
    return rows, None


#: The optional signal-scaling blocks (sernn_ident.scaling), all or none, with their rows.
SCALE_BLOCKS = {'y_offset': 'P', 'y_scale': 'P', 'u_offset': 'M', 'u_scale': 'M'}


def scales_problem(matrices, n_outputs, n_inputs):
    """Cause why the scaling blocks of a snapshot are unusable, or None.

    All four or none; each one column of P (``y_*``) or M (``u_*``) rows;
    the scales > 0 (offsets and scales are finite: :func:`decode_snapshot`).
    """
    present = [name for name in SCALE_BLOCKS if name in matrices]
    if not present:
        return None
    if len(present) != len(SCALE_BLOCKS):
        return 'missing_block'
    sizes = {'P': n_outputs, 'M': n_inputs}
    for name, rows in SCALE_BLOCKS.items():
        if np.shape(matrices[name]) != (sizes[rows], 1):
            return 'block_shape'
    if not (np.all(matrices['y_scale'] > 0) and np.all(matrices['u_scale'] > 0)):
        return 'bound_scales'
    return None


class StampOrder:
    """The stamp rules of one input stream (integer ns stamps).

    :meth:`classify` returns what a stamp is, relative to the last accepted one:

    ``'first'``   nothing accepted yet: accepted (a node joining a running loop);
    ``'next'``    newer, at most ``future_ns`` ahead: accepted;
    ``'duplicate'`` equal to the last accepted: not used again (counted);
    ``'old'``     older than the last accepted: rejected (counted);
    ``'future'``  more than ``future_ns`` ahead: rejected (counted);
    ``'restart'`` older than the last accepted while the stream has been quiet
                  for ``quiet_ns`` (no accepted stamp for that long, by the
                  caller's wall clock): the source restarted (a sim again at
                  stamp 0), or the first stamp was a stray future one;
                  accepted as a new start (counted).  A stray message inside
                  a running stream is never taken for a restart, nor is a
                  future stamp ever.

    :meth:`accept` records an accepted stamp and its wall time.
    """

    def __init__(self, future_ns, quiet_ns):
        self.future_ns = int(future_ns)
        self.quiet_ns = int(quiet_ns)
        self.last = None
        self.last_wall = None

    def classify(self, stamp_ns, wall_ns):
        """One of 'first', 'next', 'duplicate', 'old', 'future', 'restart'."""
        if self.last is None:
            return 'first'
        if stamp_ns == self.last:
            return 'duplicate'
        if self.last < stamp_ns <= self.last + self.future_ns:
            return 'next'
        if stamp_ns > self.last:
            return 'future'
        return 'restart' if wall_ns - self.last_wall >= self.quiet_ns else 'old'

    def accept(self, stamp_ns, wall_ns):
        """Record ``stamp_ns`` as the last accepted stamp, at wall time ``wall_ns``."""
        self.last = int(stamp_ns)
        self.last_wall = int(wall_ns)
