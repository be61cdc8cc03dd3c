"""The three node executables, as separate processes, exchange real messages.

Each topic of the README's table ("Topics") is checked for messages that carry what the
table says, and the check is shown to fail when one node is not started.
"""

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ros_harness import CONFIG_DIR, wait_for
from sernn_node_common.weight_snapshot import decode_snapshot

NODES = {
    'puma_sim': ('puma_sim', 'puma_sim'),
    'sernn_ident': ('sernn_ident', 'sernn_ident'),
    'loq_controller': ('loq_controller', 'loq_controller'),
}

# topic -> (type, the node that publishes it)
TOPICS = {
    '/joint_states': (JointState, 'puma_sim'),
    '/puma/ground_truth': (JointState, 'puma_sim'),
    '/clock': (Clock, 'puma_sim'),
    '/effort_controller/commands': (Float64MultiArray, 'loq_controller'),
    '/sernn/weights': (Float64MultiArray, 'sernn_ident'),
    '/sernn/prediction': (JointState, 'sernn_ident'),
    '/loq_controller/reference': (JointState, 'loq_controller'),
}

# The sim starts once ident, controller and this test node receive its state.


def start_nodes(launch, names, running=()):
    """Start ``names``; the sim waits until every subscriber of its state is matched
    (this test's, and those of ``names`` and of the ``running`` nodes)."""
    state_readers = 1 + sum(name in names or name in running
                            for name in ('sernn_ident', 'loq_controller'))
    processes = {}
    for name in names:
        package, executable = NODES[name]
        params = None
        if name == 'puma_sim':
            params = {'duration': 3.0, 'mode': 'lockstep',
                      'min_state_subscribers': state_readers}
        processes[name] = launch(package, executable,
                                 params_file=CONFIG_DIR / f'{name}.yaml', params=params)
    return processes


def wait_for_every_topic(collectors, timeout, count=20):
    """Wait for ``count`` messages on each topic; TimeoutError names the first silent one."""
    for topic, collector in collectors.items():
        collector.wait_for_count(count, timeout=timeout, what=f'messages on {topic}')


def test_messages_flow_on_every_topic(launch, test_node):
    collectors = {topic: test_node.collect(topic, msg_type)
                  for topic, (msg_type, _) in TOPICS.items()}
    diagnostics = test_node.collect('/diagnostics', DiagnosticArray)
    # The 3 s run may be over before a late DDS match: the sim starts only once this
    # test's collectors are matched with the identifier's and the controller's publishers.
    others = [n for n in NODES if n != 'puma_sim']
    start_nodes(launch, others)
    for topic, (_, owner) in TOPICS.items():
        if owner != 'puma_sim':
            test_node.wait_for_match(collectors[topic], timeout=30.0)
    start_nodes(launch, ['puma_sim'], running=others)
    wait_for_every_topic(collectors, timeout=60.0)

    joint_states = collectors['/joint_states'].messages
    assert len(joint_states[0].velocity) == 3 and len(joint_states[0].effort) == 3
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in joint_states]
    # in order, none missing; a state may come twice: the sim resends state k while
    # u(k) is missing for 0.5 s (README "Timing"), which a loaded machine can cause
    distinct = sorted(set(stamps))
    assert stamps == sorted(stamps), 'states must arrive in order'
    assert np.all(np.diff(distinct) == 10_000_000), 'no state may be missing'
    # Every snapshot belongs to a state the sim published, with all of A, B, C, E_o.
    for msg in collectors['/sernn/weights'].messages[:20]:
        snapshot = decode_snapshot(msg)
        assert snapshot.stamp_ns in stamps
        assert {'A', 'B', 'C', 'E_o'} <= set(snapshot.matrices)
    assert all(len(m.data) == 3 for m in collectors['/effort_controller/commands'].messages)

    def senders():
        return {s.name.split(':')[0] for m in diagnostics.messages for s in m.status}
    wait_for(lambda: set(NODES) <= senders(), timeout=30.0,
             what='/diagnostics from each of the three nodes')


@pytest.mark.parametrize('missing', list(NODES))
def test_the_check_fails_when_a_node_is_missing(launch, test_node, missing):
    """Without one node, waiting for every topic times out on one of that node's topics."""
    collectors = {topic: test_node.collect(topic, msg_type)
                  for topic, (msg_type, _) in TOPICS.items()}
    start_nodes(launch, [n for n in NODES if n != missing])
    with pytest.raises(TimeoutError) as error:
        wait_for_every_topic(collectors, timeout=8.0)
    silent = {topic for topic, c in collectors.items() if len(c) == 0}
    own = {topic for topic, (_, owner) in TOPICS.items() if owner == missing}
    assert own <= silent, f'topics of {missing} carried messages: {own - silent}'
    assert 'messages on /' in str(error.value)
