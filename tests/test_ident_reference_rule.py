"""When the identifier waits for y_des(k) (averaged forgetting signal, eq. 7.6), and when not.

Rule (``sernn_ident.node``): sample k waits for the reference stamped k only
while it can still come; once a newer reference has arrived it will not (one
controller publishes them in stamp order), so the sample is updated without
y_des at once (counted ``missing_references``).  Before: the first sample of
an identifier whose controller had started on a later sample waited
``reference_timeout`` (5 s) for a reference that never came.  Here
``reference_timeout`` is an hour: the old rule gives no snapshot in this
test's time.
"""

import json

from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from loq_controller.node import LOCKSTEP_QOS, REFERENCE_QOS
from ros_harness import CONFIG_DIR, wait_for
from sernn_node_common.stamps import ns_to_stamp
from sernn_node_common.weight_snapshot import decode_snapshot

NAMES = ['joint_1', 'joint_2', 'joint_3']


def state(stamp_ns, velocity):
    msg = JointState(name=NAMES, velocity=list(velocity), effort=[0.0, 0.0, 0.0])
    msg.header.stamp = ns_to_stamp(stamp_ns)
    return msg


def reference(stamp_ns, velocity):
    msg = JointState(name=NAMES, position=[0.0] * 3, velocity=list(velocity))
    msg.header.stamp = ns_to_stamp(stamp_ns)
    return msg


def test_no_wait_for_a_reference_that_a_newer_one_shows_will_not_come(
        launch, test_node, tmp_path):
    stats = tmp_path / 'sernn_ident.json'
    weights = test_node.collect('/sernn/weights', Float64MultiArray, depth=100)
    references = test_node.node.create_publisher(
        JointState, '/loq_controller/reference', REFERENCE_QOS)
    states = test_node.node.create_publisher(JointState, '/joint_states', LOCKSTEP_QOS)
    ident = launch('sernn_ident', 'sernn_ident', params_file=CONFIG_DIR / 'sernn_ident.yaml',
                   params={'reference_timeout': 3600.0, 'statistics_file': str(stats),
                           'preset': 'thesis_proposed'})
    references.publish(reference(0, [0.1, 0.2, 0.3]))      # a controller's reference(0)
    test_node.wait_for_match(weights, timeout=60.0)
    # the identifier takes states once its reference subscription is matched
    test_node.wait_for_publisher_match(states, timeout=60.0)

    def snapshot_stamps():
        return [decode_snapshot(m).stamp_ns for m in weights.messages]
    # Its first state is sample 50 (the controller started there: its reference(51) follows)
    states.publish(state(500_000_000, [0.5, 0.5, 0.5]))
    references.publish(reference(510_000_000, [0.1, 0.2, 0.3]))
    wait_for(lambda: 500_000_000 in snapshot_stamps(), timeout=60.0,
             what='the snapshot of sample 50 (no reference stamped 0.5 s will come)')
    # sample 51 has its reference: used
    states.publish(state(510_000_000, [0.4, 0.5, 0.6]))
    wait_for(lambda: 510_000_000 in snapshot_stamps(), timeout=60.0,
             what='the snapshot of sample 51')
    assert ident.stop() == 0, ident.output()
    counts = json.loads(stats.read_text())
    assert counts['samples'] == 2
    assert counts['missing_references'] == 1, counts
