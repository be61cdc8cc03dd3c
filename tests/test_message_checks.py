"""The one validation of incoming messages (sernn_node_common.message_checks), without ROS.

Each case is a message a wrong check would let through (or reject): the
cause named is the one the nodes count in /diagnostics.
"""

import numpy as np
import pytest
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from sernn_node_common.command import command_header, encode_command
from sernn_node_common.message_checks import (StampOrder, command_problem, joint_state_problem,
                                              snapshot_problem)
from sernn_node_common.weight_snapshot import encode_snapshot

NAMES = ['joint_1', 'joint_2', 'joint_3']
BOUNDS = {'velocity': 50.0, 'effort': 100.0, 'position': None}


def state(velocity=(0.1, 0.2, 0.3), effort=(1.0, 2.0, 3.0), names=NAMES, position=()):
    return JointState(name=list(names), velocity=list(velocity), effort=list(effort),
                      position=list(position))


@pytest.mark.parametrize('msg, cause', [
    (state(), None),
    (state(position=(0.0, 0.0, 0.0)), None),
    (state(names=NAMES[::-1]), 'joint_names'),
    (state(names=[]), 'joint_names'),
    (state(velocity=(0.1, 0.2)), 'size_velocity'),
    (state(velocity=()), 'size_velocity'),
    (state(effort=(1.0,)), 'size_effort'),
    (state(effort=()), 'size_effort'),                  # required here
    (state(position=(0.0,)), 'size_position'),          # optional, but then one per joint
    (state(velocity=(np.nan, 0.0, 0.0)), 'non_finite'),
    (state(effort=(0.0, -np.inf, 0.0)), 'non_finite'),
    (state(velocity=(50.0, -50.0, 0.0)), None),          # on the bound
    (state(velocity=(50.001, 0.0, 0.0)), 'bound_velocity'),
    (state(effort=(0.0, -100.5, 0.0)), 'bound_effort'),
])
def test_joint_state_causes(msg, cause):
    assert joint_state_problem(msg, NAMES, BOUNDS, required=('velocity', 'effort')) == cause


def test_command_causes_and_header_round_trip():
    limit = [97.6, 186.4, 89.4]
    assert command_problem([1.0, 2.0, 3.0], 3, limit, 10.0) is None
    assert command_problem([976.0, 0.0, 0.0], 3, limit, 10.0) is None    # 10 x limit
    assert command_problem([976.1, 0.0, 0.0], 3, limit, 10.0) == 'bound'
    assert command_problem([1.0, 2.0], 3, limit, 10.0) == 'size'
    assert command_problem([1.0, np.nan, 2.0], 3, limit, 10.0) == 'non_finite'
    msg = encode_command([1.0, 2.0, 3.0], 123_450_000_000, 'loq_controller/1-2')
    assert list(msg.data) == [1.0, 2.0, 3.0] and msg.layout.data_offset == 0
    assert command_header(msg) == (123_450_000_000, 'loq_controller/1-2')
    assert command_header(Float64MultiArray(data=[1.0, 2.0, 3.0])) == (None, None)
    bad = encode_command([1.0], 5, 's')
    bad.layout.dim[1].label = 'stamp_ns=-5'
    assert command_header(bad) == (None, 's')


def _snapshot(**shapes):
    blocks = {'A': (3, 3), 'B': (3, 3), 'C': (3, 3), 'E_o': (3,)}
    blocks.update(shapes)
    return encode_snapshot(4, 40_000_000, {k: np.full(v, 0.5) for k, v in blocks.items()
                                           if v is not None})


@pytest.mark.parametrize('msg, cause', [
    (_snapshot(), None),
    (_snapshot(A=(2, 2)), 'block_shape'),
    (_snapshot(B=(3, 2)), 'block_shape'),
    (_snapshot(E_o=(5,)), 'block_shape'),
    (_snapshot(C=None), 'missing_block'),
    (_snapshot(y_offset=(3,), y_scale=(3,), u_offset=(3,), u_scale=(3,)), None),
    (_snapshot(y_offset=(3,), y_scale=(3,), u_offset=(3,), u_scale=(2,)), 'block_shape'),
    (_snapshot(y_offset=(3,)), 'missing_block'),
])
def test_snapshot_causes(msg, cause):
    snapshot, problem = snapshot_problem(msg, 3, 3)
    assert problem == cause
    assert (snapshot is None) == (cause is not None)


def test_snapshot_duplicate_block_layout_and_bounds():
    msg = _snapshot()
    msg.layout.dim.append(MultiArrayDimension(label='A', size=3, stride=9))
    msg.data = list(msg.data) + [0.0] * 9
    assert snapshot_problem(msg, 3, 3) == (None, 'duplicate_block')
    short = _snapshot()
    short.data = list(short.data)[:-1]
    assert snapshot_problem(short, 3, 3) == (None, 'layout')
    assert snapshot_problem(_snapshot(), 3, 3, weight_bound=0.4) == (None, 'bound_weights')
    zero_scale = encode_snapshot(0, 0, {'A': np.eye(3), 'B': np.eye(3), 'C': np.eye(3),
                                        'E_o': np.zeros(3), 'y_offset': np.zeros(3),
                                        'y_scale': [1.0, 0.0, 1.0], 'u_offset': np.zeros(3),
                                        'u_scale': np.ones(3)})
    assert snapshot_problem(zero_scale, 3, 3) == (None, 'bound_scales')


def test_stamp_rules():
    ms = 1_000_000
    order = StampOrder(future_ns=1000 * ms, quiet_ns=1000 * ms)
    assert order.classify(5 * 10 * ms, 0) == 'first'     # joining a running loop
    order.accept(50 * ms, 0)
    assert order.classify(50 * ms, 1 * ms) == 'duplicate'
    assert order.classify(60 * ms, 1 * ms) == 'next'
    assert order.classify(1050 * ms, 1 * ms) == 'next'    # exactly the window
    assert order.classify(1051 * ms, 1 * ms) == 'future'
    assert order.classify(40 * ms, 1 * ms) == 'old'
    assert order.classify(0, 999 * ms) == 'old'           # stamp 0 inside a running stream
    assert order.classify(0, 1000 * ms) == 'restart'      # after a quiet second
    assert order.classify(10**12, 10**12) == 'future'     # never a restart forward
