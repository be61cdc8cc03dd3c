"""The /sernn/weights encoding: round trip, layout, and rejection of bad messages."""

import numpy as np
import pytest
from std_msgs.msg import Float64MultiArray

from sernn_node_common.weight_snapshot import (HEADER_SIZE, SnapshotError, decode_snapshot,
                                               encode_snapshot)


def test_round_trip_keeps_every_matrix_and_the_stamp(rng):
    matrices = {'A': rng.normal(size=(3, 3)), 'B': rng.normal(size=(2, 3)),
                'C': rng.normal(size=(3, 3)), 'E_o': rng.normal(size=3)}
    stamp_ns = 12_345_678_901_234
    msg = encode_snapshot(4242, stamp_ns, matrices)
    snap = decode_snapshot(msg)
    assert snap.sample == 4242
    assert snap.stamp_ns == stamp_ns
    assert list(snap.matrices) == ['A', 'B', 'C', 'E_o']
    for name, value in matrices.items():
        np.testing.assert_array_equal(snap[name].ravel(), np.ravel(value))
    assert snap['B'].shape == (2, 3)
    assert snap['E_o'].shape == (3, 1)


def test_layout_is_documented_form(rng):
    msg = encode_snapshot(7, 70_000_000, {'A': np.arange(6.0).reshape(2, 3)})
    assert msg.layout.data_offset == HEADER_SIZE
    assert [(d.label, d.size, d.stride) for d in msg.layout.dim] == [('A', 2, 6)]
    # Header: sample, sec, nanosec; then row-major A.
    assert list(msg.data) == [7.0, 0.0, 70_000_000.0, 0, 1, 2, 3, 4, 5]


def test_non_finite_matrix_is_refused_at_encoding():
    with pytest.raises(SnapshotError, match="'A' is not finite"):
        encode_snapshot(1, 0, {'A': np.array([[np.nan]])})


@pytest.mark.parametrize('mutate, message', [
    (lambda m: setattr(m.layout, 'data_offset', 0), 'data_offset'),
    (lambda m: m.data.pop(), 'layout describes'),
    (lambda m: m.data.__setitem__(4, float('inf')), 'non-finite'),
    (lambda m: m.data.__setitem__(0, -1.0), 'non-negative integer'),
], ids=['offset', 'length', 'non-finite', 'sample'])
def test_malformed_messages_are_rejected(mutate, message):
    msg = encode_snapshot(3, 0, {'A': np.eye(2)})
    msg.data = list(msg.data)
    mutate(msg)
    with pytest.raises(SnapshotError, match=message):
        decode_snapshot(msg)


def test_empty_message_is_rejected():
    with pytest.raises(SnapshotError):
        decode_snapshot(Float64MultiArray())
