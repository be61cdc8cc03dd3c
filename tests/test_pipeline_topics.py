"""The three node executables, as separate processes, exchange real messages.

Each topic of SPEC.md's table is checked for messages that carry what the
table says, and the check is shown to fail when one node is not started.
"""

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ros_harness import CONFIG_DIR
from sernn_ident.weight_snapshot import decode_snapshot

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

SHORT_RUN = {'duration': 1.0, 'mode': 'lockstep'}


def start_nodes(launch, names):
    processes = {}
    for name in names:
        package, executable = NODES[name]
        params = SHORT_RUN if name == 'puma_sim' else None
        processes[name] = launch(package, executable,
                                 params_file=CONFIG_DIR / f'{name}.yaml', params=params)
    return processes


def test_messages_flow_on_every_topic(launch, test_node):
    collectors = {topic: test_node.collect(topic, msg_type)
                  for topic, (msg_type, _) in TOPICS.items()}
    diagnostics = test_node.collect('/diagnostics', DiagnosticArray)
    start_nodes(launch, NODES)
    for topic, collector in collectors.items():
        collector.wait_for_count(20, timeout=60.0, what=f'messages on {topic}')

    joint_states = collectors['/joint_states'].messages
    assert len(joint_states[0].velocity) == 3 and len(joint_states[0].effort) == 3
    snapshot = decode_snapshot(collectors['/sernn/weights'].messages[-1])
    assert {'A', 'B', 'C', 'E_o'} <= set(snapshot.matrices)
    stamps = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in joint_states}
    assert snapshot.stamp_ns in stamps or snapshot.stamp_ns > max(stamps)
    assert len(collectors['/effort_controller/commands'].messages[-1].data) == 3
    diagnostics.wait_for_count(1, timeout=30.0, what='/diagnostics')
    senders = {status.name.split(':')[0] for m in diagnostics.messages for m_status in [m]
               for status in m_status.status}
    assert senders, 'diagnostics without status'


@pytest.mark.parametrize('missing', list(NODES))
def test_topics_of_a_missing_node_stay_silent(launch, test_node, missing):
    """With one node not started, its topics carry nothing (the check above would fail)."""
    collectors = {topic: test_node.collect(topic, msg_type)
                  for topic, (msg_type, owner) in TOPICS.items()}
    start_nodes(launch, [n for n in NODES if n != missing])
    silent = [t for t, (_, owner) in TOPICS.items() if owner == missing]
    talking = [t for t, (_, owner) in TOPICS.items() if owner != missing]
    if missing != 'puma_sim':
        # The sim publishes state 0 whatever else runs.
        collectors['/joint_states'].wait_for_count(1, timeout=60.0)
    with pytest.raises(TimeoutError):
        collectors[silent[0]].wait_for_count(1, timeout=3.0)
    assert all(len(collectors[t]) == 0 for t in silent), silent
    del talking
