"""A seeded topic-level fuzzer against the running three-node lockstep loop.

While the loop runs, malformed and foreign messages of every kind are
published on every input of the three nodes (``/joint_states``,
``/sernn/weights``, ``/loq_controller/reference``,
``/effort_controller/commands``).  Asserted: no node crashes, every injected
message is counted under its cause in the nodes' counts (the statistics
files, what ``/diagnostics`` reports), the loop finishes, and it is not
steered at all: its torques equal the in-process loop's bit for bit.

``SERNN_FUZZ_ROUNDS`` (default 3) rounds of every case; ``SERNN_TEST_REPEAT``
(default 1) whole runs.
"""

import json
import os

import numpy as np
import pytest
import yaml
from builtin_interfaces.msg import Time
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from loq_controller.node import REFERENCE_QOS
from sernn_experiment.closed_loop import run
from sernn_experiment.node_params import write_node_params
from sernn_experiment.scenario import load_scenario
from sernn_node_common.command import command_header, encode_command
from sernn_node_common.weight_snapshot import encode_snapshot

ROUNDS = int(os.environ.get('SERNN_FUZZ_ROUNDS', '3'))
REPEAT = int(os.environ.get('SERNN_TEST_REPEAT', '1'))
NAMES = ['joint_1', 'joint_2', 'joint_3']


def _time(ns):
    return Time(sec=int(ns) // 10**9, nanosec=int(ns) % 10**9)


def _state(stamp_ns, velocity, effort=(0.0, 0.0, 0.0), names=NAMES):
    msg = JointState(name=list(names), velocity=[float(v) for v in velocity],
                     effort=[float(e) for e in effort])
    msg.header.stamp = _time(stamp_ns)
    return msg


def _snapshot(rng, shapes, stamp_ns):
    return encode_snapshot(0, stamp_ns, {name: rng.standard_normal(shape) * 0.01
                                         for name, shape in shapes})


GOOD_BLOCKS = [('A', (3, 3)), ('B', (3, 3)), ('C', (3, 3)), ('E_o', (3,))]


def state_cases(rng, last, old):
    """(case, message, {node: causes that count it}) on /joint_states."""
    v = rng.uniform(-1, 1, 3)
    both = lambda *causes: {'sernn_ident': causes, 'loq_controller': causes}  # noqa: E731
    stamp_rules = ('old_stamp', 'duplicate')
    return [
        ('state: reversed joint names', _state(old, v, names=NAMES[::-1]), both('joint_names')),
        ('state: foreign 2-joint arm', _state(old, v[:2], v[:2], names=NAMES[:2]),
         both('joint_names')),
        ('state: 2 velocities', _state(old, v[:2]), both('size_velocity')),
        ('state: NaN velocity', _state(old, [np.nan, *v[1:]]), both('non_finite')),
        ('state: inf effort', _state(old, v, [0.0, np.inf, 0.0]), both('non_finite')),
        ('state: 1e6 rad/s', _state(old, [1e6, *v[1:]]), both('bound_velocity')),
        ('state: old stamp', _state(old, v), both(*stamp_rules)),
        ('state: restarted-source stamp 0', _state(0, v), both(*stamp_rules)),
        ('state: far-future stamp', _state(last + 10**11, v), both('future_stamp')),
        ('state: duplicate of the latest', _state(last, v), both(*stamp_rules)),
    ]


def snapshot_cases(rng, old):
    """(case, message, {node: causes}) on /sernn/weights."""
    offset = _snapshot(rng, GOOD_BLOCKS, old)
    offset.layout.data_offset = 0
    short = _snapshot(rng, GOOD_BLOCKS, old)
    short.data = list(short.data)[:-1]
    nan = _snapshot(rng, GOOD_BLOCKS, old)
    nan.data = [np.nan] + list(nan.data)[1:]
    second_a = _snapshot(rng, GOOD_BLOCKS, old)
    second_a.layout.dim.append(MultiArrayDimension(label='A', size=3, stride=9))
    second_a.data = list(second_a.data) + [0.0] * 9
    controller = lambda cause: {'loq_controller': (cause,)}  # noqa: E731
    return [
        ('snapshot: A 2x2', _snapshot(rng, [('A', (2, 2))] + GOOD_BLOCKS[1:], old),
         controller('block_shape')),
        ('snapshot: E_o of length 5', _snapshot(rng, GOOD_BLOCKS[:3] + [('E_o', (5,))], old),
         controller('block_shape')),
        ('snapshot: a second A block', second_a, controller('duplicate_block')),
        ('snapshot: B missing', _snapshot(rng, [GOOD_BLOCKS[0]] + GOOD_BLOCKS[2:], old),
         controller('missing_block')),
        ('snapshot: data_offset 0', offset, controller('layout')),
        ('snapshot: u_scale of length 2 (issue 11 blocks)', _snapshot(
            rng, GOOD_BLOCKS + [('y_offset', (3,)), ('y_scale', (3,)), ('u_offset', (3,)),
                                ('u_scale', (2,))], old), controller('block_shape')),
        ('snapshot: y_scale 0', encode_snapshot(0, old, dict(
            {n: np.zeros(sh) for n, sh in GOOD_BLOCKS}, y_offset=np.zeros(3),
            y_scale=np.zeros(3), u_offset=np.zeros(3), u_scale=np.ones(3))),
         controller('bound_scales')),
        ('snapshot: y_offset without the others', _snapshot(
            rng, GOOD_BLOCKS + [('y_offset', (3,))], old), controller('missing_block')),
        ('snapshot: one value short', short, controller('layout')),
        ('snapshot: NaN in the header', nan, controller('layout')),
    ]


def reference_cases(rng, last):
    """(case, message, {node: causes}) on /loq_controller/reference."""
    def reference(velocity, names=NAMES):
        msg = JointState(name=list(names), position=[0.0] * len(velocity),
                         velocity=[float(v) for v in velocity])
        msg.header.stamp = _time(last + 10**12)
        return msg
    ident = lambda cause: {'sernn_ident': (cause,)}  # noqa: E731
    return [
        ('reference: NaN', reference([np.nan, 0.0, 0.0]), ident('non_finite')),
        ('reference: inf', reference([0.0, np.inf, 0.0]), ident('non_finite')),
        ('reference: 2 joints', reference([0.0, 0.0], NAMES[:2]), ident('joint_names')),
        ('reference: 1e6 rad/s', reference([1e6, 0.0, 0.0]), ident('bound_velocity')),
    ]


def command_cases(rng, last):
    """(case, message, {node: causes}) on /effort_controller/commands."""
    u = rng.uniform(-5, 5, 3)
    plain = Float64MultiArray(data=[float(x) for x in u])
    sim = lambda *causes: {'puma_sim': causes}  # noqa: E731
    return [
        ('command: NaN', encode_command([np.nan, 0.0, 0.0], last, 'fuzz'), sim('non_finite')),
        ('command: 2 torques', encode_command(u[:2], last, 'fuzz'), sim('size')),
        ('command: 1e5 N m', encode_command([1e5, 0.0, 0.0], last, 'fuzz'), sim('bound')),
        ('command: unstamped forward command', plain, sim('unstamped')),
        ('command: foreign source, latest stamp', encode_command(u, last, 'fuzz'),
         sim('foreign_source', 'duplicate', 'old')),
        ('command: future stamp', encode_command(u, last + 10**11, 'fuzz'), sim('future')),
    ]


RECEIVER_PREFIX = {'sernn_ident': {'/joint_states': 'rejected_measurements',
                                   '/loq_controller/reference': 'rejected_references'},
                   'loq_controller': {'/joint_states': 'rejected_states',
                                      '/sernn/weights': 'rejected_snapshots'},
                   'puma_sim': {'/effort_controller/commands': 'rejected_commands'}}


def _raise_wall_bounds(paths, seconds):
    """``snapshot_timeout`` (controller) and ``reference_timeout`` (identifier) = ``seconds``."""
    for node, name in (('loq_controller', 'snapshot_timeout'),
                       ('sernn_ident', 'reference_timeout')):
        document = yaml.safe_load(paths[node].read_text())
        document[node]['ros__parameters'][name] = float(seconds)
        paths[node].write_text(yaml.safe_dump(document))


def run_fuzzed(launch, test_node, scenario, directory, seed):
    """Run the loop while fuzzing; return (torques, injected cases, statistics per node)."""
    rng = np.random.default_rng(seed)
    stats_dir = directory / 'stats'
    stats_dir.mkdir(parents=True)
    paths = write_node_params(scenario, directory / 'params', state_readers=3,
                              statistics_dir=stats_dir)
    # The wall-clock bounds for a dead peer (5 s) are not what is tested here: under a
    # heavy load (2 cores, load average 25) the identifier took over 5 s for one sample
    # while it worked through a burst, and the controller's fallback then changed the loop.
    _raise_wall_bounds(paths, 120.0)
    commands = test_node.collect('/effort_controller/commands', Float64MultiArray, depth=10000)
    states = test_node.collect('/joint_states', JointState, depth=10000)
    nodes = {'sernn_ident': launch('sernn_ident', 'sernn_ident',
                                   params_file=paths['sernn_ident']),
             'loq_controller': launch('loq_controller', 'loq_controller',
                                      params_file=paths['loq_controller'])}
    # Matched with the controller's publisher before this test's own command publisher
    # exists: a publisher of the same node matches at once and would satisfy this wait,
    # and the controller's first commands were then lost to the collector (its late
    # match: 29 and 104 of 300 missing in 2 of 20 runs under a CPU-bound load).
    test_node.wait_for_match(commands, timeout=30.0)
    topics = {'/joint_states': JointState, '/sernn/weights': Float64MultiArray,
              '/effort_controller/commands': Float64MultiArray}
    publishers = {topic: test_node.publisher(topic, msg_type, depth=1000)
                  for topic, msg_type in topics.items()}
    # the identifier reads the reference transient-local (a volatile writer does not match)
    publishers['/loq_controller/reference'] = test_node.node.create_publisher(
        JointState, '/loq_controller/reference', REFERENCE_QOS)
    sim = launch('puma_sim', 'puma_sim', params_file=paths['puma_sim'])
    nodes['puma_sim'] = sim
    for topic, publisher in publishers.items():
        readers = 2 if topic == '/joint_states' else 1
        test_node.wait_for_publisher_match(publisher, timeout=30.0, count=readers)
    commands.wait_for_count(10, timeout=60.0, what='commands before fuzzing')
    injected = []           # (case, topic, {node: causes})
    for _ in range(ROUNDS):
        # the latest sample the controller answered: identifier and controller have used it
        latest = max(command_header(m)[0] for m in commands.messages
                     if command_header(m)[1] == '/loq_controller')
        old = latest - 5 * 10**7
        cases = [(c, '/joint_states', m, r) for c, m, r in state_cases(rng, latest, old)]
        cases += [(c, '/sernn/weights', m, r) for c, m, r in snapshot_cases(rng, old)]
        cases += [(c, '/loq_controller/reference', m, r)
                  for c, m, r in reference_cases(rng, latest)]
        cases += [(c, '/effort_controller/commands', m, r)
                  for c, m, r in command_cases(rng, latest)]
        for index in rng.permutation(len(cases)):
            case, topic, msg, receivers = cases[index]
            publishers[topic].publish(msg)
            injected.append((case, topic, receivers))
    fuzz_end = len(states)
    samples = int(round(scenario.duration / 0.01))
    assert sim.wait(timeout=300) == 0, sim.output()
    for name in ('sernn_ident', 'loq_controller'):
        assert nodes[name].running(), f'{name} died: {nodes[name].output()}'
        assert nodes[name].stop() == 0, nodes[name].output()
    stats = {name: json.loads((stats_dir / f'{name}.json').read_text()) for name in nodes}
    assert fuzz_end < samples, 'the fuzzing must happen while the loop runs'
    controller = {}     # stamp -> torques, the controller's first command for each sample
    for msg in commands.messages:
        stamp, source = command_header(msg)
        if source == '/loq_controller':
            controller.setdefault(stamp, list(msg.data))
    return np.array([controller[s] for s in sorted(controller)]), injected, stats


def expected_counts(injected, stats):
    """{(node, key-set): injected count} and {(node, key-set): counted}."""
    expected = {}
    for case, topic, receivers in injected:
        for node, causes in receivers.items():
            prefix = RECEIVER_PREFIX[node][topic]
            keys = tuple(sorted(f'{prefix}.{cause}' for cause in causes))
            expected[(node, keys)] = expected.get((node, keys), 0) + 1
    return expected


@pytest.mark.parametrize('repeat', range(REPEAT))
def test_fuzzed_loop_survives_counts_everything_and_is_not_steered(
        launch, test_node, tmp_path, repeat):
    seed = 1000 + repeat
    scenario = load_scenario('thesis_7_4_2').with_changes(duration=3.0, seed=7)
    expected_torques = run(scenario).log['u']
    torques, injected, stats = run_fuzzed(launch, test_node, scenario, tmp_path, seed)
    samples = expected_torques.shape[0]
    np.testing.assert_array_equal(torques[:samples], expected_torques,
                                  err_msg=f'counts of the nodes: {stats}')
    # Every injected message counted under its cause(s), by each of its receivers.  The
    # stamp causes also count the sim's own resends of a state (resent_states) and the
    # controller's resends of a command answering a resent or duplicated state.
    resent_states = stats['puma_sim'].get('resent_states', 0)
    resent_commands = stats['loq_controller'].get('resent_commands', 0)
    for (node, keys), count in expected_counts(injected, stats).items():
        counted = sum(stats[node].get(key, 0) for key in keys)
        extra = 0
        if any(k.endswith('.duplicate') for k in keys):
            extra = resent_commands if node == 'puma_sim' else resent_states
        assert count <= counted <= count + extra, (node, keys, count, counted, extra)
    # Nothing is counted that was not injected (or a resend).
    for node, prefixes in RECEIVER_PREFIX.items():
        for prefix in prefixes.values():
            total = sum(v for k, v in stats[node].items() if k.startswith(prefix + '.'))
            injected_here = sum(count for (n, keys), count in
                                expected_counts(injected, stats).items()
                                if n == node and keys[0].startswith(prefix + '.'))
            extra = resent_commands if node == 'puma_sim' else resent_states
            assert injected_here <= total <= injected_here + extra, (node, prefix, total)
    print_table(injected, stats)


def print_table(injected, stats):
    """The fuzz table on stdout (pytest -s): case, injected, counted by whom."""
    rows = {}
    for case, topic, receivers in injected:
        rows.setdefault(case, [0, receivers, topic])[0] += 1
    for case, (count, receivers, topic) in rows.items():
        counted = {node: {f'{RECEIVER_PREFIX[node][topic]}.{c}': stats[node].get(
            f'{RECEIVER_PREFIX[node][topic]}.{c}', 0) for c in causes}
            for node, causes in receivers.items()}
        print(f'FUZZ | {case} | injected {count} | counted {counted} | survived yes')
