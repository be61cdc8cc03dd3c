"""The three-node lockstep loop starts in every order of its nodes and finishes.

Each of the 6 orders of puma_sim (lockstep), sernn_ident and loq_controller:
a node is started once the one before it is in the graph (so the order is
real), and the loop must finish its N samples: the sim exits 0 after state
N, every state 0..N reaches this test once or more, in order, and the loop
is the in-process loop of the same scenario, measured velocity for measured
velocity (a lost state, snapshot or reference would change it or stall it).

What makes it order-proof (docs/wire_protocol.md, "Nothing waits"): the sim
publishes state 0 once its state readers are matched, and while u(k) is
missing it sends state k again every RESEND_PERIOD_S; a node that missed
state k or that answered it before its reader was matched answers the
resend.  ``SERNN_TEST_REPEAT`` repeats each order (with a CPU-bound process
beside it: the start-order count of issue 10).
"""

import itertools
import os

import numpy as np
import pytest
from sensor_msgs.msg import JointState

from ros_harness import wait_for
from sernn_experiment.closed_loop import run
from sernn_experiment.node_params import write_node_params
from sernn_experiment.scenario import load_scenario
from sernn_node_common.stamps import stamp_to_ns

REPEAT = int(os.environ.get('SERNN_TEST_REPEAT', '1'))
NODES = ('puma_sim', 'sernn_ident', 'loq_controller')
ORDERS = list(itertools.permutations(NODES))
DURATION = 0.3      # s: N = 30 samples (the start is what is tested)


@pytest.fixture(scope='module')
def expected():
    """The scenario and its in-process run (the velocities the sim must publish)."""
    scenario = load_scenario('thesis_7_4_2').with_changes(duration=DURATION, seed=5)
    return scenario, run(scenario).log['ydot']


@pytest.mark.parametrize('order', ORDERS, ids=['-'.join(o) for o in ORDERS])
@pytest.mark.parametrize('repeat', range(REPEAT))
def test_every_start_order_finishes_the_loop(launch, test_node, tmp_path, expected, order,
                                             repeat):
    scenario, velocities = expected
    samples = velocities.shape[0]
    # the sim waits for the identifier's, the controller's and this test's state readers
    paths = write_node_params(scenario, tmp_path / 'params', state_readers=3)
    states = test_node.collect('/joint_states', JointState, depth=10000)
    processes = {}
    for name in order:
        processes[name] = launch(name, name, params_file=paths[name])
        wait_for(lambda: name in test_node.node.get_node_names(), timeout=60.0,
                 what=f'{name} in the graph')
    sim = processes['puma_sim']
    assert sim.wait(timeout=240) == 0, sim.output()
    for name in ('sernn_ident', 'loq_controller'):
        assert processes[name].running(), f'{name} died: {processes[name].output()}'
    wait_for(lambda: len({stamp_to_ns(m.header.stamp) for m in states.messages}) > samples,
             timeout=30.0, what=f'states 0..{samples} at this test')
    first = {}
    for msg in states.messages:
        first.setdefault(stamp_to_ns(msg.header.stamp), list(msg.velocity))
    stamps = [stamp_to_ns(m.header.stamp) for m in states.messages]
    assert stamps == sorted(stamps), 'states in order (a resend repeats the latest)'
    period = sorted(first)[1]
    assert sorted(first) == [k * period for k in range(samples + 1)], 'states 0..N, each once'
    measured = np.array([first[s] for s in sorted(first)])[:samples]
    np.testing.assert_array_equal(measured, velocities)
    for name in ('sernn_ident', 'loq_controller'):
        assert processes[name].stop() == 0, processes[name].output()
