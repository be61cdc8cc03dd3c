"""Kill one node of the running *realtime* loop (SIGKILL) and start it again.

The lockstep twin is tests/test_node_restart.py.  In realtime the sim does not
wait, so what each death does is a documented rule (docs/wire_protocol.md,
"Kills and restarts in realtime"):

* the controller: no command for ``command_timeout`` of sim time and the sim
  brakes (a safe stop, counted); the restarted controller has the same node
  name, the source the sim is bound to, and its commands make it run again;
* the identifier: the controller's snapshots grow older than
  ``max_snapshot_age`` and it commands its safe law (``no_snapshot``), so the
  sim runs on; the restarted identifier's snapshots reach it again;
* the sim: nothing moves; the restarted sim starts again at stamp 0, the
  others take it as a restart after the quiet stream and the loop runs on.

The shipped realtime scenario (thesis_7_4_2_realtime) at a tenth of real time
(100 ms a sample on the wall clock, so that a loaded CI machine meets its
deadlines), nodes at normal priority.  ``SERNN_TEST_REPEAT`` repeats.
"""

import json
import os

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from loq_controller.references import Reference
from ros_harness import wait_for
from sernn_experiment.node_params import write_node_params
from sernn_experiment.scenario import load_scenario
from sernn_node_common.command import command_header
from sernn_node_common.stamps import stamp_to_ns

REPEAT = int(os.environ.get('SERNN_TEST_REPEAT', '1'))
NODES = ('puma_sim', 'sernn_ident', 'loq_controller')
SPEED = 0.1
STARTUP = 90.0


def _reported(diagnostics, name, key):
    """The newest value of ``key`` that status ``name`` reported, or None."""
    for message in reversed(diagnostics.messages):
        for status in message.status:
            if status.name == name:
                return {kv.key: kv.value for kv in status.values}.get(key)
    return None


def _sim_state(diagnostics):
    """The sim's newest reported state ('running', 'safe_stop', ...), or None."""
    return _reported(diagnostics, 'puma_sim', 'state')


@pytest.mark.parametrize('repeat', range(REPEAT))
@pytest.mark.parametrize('victim', NODES)
def test_killed_realtime_node_stops_safely_or_rejoins(launch, test_node, tmp_path, victim,
                                                      repeat):
    scenario = load_scenario('thesis_7_4_2_realtime').with_changes(
        sim={'speed_factor': SPEED})
    # diagnostics every 0.1 s of sim time: a restarted sim's clock starts again at 0
    overrides = {name: {'diagnostics_period': 0.1} for name in NODES}
    overrides['puma_sim']['duration'] = 0.0
    paths = write_node_params(scenario, tmp_path / 'params', state_readers=2, truth_readers=1,
                              overrides=overrides)
    truth = test_node.collect('/puma/ground_truth', JointState, depth=100000)
    commands = test_node.collect('/effort_controller/commands', Float64MultiArray,
                                 depth=100000)
    snapshots = test_node.collect('/sernn/weights', Float64MultiArray, depth=100000)
    diagnostics = test_node.collect('/diagnostics', DiagnosticArray, depth=100000)

    def start(name, tag):
        statistics = tmp_path / f'{name}.{tag}.json'
        return launch(name, name, params_file=paths[name],
                      params={'statistics_file': str(statistics)}), statistics

    processes = {name: start(name, 'first') for name in NODES}
    commands.wait_for_count(30, STARTUP, what='30 commands before the kill')
    process, _ = processes[victim]
    process.process.kill()
    process.wait(timeout=10.0)
    killed = {'commands': len(commands), 'snapshots': len(snapshots), 'truth': len(truth)}

    if victim == 'loq_controller':
        wait_for(lambda: _sim_state(diagnostics) == 'safe_stop', STARTUP,
                 what='the sim in its safe stop without a controller')
    elif victim == 'sernn_ident':
        # the safe law goes on commanding: more commands while no snapshot arrives
        wait_for(lambda: len(commands) >= killed['commands'] + 30, STARTUP,
                 what='30 commands without an identifier')
    else:
        # no new state, so nothing new is computed (the last few may still be in flight)
        assert len(commands) <= killed['commands'] + 5

    restarted, restarted_statistics = start(victim, 'second')
    after = len(commands)
    wait_for(lambda: len({command_header(m)[0] for m in commands.messages[after:]}) >= 50,
             STARTUP, what='50 new commands after the restart')
    if victim == 'loq_controller':
        wait_for(lambda: _sim_state(diagnostics) == 'running', STARTUP,
                 what='the sim running again on the restarted controller')
    if victim == 'sernn_ident':
        wait_for(lambda: len(snapshots) >= killed['snapshots'] + 30, STARTUP,
                 what="30 of the restarted identifier's snapshots")
    if victim == 'puma_sim':
        wait_for(lambda: _reported(diagnostics, 'sernn_ident: identifier', 'restarts') == '1',
                 STARTUP, what="the identifier's diagnostics counting the restart")

    for name, (other, _) in processes.items():
        if name != victim:
            assert other.running(), f'{name} died: {other.output()}'
    assert restarted.running(), restarted.output()
    # one source throughout: a restarted controller keeps its node name
    assert {command_header(m)[1] for m in commands.messages} == {'/loq_controller'}
    for name, (other, _) in processes.items():
        if name != victim:
            assert other.stop() == 0, other.output()
    assert restarted.stop() == 0, restarted.output()

    statistics = {name: json.loads(path.read_text()) for name, (_, path) in processes.items()
                  if name != victim}
    statistics[victim] = json.loads(restarted_statistics.read_text())
    sim = statistics['puma_sim']['realtime']
    controller = statistics['loq_controller']
    if victim == 'loq_controller':
        assert sim['safe_stops'] >= 1, sim
        assert statistics['puma_sim']['source_changes'] == 0
    if victim == 'sernn_ident':
        assert controller['no_snapshot'] >= 1, controller
    if victim == 'puma_sim':
        stamps = [stamp_to_ns(m.header.stamp) for m in truth.messages[killed['truth']:]]
        assert 0 in stamps, 'the restarted sim starts again at stamp 0'
        assert controller['restarts'] == 1, controller

    # held throughout: no joint beyond twice the reach of its reference (0.43 / 0.62 /
    # 0.38 rad from the initial position; a runaway goes rad beyond it in a second)
    reference = Reference.from_dict(scenario.absolute_reference(), np.zeros(3))
    reach = np.max(np.abs(reference.sample(np.arange(0.0, 20.0, 0.01))[0]), axis=0)
    positions = np.array([m.position for m in truth.messages])
    assert np.isfinite(positions).all()
    worst = np.max(np.abs(positions), axis=0)
    print(f'RESTART | realtime | {victim} | states {len(truth)} | commands {len(commands)} '
          f'| snapshots {len(snapshots)} | safe stops {sim["safe_stops"]} '
          f'| missed {sim["missed_deadlines"]} | no_snapshot {controller.get("no_snapshot")} '
          f'| max |q| / reach {np.round(worst / reach, 2)}')
    assert (worst < 2.0 * reach).all(), (worst, reach)
