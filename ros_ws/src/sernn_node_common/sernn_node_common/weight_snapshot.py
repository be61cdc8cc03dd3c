"""The ``/sernn/weights`` snapshot: encoding and decoding, in one place.

A snapshot is every matrix of one identifier update, published as a
``std_msgs/Float64MultiArray`` (standard interfaces have no stamped matrix
type).  Layout::

    data[0:3]      header, skipped by consumers that honour data_offset:
                   [sample k, stamp.sec, stamp.nanosec]
                   k is the sample whose measurement y(k) produced this update;
                   the stamp is that sample's /joint_states header stamp.
    layout.data_offset = 3
    then one block per matrix, in the order of layout.dim:
        dim[i].label  = the matrix's thesis name ('A', 'B', 'C', 'E_o', ...)
        dim[i].size   = its number of rows
        dim[i].stride = its number of elements (rows * cols)
        elements row-major (C order).

For the single-layer SERNN of eq. 7.2 the blocks are ``A`` (P x P),
``B`` (M x P), ``C`` (P x P) (output neuron j's weights are column j of
``[A; B; C]``) and ``E_o`` (P x 1), the a priori prediction error E_o(k).
The identifier adds, per layer, ``forgetting_<layer>`` (the forgetting
factors gamma_j) and ``covariance_trace_<layer>`` (trace P_j) as column
blocks, for logging; consumers look blocks up by label and ignore the rest.

Optional signal-scaling blocks (:mod:`sernn_ident.scaling`; only when the
identifier scales its signals, absent with ``scaling: none`` and during the
``auto`` warm-up): ``y_offset``,
``y_scale`` (P x 1) and ``u_offset``, ``u_scale`` (M x 1). Then ``A``, ``B``,
``C`` act on the scaled signals ``y_s = (y - y_offset) / y_scale``,
``u_s = (u - u_offset) / u_scale``, ``E_s = E_o / y_scale``, while ``E_o``
stays in the user's units. Read them with
:func:`sernn_ident.scaling.snapshot_scales`.

Optional tapped-delay blocks (identifier ``order_u`` or ``order_y`` above 1;
absent with order 1): ``input_orders`` (2 x 1, ``[n_u, n_y]``) and
``delayed_input`` (the delayed part d(k) of the next prediction's input, in
the network's units); ``B`` then has ``M n_u + P (n_y - 1)`` rows, the first
M for the current input. The layout is defined once, in
:mod:`sernn_ident.scaling` (read with :func:`sernn_ident.scaling.snapshot_taps`).
All integers in the header are exact in float64 (below 2**53).
"""

import array
from dataclasses import dataclass, field

import numpy as np
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

HEADER_SIZE = 3


class SnapshotError(ValueError):
    """A message on the weights topic that does not follow the layout."""


@dataclass
class WeightSnapshot:
    """Decoded snapshot: the source sample, its stamp and the matrices by name."""

    sample: int
    stamp_ns: int
    matrices: dict = field(default_factory=dict)

    def __getitem__(self, name):
        return self.matrices[name]


def encode_snapshot(sample, stamp_ns, matrices):
    """Encode ``matrices`` (name -> array, 1-D arrays as columns) computed at ``sample``.

    Parameters
    ----------
    sample : int
        Sample index k of the measurement the update used (>= 0).
    stamp_ns : int
        That measurement's header stamp in nanoseconds (sim time).
    matrices : dict[str, numpy.ndarray]
        In publication order.  Each must be finite.
    """
    if sample < 0:
        raise SnapshotError(f'sample must be >= 0, got {sample}')
    msg = Float64MultiArray()
    msg.layout.data_offset = HEADER_SIZE
    sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
    blocks = [np.array([float(sample), float(sec), float(nanosec)])]
    for name, value in matrices.items():
        value = np.asarray(value, dtype=float)
        if value.ndim == 1:
            value = value.reshape(-1, 1)
        if value.ndim != 2:
            raise SnapshotError(f'matrix {name!r} must be 1-D or 2-D, got shape {value.shape}')
        if not np.all(np.isfinite(value)):
            raise SnapshotError(f'matrix {name!r} is not finite')
        rows, cols = value.shape
        msg.layout.dim.append(
            MultiArrayDimension(label=name, size=rows, stride=rows * cols))
        blocks.append(value.ravel())
    # array('d'): the message takes it as it is (a list is type-checked value by value)
    msg.data = array.array('d', np.concatenate(blocks).tobytes())
    return msg


def decode_snapshot(msg):
    """Decode a ``Float64MultiArray`` written by :func:`encode_snapshot`.

    Raises
    ------
    SnapshotError
        if the layout, the length or the values do not match.
    """
    if msg.layout.data_offset != HEADER_SIZE:
        raise SnapshotError(
            f'data_offset must be {HEADER_SIZE}, got {msg.layout.data_offset}')
    data = np.asarray(msg.data, dtype=float)
    expected = HEADER_SIZE + sum(d.stride for d in msg.layout.dim)
    if data.size != expected:
        raise SnapshotError(f'layout describes {expected} values, message has {data.size}')
    if not np.isfinite(data).all():
        raise SnapshotError('snapshot contains non-finite values')
    sample, sec, nanosec = data[:HEADER_SIZE]
    if sample < 0 or sample != int(sample):
        raise SnapshotError(f'header sample must be a non-negative integer, got {sample}')
    matrices = {}
    offset = HEADER_SIZE
    for dim in msg.layout.dim:
        if dim.size == 0 or dim.stride % dim.size:
            raise SnapshotError(
                f'block {dim.label!r}: stride {dim.stride} is not a multiple of size {dim.size}')
        block = data[offset:offset + dim.stride].reshape(dim.size, dim.stride // dim.size)
        matrices[dim.label] = block
        offset += dim.stride
    return WeightSnapshot(int(sample), int(sec) * 1_000_000_000 + int(nanosec), matrices)
