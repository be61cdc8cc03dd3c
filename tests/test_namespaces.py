"""Two closed loops in namespaces /arm1 and /arm2, in one ROS domain, at topic level.

Each loop gets its own scenario's params files (keyed ``/**``) and runs
under ``-r __ns:=/armN`` with its sim time on ``/armN/clock`` (what
``closed_loop.launch.py`` does). What a wrong implementation gets wrong:

* absolute topic names: both loops on ``/joint_states`` (cross-talk, the
  root topics are not empty, the torques differ from the in-process run);
* params files keyed by bare node name: ignored under the namespace (the
  identifier's ``initial_weights_seed`` and ``use_sim_time`` are the code's
  defaults, the torques differ);
* a shared ``/clock``: the diagnostics timers of one loop run on the other's time.

Each loop's torques must equal, bit for bit, the in-process run of its own
scenario (:mod:`sernn_experiment.closed_loop`), which tracks its reference.
"""

import numpy as np
from rcl_interfaces.srv import GetParameters
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ros_harness import call_service
from sernn_experiment.closed_loop import run
from sernn_experiment.node_params import write_node_params
from sernn_experiment.scenario import load_scenario
from sernn_node_common.command import command_header
from sernn_node_common.weight_snapshot import decode_snapshot

DURATION = 1.5      # [s] sim time: 150 samples
ARMS = {'/arm1': ('thesis_7_4_2', 7), '/arm2': ('thesis_7_4_1', 8)}
TOPICS = {'joint_states': JointState, 'effort_controller/commands': Float64MultiArray,
          'sernn/weights': Float64MultiArray, 'puma/ground_truth': JointState}


def first_answers(commands):
    """The torques of the first command answering each state, in stamp order (under
    load the controller answers a state the sim resent a second time, same torques)."""
    by_stamp = {}
    for msg in commands:
        by_stamp.setdefault(command_header(msg)[0], msg.data)
    return np.array([by_stamp[stamp] for stamp in sorted(by_stamp)])


def namespace_args(ns):
    """ROS arguments that put a node and its sim time under ``ns``."""
    return ['-r', f'__ns:={ns}', '-r', f'/clock:={ns}/clock']


def test_two_namespaced_loops_in_one_domain_do_not_interfere(launch, test_node, tmp_path):
    scenarios = {ns: load_scenario(name).with_changes(duration=DURATION, seed=seed)
                 for ns, (name, seed) in ARMS.items()}
    expected = {ns: run(scenario) for ns, scenario in scenarios.items()}
    collectors = {(ns, topic): test_node.collect(f'{ns}/{topic}', msg_type, depth=5000)
                  for ns in ARMS for topic, msg_type in TOPICS.items()}
    root = {topic: test_node.collect(f'/{topic}', msg_type, depth=5000)
            for topic, msg_type in TOPICS.items()}
    sims, others = [], []
    for ns, scenario in scenarios.items():
        # readers of <ns>/joint_states: identifier, controller, this test (2 collectors)
        paths = write_node_params(scenario, tmp_path / ns.strip('/'), state_readers=4)
        for node in ('sernn_ident', 'loq_controller'):
            others.append(launch(node, node, params_file=paths[node],
                                 ros_args=namespace_args(ns)))
        test_node.wait_for_match(collectors[(ns, 'effort_controller/commands')], timeout=60.0)
        test_node.wait_for_match(collectors[(ns, 'sernn/weights')], timeout=60.0)
        sims.append((ns, paths))
    processes = [launch('puma_sim', 'puma_sim', params_file=paths['puma_sim'],
                        ros_args=namespace_args(ns)) for ns, paths in sims]

    # the identifier's params file applies under the namespace
    for ns, (name, seed) in ARMS.items():
        response = call_service(test_node.node, GetParameters, f'{ns}/sernn_ident/get_parameters',
                                GetParameters.Request(names=['initial_weights_seed',
                                                             'use_sim_time', 'preset']), 30.0)
        seed_value, sim_time, preset = response.values
        assert (seed_value.integer_value, sim_time.bool_value) == (seed, True), ns
        assert preset.string_value == scenarios[ns].identifier['preset']

    for process in processes:
        assert process.wait(timeout=300) == 0, 'puma_sim did not finish its run'
    samples = int(round(DURATION / 0.01))
    for ns in ARMS:
        commands = collectors[(ns, 'effort_controller/commands')].wait_for_count(
            samples, timeout=60.0, what=f'{ns} commands')
        torques = first_answers(commands)
        np.testing.assert_array_equal(torques[:samples], expected[ns].log['u'],
                                      err_msg=f'{ns}: torques differ from its in-process run')
        # counts per topic: one sample each (state k = 0..K: K + 1 states); under load
        # the sim resends a state whose command is late, so count distinct stamps
        states = {(m.header.stamp.sec, m.header.stamp.nanosec)
                  for m in collectors[(ns, 'joint_states')].messages}
        truth_stamps = {(m.header.stamp.sec, m.header.stamp.nanosec)
                        for m in collectors[(ns, 'puma/ground_truth')].messages}
        snapshots = {decode_snapshot(m).sample for m in collectors[(ns, 'sernn/weights')].messages}
        assert len(states) == samples + 1, (ns, len(states))
        assert truth_stamps == states, ns
        assert samples <= len(snapshots) <= samples + 1, (ns, len(snapshots))
        # tracking: the true position on the wire follows this arm's reference
        truth = {}
        for m in collectors[(ns, 'puma/ground_truth')].messages:
            truth.setdefault((m.header.stamp.sec, m.header.stamp.nanosec), m.position)
        q = np.array([truth[stamp] for stamp in sorted(truth)][:samples])
        q_d = expected[ns].log['q_d']
        rms = np.sqrt(np.mean((q - q_d) ** 2))
        assert rms < 0.1 * np.sqrt(np.mean(q_d ** 2)), (ns, rms)
    # the two arms' references differ, so a swapped or mixed stream could not pass
    assert not np.array_equal(expected['/arm1'].log['u'], expected['/arm2'].log['u'])
    assert {topic: len(c) for topic, c in root.items()} == {topic: 0 for topic in TOPICS}
    for node in others:
        node.stop()
