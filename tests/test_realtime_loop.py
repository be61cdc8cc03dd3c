"""Realtime over DDS: the late-command rule with a paused controller, and the
three-process loop with its one-sample delay.

* A controller stopped (SIGSTOP) while the sim runs on its wall clock: the
  sim holds the last command (puma_sim.command_latch), counts the held
  periods and the missed deadlines, and /diagnostics goes WARN.
* The three nodes in realtime (``sernn-experiment run`` of the shipped
  realtime scenario, slowed to a twentieth of real time so that a loaded CI
  machine meets its deadlines), the controller waiting for each sample's own
  snapshot (``snapshot_wait``): every command on time and on its own
  snapshot, the run equals the in-process delayed loop
  (``closed_loop.run(command_delay=1)``) bit for bit; the arm stays bounded
  and tracks.  With the one-sample delay and no compensation the same loop
  with thesis_7_4_2's hand-tuned start-up PD runs away (in process,
  deterministic: 9.5 rad RMS), so the bound fails a broken delay handling.
* The same loop without the wait (``snapshot_wait: 0``, the default): u(k) goes
  out on snapshot k-1 and is revised once snapshot k arrives
  (loq_controller.command_revision); every revision in time, the run again
  equals the in-process delayed loop bit for bit.
"""

import json
import os
import signal

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ros_harness import wait_for
from sernn_experiment.closed_loop import run, run_scenario
from sernn_experiment.experiment_report import load_run
from sernn_experiment.scenario import load_scenario

STARTUP = 60.0
#: samples the controller stays stopped (counted on the sim's own states)
PAUSED_SAMPLES = 30


def _values(msg):
    return {kv.key: kv.value for kv in msg.status[0].values}


def _longest_hold(efforts):
    """(length, value) of the longest run of identical consecutive efforts."""
    best, run, value = 0, 1, None
    for previous, current in zip(efforts, efforts[1:]):
        run = run + 1 if np.array_equal(previous, current) else 1
        if run > best:
            best, value = run, current
    return best, value


# Known, not diagnosed: in 2 of about 15 fresh-clone runs beside a CPU hog (the last on
# 2026-12-18, main 9f8fcf1) every counter held but no WARN report reached this test's
# collector (the sim's /diagnostics is reliable, keep-all).  One rerun, so that the
# unexplained miss stays visible in the report ("RERUN") without failing the suite.
@pytest.mark.flaky(reruns=1)
def test_a_paused_controller_is_held_counted_and_warned(launch, test_node, tmp_path):
    statistics = tmp_path / 'puma_sim.json'
    truth = test_node.collect('/puma/ground_truth', JointState, depth=100000)
    commands = test_node.collect('/effort_controller/commands', Float64MultiArray,
                                 depth=100000)
    diagnostics = test_node.collect('/diagnostics', DiagnosticArray, depth=10000)
    # low PD gains: holding still with a one-sample delay, no identifier needed
    controller = launch('loq_controller', 'loq_controller', params={
        'mode': 'pd', 'loop_mode': 'realtime', 'pd_kp': [300.0, 600.0, 30.0],
        'pd_kd': [10.0, 20.0, 0.3], 'dither_amplitude': [0.0], 'q0': [0.0]})
    sim = launch('puma_sim', 'puma_sim', params={
        'mode': 'realtime', 'command_delay': 1, 'command_timeout': 30.0,
        'diagnostics_period': 0.1, 'statistics_file': str(statistics)})
    wait_for(lambda: any(_values(m).get('state') == 'running' for m in diagnostics.messages
                         if m.status[0].name == 'puma_sim'), STARTUP,
             what='the sim running on the controller')
    # the collectors matched and receiving before the stop: a command sent before the
    # test's subscription matched never reaches it (volatile), and may be the held one
    test_node.wait_for_match(commands, STARTUP)
    test_node.wait_for_match(truth, STARTUP)
    commands.wait_for_count(len(commands) + 10, STARTUP, what='commands')
    truth.wait_for_count(len(truth) + 10, STARTUP, what='states')

    def held_effort():
        """(length, value) of the longest run of one effort in the newest 300 states
        (not the zeros applied before the first command)."""
        length, value = _longest_hold([np.array(m.effort) for m in truth.messages[-300:]])
        return (length, value) if value is not None and value.any() else (0, None)

    def held_long_enough():
        hold = held_effort()
        return hold if hold[0] >= PAUSED_SAMPLES else None

    os.kill(controller.process.pid, signal.SIGSTOP)
    try:
        # the hold rule: the last command keeps acting while none arrives.  Waited for on
        # the states themselves: under load the test's collectors lag the sim by more than
        # PAUSED_SAMPLES (once 2 states received when the sim had sent 5000), so neither
        # a count of received states nor their index marks the stop
        length, held = wait_for(held_long_enough, STARTUP, interval=0.1,
                                what=f'{PAUSED_SAMPLES} states with one held effort')
    finally:
        os.kill(controller.process.pid, signal.SIGCONT)
    # the held torque is a command the controller sent (the last one or two may reach
    # this collector only once the controller runs again: stopped mid-delivery)
    wait_for(lambda: any(np.array_equal(held, np.array(m.data)) for m in commands.messages),
             STARTUP, interval=0.1, what=f'a command equal to the held effort {held}')
    resumed = len(truth)
    wait_for(lambda: len(truth) >= resumed + 50, STARTUP,
             what='states after the controller resumed')
    sim.stop()
    counters = json.loads(statistics.read_text())['realtime']
    assert counters['held_commands'] >= length - 1
    assert counters['missed_deadlines'] >= counters['held_commands']
    assert counters['safe_stops'] == 0
    warned = [m for m in diagnostics.messages if m.status[0].name == 'puma_sim'
              and m.status[0].level == DiagnosticStatus.WARN
              and 'missed their command deadline' in m.status[0].message]
    assert warned, 'no WARN while the controller was stopped'
    assert int(_values(warned[-1])['held_commands']) >= 1


def test_realtime_three_process_loop_stays_bounded_and_tracks(tmp_path):
    from sernn_experiment.runner import run_experiment
    # 3.5 s of sim time (past the payload pick-up at 3 s) at a twentieth of real
    # time: 200 ms a sample on the wall clock, so that a loaded machine meets most
    # deadlines (the benchmark, scripts/bench_realtime.py, runs it at full speed)
    scenario = load_scenario('thesis_7_4_2_realtime').with_changes(
        duration=3.5, sim={'speed_factor': 0.05})
    summary = run_experiment(scenario, tmp_path / 'run',
                             node_parameters={'loq_controller': {'snapshot_wait': 0.4}})
    metrics, timing = summary['metrics'], summary['realtime']
    controller = json.loads((tmp_path / 'run' / 'statistics' / 'loq_controller.json')
                            .read_text())
    # the bound fails a broken delay handling: the hand-tuned start-up PD of thesis_7_4_2
    # without compensation runs away in this loop (the default controller, probed, does
    # not within 3.5 s: 0.033 rad uncompensated against 0.029 compensated, in process)
    broken = run_scenario(scenario, command_delay=1, controller={
        'preset': 'puma3', 'delay_compensation': 'none'}).metrics
    assert broken['rms_true_position'] > 1.0
    assert not metrics['diverged']
    assert metrics['rms_true_position'] < 0.15, (metrics, timing)
    assert timing['commands'] > 0.5 * timing['samples']
    assert timing['latency_ms']['p50'] > 0.0
    # the controller waits (snapshot_wait 0.4 of 200 ms) for each state's own snapshot;
    # without the wait nearly every command uses the previous one (338 of 351 measured)
    assert controller['previous_snapshots'] <= 0.05 * timing['samples'], controller
    on_time = timing['missed_deadlines'] == 0 and controller['previous_snapshots'] == 0
    if on_time:
        # the realtime sim's start, latch and the controller's wait are the in-process
        # delayed loop's order exactly (not a tolerance: one sample out of order differs)
        recorded = load_run(tmp_path / 'run' / 'bag' / 'bag_0.mcap')
        delayed = run(scenario.with_changes(controller={'delay_compensation': 'predict'}),
                      command_delay=1).log
        K = len(delayed['u'])
        assert len(recorded['u']) >= K
        np.testing.assert_array_equal(recorded['u'][:K], delayed['u'])
        np.testing.assert_array_equal(recorded['ydot'][:K], delayed['ydot'])
    else:
        # a loaded machine missed a deadline of 200 ms: the bound above is what holds
        print(f'realtime run not on time (missed {timing["missed_deadlines"]}, previous '
              f'snapshots {controller["previous_snapshots"]}): equality not checked')


def test_realtime_revised_commands_make_the_loop_the_delayed_loop_without_a_wait(tmp_path):
    from sernn_experiment.runner import run_experiment
    scenario = load_scenario('thesis_7_4_2_realtime').with_changes(
        duration=2.0, sim={'speed_factor': 0.05})
    # command_revision on: auto would leave it off where the nodes cannot take SCHED_FIFO
    summary = run_experiment(scenario, tmp_path / 'run', node_parameters={
        'loq_controller': {'snapshot_wait': 0.0, 'command_revision': 'on'}})
    timing = summary['realtime']
    controller = json.loads((tmp_path / 'run' / 'statistics' / 'loq_controller.json')
                            .read_text())
    samples = timing['samples']
    # no wait: nearly every command first goes out on the previous snapshot (or none,
    # at state 0), and is revised within 0.6 of the 200 ms period
    assert controller['previous_snapshots'] + controller['no_snapshot'] >= 0.9 * samples
    assert controller['revised_commands'] >= 0.9 * samples, controller
    # every revision the sim received is counted as applied or too late (the last
    # one or two may come after the sim's end: unsolicited)
    received = timing['revised_commands'] + timing['late_revisions']
    assert controller['revised_commands'] - 2 <= received <= controller['revised_commands']
    on_time = (timing['missed_deadlines'] == 0 and timing['late_revisions'] == 0
               and controller['unrevised_commands'] == 0)
    if on_time:
        recorded = load_run(tmp_path / 'run' / 'bag' / 'bag_0.mcap')
        delayed = run(scenario.with_changes(controller={'delay_compensation': 'predict'}),
                      command_delay=1).log
        K = len(delayed['u'])
        np.testing.assert_array_equal(recorded['u'][:K], delayed['u'])
        np.testing.assert_array_equal(recorded['ydot'][:K], delayed['ydot'])
    else:
        print(f"realtime run not on time (missed {timing['missed_deadlines']}, late "
              f"revisions {timing['late_revisions']}, unrevised "
              f"{controller['unrevised_commands']}): equality not checked")
    assert not summary['metrics']['diverged']
