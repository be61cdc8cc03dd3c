"""sernn_ident and loq_controller on bad input: nothing crashes, nothing is silently used.

Each node runs alone as a real process; the test node plays the other side.
"""

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from loq_controller.controller import ControllerConfig, LoqController
from loq_controller.references import Reference
from ros_harness import CONFIG_DIR, wait_for
from sernn_node_common.weight_snapshot import decode_snapshot, encode_snapshot

TS_NS = 10_000_000


def state(k, velocity, effort=(0.0, 0.0, 0.0)):
    msg = JointState(name=['joint_1', 'joint_2', 'joint_3'], velocity=list(velocity),
                     effort=list(effort))
    msg.header.stamp = Time(sec=(k * TS_NS) // 10**9, nanosec=(k * TS_NS) % 10**9)
    return msg


class SimClock:
    """Publishes /clock; each ``tick()`` advances sim time by one second."""

    def __init__(self, test_node):
        self.publisher = test_node.publisher('/clock', Clock)
        self.seconds = 0

    def tick(self):
        self.seconds += 1
        self.publisher.publish(Clock(clock=Time(sec=self.seconds)))
        return True


def reported(collector, clock, name, key, value):
    """Predicate: the node's last diagnostics say ``key == value`` (advancing the clock)."""
    def check():
        clock.tick()       # diagnostics are on the node clock (sim time)
        return (diagnostic_values(collector, name) or {}).get(key) == value
    return check


def diagnostic_values(collector, name):
    for array in reversed(collector.messages):
        for status in array.status:
            if status.name.startswith(name):
                return {kv.key: kv.value for kv in status.values}
    return None


def test_identifier_skips_bad_measurements_keeps_weights_and_reports(launch, test_node):
    weights = test_node.collect('/sernn/weights', Float64MultiArray)
    diagnostics = test_node.collect('/diagnostics', DiagnosticArray)
    publisher = test_node.publisher('/joint_states', JointState)
    clock = SimClock(test_node)
    # unscaled: with the default scaling auto the weights stay as they are through the
    # scaling's warm-up, and the update after the rejected samples would not show
    ident = launch('sernn_ident', 'sernn_ident', params_file=CONFIG_DIR / 'sernn_ident.yaml',
                   params={'diagnostics_period': 0.01, 'scaling': 'none'})
    test_node.wait_for_publisher_match(publisher, timeout=30.0)
    test_node.wait_for_match(weights, timeout=30.0)
    good = [state(k, [0.1 * k, -0.05 * k, 0.02]) for k in range(3)]
    bad = [state(3, [np.nan, 0.0, 0.0]),            # non-finite
           state(4, [0.0, 0.0]),                     # wrong size
           state(5, [1e6, 0.0, 0.0]),                # beyond max_abs_velocity
           state(6, [0.0, 0.0, 0.0], [0.0, np.inf, 0.0])]
    for msg in good:
        publisher.publish(msg)
        weights.wait_for_count(msg.header.stamp.nanosec // TS_NS + 1, timeout=10.0)
    before = decode_snapshot(weights.messages[-1])
    for msg in bad:
        publisher.publish(msg)
    publisher.publish(state(7, [0.3, -0.1, 0.02]))
    weights.wait_for_count(8, timeout=10.0)
    # Each rejected sample still gets a snapshot (nothing waits for it): the kept
    # weights, flagged; the next update is computed from sample 7.
    snapshots = [decode_snapshot(m) for m in weights.messages]
    assert [s.stamp_ns for s in snapshots] == [k * TS_NS for k in range(8)]
    for flagged in snapshots[3:7]:
        assert flagged['measurement_rejected'].ravel().tolist() == [1.0]
        for name in ('A', 'B', 'C'):
            np.testing.assert_array_equal(flagged[name], before[name])
    after = snapshots[7]
    assert 'measurement_rejected' not in after.matrices
    assert not np.array_equal(after['A'], before['A'])
    for key, count in (('rejected_measurements', '4'),
                       ('rejected_measurements.non_finite', '2'),
                       ('rejected_measurements.size_velocity', '1'),
                       ('rejected_measurements.bound_velocity', '1'),
                       ('flagged_snapshots', '4')):
        wait_for(reported(diagnostics, clock, 'sernn_ident', key, count),
                 timeout=15.0, interval=0.05, what=f'{key} = {count} reported')
    assert ident.running()


def test_controller_waits_for_the_snapshot_of_its_own_sample(launch, test_node):
    """A snapshot from another sample is not used; the matching one is, exactly."""
    commands = test_node.collect('/effort_controller/commands', Float64MultiArray)
    diagnostics = test_node.collect('/diagnostics', DiagnosticArray)
    states = test_node.publisher('/joint_states', JointState)
    snapshots = test_node.publisher('/sernn/weights', Float64MultiArray)
    clock = SimClock(test_node)
    controller = launch('loq_controller', 'loq_controller',
                        params_file=CONFIG_DIR / 'loq_controller.yaml',
                        params={'snapshot_timeout': 30.0})
    for publisher in (states, snapshots):
        test_node.wait_for_publisher_match(publisher, timeout=30.0)
    test_node.wait_for_match(commands, timeout=30.0)
    test_node.wait_for_match(diagnostics, timeout=30.0)

    rng = np.random.default_rng(5)
    A, B, C = np.eye(3) * 0.9, np.eye(3) * 0.01 + 0.001 * rng.standard_normal((3, 3)), np.zeros(
        (3, 3))
    E_o = np.array([0.01, -0.02, 0.0])
    y0 = np.array([0.05, -0.02, 0.01])
    states.publish(state(0, y0))
    # a snapshot of sample 5 (wrong) and a malformed one: neither may be used for sample 0
    snapshots.publish(encode_snapshot(5, 5 * TS_NS, {'A': A, 'B': B, 'C': C, 'E_o': E_o}))
    bad = encode_snapshot(0, 0, {'A': A, 'B': B, 'C': C, 'E_o': E_o})
    bad.data = list(bad.data)[:-1]
    snapshots.publish(bad)
    # Both snapshots were taken (the malformed one, sent last, is reported) and still
    # no command: the controller waits for the snapshot stamped like state 0.
    wait_for(reported(diagnostics, clock, 'loq_controller', 'rejected_snapshots.layout', '1'),
             timeout=15.0, interval=0.05, what='the malformed snapshot reported')
    assert len(commands) == 0
    snapshots.publish(encode_snapshot(0, 0, {'A': A, 'B': B, 'C': C, 'E_o': E_o}))
    command = np.array(commands.wait_for_count(1, timeout=10.0)[0].data)

    import yaml
    params = yaml.safe_load((CONFIG_DIR / 'loq_controller.yaml').read_text())
    params = params['/**']['ros__parameters']
    names = set(ControllerConfig.__dataclass_fields__)
    config = ControllerConfig.from_dict({k: v for k, v in params.items() if k in names},
                                        preset=params['preset'])
    hold = Reference.from_dict({'joints': [{'profile': 'hold'}] * 3}, config.q0)
    expected = LoqController(config, hold).compute(
        0, y0, {'A': A, 'B': B, 'C': C, 'E_o': E_o})
    np.testing.assert_array_equal(command, expected)

    states.publish(state(1, [np.nan, 0.0, 0.0]))     # rejected, no command for it
    wait_for(reported(diagnostics, clock, 'loq_controller', 'rejected_states.non_finite', '1'),
             timeout=15.0, interval=0.05, what='the non-finite state reported')
    assert len(commands) == 1
    assert controller.running()
