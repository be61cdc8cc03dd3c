"""The three-node lockstep loop over DDS gives the in-process loop's torques, bit for bit.

This is what lets the in-process sweeps (hundreds of seeds) speak for the
nodes: same scenario, same seed, same cores, same order (README.md, "Timing").
Also: the same seed twice over DDS gives the same torques.
"""

import numpy as np
import pytest
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from sernn_experiment.closed_loop import run
from sernn_node_common.command import command_header
from sernn_experiment.node_params import write_node_params
from sernn_experiment.scenario import load_scenario

DURATION = 1.5      # [s] sim time: 150 samples, past the start-up phase hand-over


def run_over_dds(launch, test_node, scenario, directory, test_readers=1):
    """Run ``scenario`` with the three node processes; return the commands in order.

    ``test_readers``: /joint_states subscriptions of the test node (the sim
    waits for those and the identifier's and the controller's).
    """
    paths = write_node_params(scenario, directory, state_readers=2 + test_readers)
    commands = test_node.collect('/effort_controller/commands', Float64MultiArray, depth=5000)
    states = test_node.collect('/joint_states', JointState, depth=5000)
    nodes = [launch('sernn_ident', 'sernn_ident', params_file=paths['sernn_ident']),
             launch('loq_controller', 'loq_controller', params_file=paths['loq_controller'])]
    test_node.wait_for_match(commands, timeout=30.0)    # no command may be lost to us
    sim = launch('puma_sim', 'puma_sim', params_file=paths['puma_sim'])
    samples = int(round(scenario.duration / 0.01))
    assert sim.wait(timeout=120) == 0, 'puma_sim did not finish its run'
    commands.wait_for_count(samples, timeout=30.0, what='commands')
    for node in nodes:
        node.stop()
    return first_per_stamp(commands.messages), states.messages


def first_per_stamp(messages):
    """The torques of the first command for each answered stamp, in order.

    (The controller sends its command again when the sim resends a state whose
    command is missing, after 0.5 s: a loaded machine makes such repeats.)
    """
    seen, torques = set(), []
    for msg in messages:
        stamp, _ = command_header(msg)
        if stamp not in seen:
            seen.add(stamp)
            torques.append(msg.data)
    return np.array(torques)


@pytest.mark.parametrize('name', ['thesis_7_4_2', 'thesis_7_4_1'])
def test_dds_torques_equal_in_process_torques(launch, test_node, tmp_path, name):
    scenario = load_scenario(name).with_changes(duration=DURATION, seed=7)
    expected = run(scenario).log['u']
    torques, states = run_over_dds(launch, test_node, scenario, tmp_path)
    samples = expected.shape[0]
    # u(k) for k = 0 .. K-1 (the sim stops at K; a last command may answer state K)
    assert torques.shape[0] >= samples
    np.testing.assert_array_equal(torques[:samples], expected)
    assert len(states) >= samples


def test_same_seed_twice_over_dds_gives_identical_torques(launch, test_node, tmp_path):
    scenario = load_scenario('thesis_7_4_2').with_changes(duration=0.5, seed=3)
    first, _ = run_over_dds(launch, test_node, scenario, tmp_path / 'first')
    second, _ = run_over_dds(launch, test_node, scenario, tmp_path / 'second', test_readers=2)
    samples = int(round(scenario.duration / 0.01))
    assert np.all(np.isfinite(first[:samples]))
    np.testing.assert_array_equal(first[:samples], second[:samples])
