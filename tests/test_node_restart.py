"""Kill one node of the running lockstep loop (SIGKILL) and start it again: the loop resumes.

The rules that make it rejoin (sernn_node_common.message_checks, puma_sim.node):
the sim sends the waiting state again every RESEND_PERIOD_S; a restarted
identifier or controller takes it as its first (a controller keeps its
node name, the command source the sim is bound to); a restarted sim starts
again at stamp 0, which the others take as a restart after the quiet stream.
``SERNN_TEST_REPEAT`` repeats.
"""

import json
import os

import pytest
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ros_harness import CONFIG_DIR, wait_for
from sernn_node_common.command import command_header
from sernn_node_common.stamps import stamp_to_ns

REPEAT = int(os.environ.get('SERNN_TEST_REPEAT', '1'))
EXECUTABLES = {'puma_sim': 'puma_sim', 'sernn_ident': 'sernn_ident',
               'loq_controller': 'loq_controller'}


def _start(launch, name, tmp_path, tag):
    stats = tmp_path / f'{name}.{tag}.json'
    params = {'statistics_file': str(stats)}
    if name == 'puma_sim':
        params.update(min_state_subscribers=3, duration=0.0)
    return launch(EXECUTABLES[name], name, params_file=CONFIG_DIR / f'{name}.yaml',
                  params=params), stats


@pytest.mark.parametrize('repeat', range(REPEAT))
@pytest.mark.parametrize('victim', list(EXECUTABLES))
def test_killed_node_restarts_and_the_loop_resumes(launch, test_node, tmp_path, victim,
                                                   repeat):
    states = test_node.collect('/joint_states', JointState, depth=100000)
    commands = test_node.collect('/effort_controller/commands', Float64MultiArray,
                                 depth=100000)
    processes = {name: _start(launch, name, tmp_path, 'first') for name in EXECUTABLES}
    states.wait_for_count(50, timeout=90.0, what='50 states before the kill')
    process, _ = processes[victim]
    process.process.kill()
    process.wait(timeout=10.0)
    before = len(states)
    restarted, stats = _start(launch, victim, tmp_path, 'second')

    # the loop goes on: 100 new samples after the kill (the sim's resends are not new)
    def new_stamps():
        return len({stamp_to_ns(m.header.stamp) for m in states.messages[before:]})
    wait_for(lambda: new_stamps() >= 100, 120.0, what='100 new samples after the restart')
    stamps = [stamp_to_ns(m.header.stamp) for m in states.messages[before:]]
    if victim == 'puma_sim':
        assert 0 in stamps, 'the restarted sim starts again at stamp 0'
        tail = stamps[stamps.index(0):]
    else:
        tail = stamps
    distinct = sorted(set(tail))
    assert len(distinct) >= 90 and distinct == sorted(distinct)
    for name, (other, _) in processes.items():
        if name != victim:
            assert other.running(), f'{name} died: {other.output()}'
    assert restarted.running(), restarted.output()
    # a restarted controller is the same source (its node name): no rebinding needed
    assert {command_header(m)[1] for m in commands.messages} == {'/loq_controller'}
    for name, (other, path) in processes.items():
        if name != victim:
            assert other.stop() == 0, other.output()
    assert restarted.stop() == 0, restarted.output()
    counts = {name: json.loads(path.read_text()) for name, (_, path) in processes.items()
              if name != victim}
    if victim == 'loq_controller':
        assert counts['puma_sim']['source_changes'] == 0
    if victim == 'puma_sim':
        assert json.loads(stats.read_text())['samples'] >= 90
        assert counts['loq_controller']['restarts'] == 1
