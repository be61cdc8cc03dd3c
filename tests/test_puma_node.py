"""puma_sim over topics: the node as a real process, driven by a test node.

* lockstep, noise off: received /joint_states velocities equal the core
  ArmSimulator's bit for bit, stamps are k Ts, the node exits 0 after
  ``duration``;
* lockstep, noise on, fixed seed: two runs are identical (and equal the core);
* malformed commands are rejected, counted in /diagnostics, and the arm keeps
  the last valid command;
* realtime: a controller that goes silent leads to the safe stop (brakes);
* a bad parameter ends the node with status 2 naming it; run-time changes
  are allowed for the noise variance and refused for the rest.
"""

import threading

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from puma_sim.simulator import ArmSimulator, SimulatorConfig
from ros_harness import wait_for
from sernn_node_common.command import encode_command
from sernn_node_common.stamps import stamp_to_ns

STARTUP = 30.0          # discovery and process start on a loaded machine [s]


class LockstepController:
    """Answers each /joint_states sample k (once, by stamp) with ``replies[k]``.

    ``replies[k]``: the torques sent in response to state k, stamped with it
    (:func:`sernn_node_common.command.encode_command`), or a tuple of such
    lists sent one after another (malformed ones first, say).
    """

    def __init__(self, test_node, replies):
        self.replies = list(replies)
        self.states = []
        self._lock = threading.Lock()
        self.publisher = test_node.publisher('/effort_controller/commands', Float64MultiArray)
        test_node.node.create_subscription(JointState, '/joint_states', self._on_state, 1000)

    def _on_state(self, msg):
        stamp = stamp_to_ns(msg.header.stamp)
        with self._lock:
            if any(stamp_to_ns(s.header.stamp) == stamp for s in self.states):
                return          # the sim resends a state whose command it rejected
            self.states.append(msg)
        k = stamp // 10**7
        if k < len(self.replies):
            reply = self.replies[k]
            for data in (reply if isinstance(reply, tuple) else (reply,)):
                self.publisher.publish(encode_command(data, stamp, 'test'))

    def received(self):
        with self._lock:
            return list(self.states)


def torque_sequence(samples):
    k = np.arange(samples)[:, None]
    return np.hstack([5.0 * np.sin(0.1 * k), 60.0 + 30.0 * np.cos(0.07 * k),
                      3.0 * np.sin(0.2 * k + 1.0)])


def run_lockstep(launch, test_node, params, replies):
    """Start puma_sim with ``params``, drive it with ``replies``; return states, diagnostics."""
    controller = LockstepController(test_node, replies)
    diagnostics = test_node.collect('/diagnostics', DiagnosticArray)
    process = launch('puma_sim', 'puma_sim', params=params)
    final = int(round(params['duration'] / 0.01))
    wait_for(lambda: len(controller.received()) >= final + 1 or not process.running(),
             STARTUP + 30, what=f'{final + 1} states')
    assert process.wait(timeout=20) == 0, process.output()
    wait_for(lambda: any(_diag(m)['state'] == 'finished' for m in diagnostics.messages),
             10, what='final diagnostics')
    return controller.received(), [_diag(m) for m in diagnostics.messages]


def _diag(msg):
    return {kv.key: kv.value for kv in msg.status[0].values}


def core_velocities(params, torques):
    """What the core simulator measures for the same configuration and commands."""
    sim = ArmSimulator(SimulatorConfig.from_dict(params))
    out = [sim.measured_velocity]
    for tau in torques:
        sim.step(tau)
        out.append(sim.measured_velocity)
    return np.array(out)


BASE = dict(duration=0.5, velocity_noise_variance=0.0, min_state_subscribers=1,
            startup_timeout=0.0)


def test_lockstep_velocities_equal_core_bit_for_bit(launch, test_node):
    params = dict(BASE)
    torques = torque_sequence(50)
    states, diags = run_lockstep(launch, test_node, params, torques.tolist())
    assert len(states) == 51
    received = np.array([s.velocity for s in states])
    expected = core_velocities(params, torques)
    assert np.array_equal(received, expected)
    for k, state in enumerate(states):
        assert state.header.stamp.sec * 1_000_000_000 + state.header.stamp.nanosec == k * 10 ** 7
        assert list(state.name) == ['joint_1', 'joint_2', 'joint_3']
        assert len(state.position) == 0
    # effort = torque applied over the previous step (within limits here)
    np.testing.assert_array_equal(np.array([s.effort for s in states[1:]]), torques)
    assert diags[-1]['rejected_commands'] == '0'


def test_lockstep_noisy_runs_with_fixed_seed_are_identical(launch, test_node):
    params = dict(BASE, velocity_noise_variance=0.01, noise_seed=42)
    torques = torque_sequence(50)
    first, _ = run_lockstep(launch, test_node, params, torques.tolist())
    second, _ = run_lockstep(launch, test_node, params, torques.tolist())
    a = np.array([s.velocity for s in first])
    b = np.array([s.velocity for s in second])
    assert np.array_equal(a, b)
    assert np.array_equal(a, core_velocities(params, torques))
    assert np.std(a - core_velocities(dict(params, velocity_noise_variance=0.0), torques)) > 0.05


def test_malformed_and_unstamped_commands_never_step_the_sim_and_are_counted(launch, test_node):
    params = dict(BASE, duration=0.2)
    torques = torque_sequence(20)
    replies = torques.tolist()
    bad = {3: [1.0, 2.0], 7: [np.nan, 0.0, 0.0], 8: [0.0, np.inf, 0.0], 12: [],
           14: [1e4, 0.0, 0.0]}
    for k, reply in bad.items():
        replies[k] = (reply, replies[k])      # the bad one first, then the good one
    unstamped = test_node.publisher('/effort_controller/commands', Float64MultiArray)
    unstamped.publish(Float64MultiArray(data=[1.0, 2.0, 3.0]))   # before state 0
    states, diags = run_lockstep(launch, test_node, params, replies)
    received = np.array([s.velocity for s in states])
    # the rejected commands never stepped the sim: the good torques did, each once
    assert np.array_equal(received, core_velocities(params, torques))
    final = diags[-1]
    assert final['rejected_commands.size'] == '2'
    assert final['rejected_commands.non_finite'] == '2'
    assert final['rejected_commands.bound'] == '1'       # 1e4 > 10 x 97.6 N m
    assert int(final['rejected_commands']) >= len(bad)


@pytest.mark.parametrize('safe_stop', ['brake', 'zero_torque'])
def test_realtime_silent_controller_leads_to_safe_stop(launch, test_node, safe_stop):
    params = dict(mode='realtime', velocity_noise_variance=0.0, command_timeout=0.3,
                  diagnostics_period=0.1, initial_position=[0.0, 0.5, 0.0], safe_stop=safe_stop,
                  min_state_subscribers=0)     # this test reads the ground truth only
    truth = test_node.collect('/puma/ground_truth', JointState, depth=10000)
    diagnostics = test_node.collect('/diagnostics', DiagnosticArray)
    publisher = test_node.publisher('/effort_controller/commands', Float64MultiArray)
    process = launch('puma_sim', 'puma_sim', params=params)
    test_node.wait_for_subscribers('/effort_controller/commands', STARTUP)
    sending = {'on': True, 'sent': 0}

    def send():
        if sending['on'] and truth.messages:
            stamp = stamp_to_ns(truth.messages[-1].header.stamp)
            publisher.publish(encode_command([1.0, 2.0, 0.5], stamp, 'test'))   # it falls
            sending['sent'] += 1

    timer = test_node.node.create_timer(0.01, send)
    wait_for(lambda: any(np.abs(m.velocity).max() > 0.05 for m in truth.messages), 20,
             what='the arm moving under commands')
    # The commands must have been taken (state running) before they stop: with
    # safe_stop zero_torque the arm also moves before the first command arrives.
    wait_for(lambda: any(_diag(m)['state'] == 'running' for m in diagnostics.messages), 20,
             what='the sim running on the commands')
    sending['on'] = False
    timer.cancel()
    wait_for(lambda: any(_diag(m)['state'] == 'safe_stop' and int(_diag(m)['safe_stops']) >= 1
                         for m in diagnostics.messages), 10, what='safe stop in diagnostics')
    count = len(truth)
    wait_for(lambda: len(truth) >= count + 5, 5, what='states after the stop')
    latest = truth.messages[-1]
    np.testing.assert_array_equal(latest.effort, [0.0, 0.0, 0.0])
    if safe_stop == 'brake':
        np.testing.assert_array_equal(latest.velocity, [0.0, 0.0, 0.0])    # brakes engaged
    else:
        assert np.abs(latest.velocity).max() > 0.0                         # it keeps falling
    assert process.running()


def test_starts_alone_with_the_default_params_file(launch, test_node):
    """``puma_sim --ros-args --params-file config/puma_sim.yaml`` (+ a short duration)."""
    from ros_harness import CONFIG_DIR
    controller = LockstepController(test_node, [[0.0, 0.0, 0.0]] * 5)
    process = launch('puma_sim', 'puma_sim', params_file=CONFIG_DIR / 'puma_sim.yaml',
                     params={'duration': 0.05})
    assert process.wait(timeout=STARTUP + 10) == 0, process.output()
    states = controller.received()
    assert len(states) == 6
    # default noise variance 0.01: the measured velocity of the arm at rest is noise
    assert 0.0 < np.abs(states[0].velocity).max() < 1.0


def test_position_measurement_is_published_only_when_configured(launch, test_node):
    # noise on both streams, so that publishing the true state instead of the
    # measurement (or one stream's noise on the other) fails
    truth = test_node.collect('/puma/ground_truth', JointState)
    params = dict(BASE, duration=0.05, publish_position=True, initial_position=[0.1, 0.2, 0.3],
                  position_noise_variance=1e-4, velocity_noise_variance=0.01, noise_seed=7)
    torques = torque_sequence(5)
    states, _ = run_lockstep(launch, test_node, params, torques.tolist())
    truth.wait_for_count(6, timeout=10)
    sim = ArmSimulator(SimulatorConfig.from_dict(params))
    expected = [sim.measured_position]
    for tau in torques:
        sim.step(tau)
        expected.append(sim.measured_position)
    measured = np.array([s.position for s in states])
    true = np.array([t.position for t in truth.messages[:6]])
    assert np.array_equal(measured, np.array(expected))          # the core's noisy draw
    np.testing.assert_array_equal(true[0], [0.1, 0.2, 0.3])
    error = measured - true
    assert np.all(error != 0.0)                                  # not the true position
    assert 0.003 < np.std(error) < 0.03                          # std 0.01 rad, not 0.1 (velocity)


def test_lockstep_startup_timeout_publishes_state_0_without_controller(launch, test_node):
    """No command publisher: after startup_timeout state 0 goes out anyway, then the
    sim waits for u(0) and says so in /diagnostics (a wall-clock status while stalled)."""
    diagnostics = test_node.collect('/diagnostics', DiagnosticArray)
    process = launch('puma_sim', 'puma_sim',
                     params=dict(BASE, startup_timeout=1.0, diagnostics_period=0.2))
    wait_for(lambda: any(m.status[0].message == 'waiting for command u(0)'
                         for m in diagnostics.messages), STARTUP, what='stall diagnostics')
    assert 'startup_timeout' in process.output()
    stalled = [m for m in diagnostics.messages if m.status[0].message.startswith('waiting for')]
    assert all(_diag(m)['sample'] == '0' for m in stalled)


def test_lockstep_waits_for_its_ground_truth_reader(launch, test_node):
    """min_truth_subscribers 1: a state reader and a commander are not enough; state 0
    goes out once /puma/ground_truth and /clock have a reader (a recorder's, in a run)."""
    controller = LockstepController(test_node, torque_sequence(60))
    process = launch('puma_sim', 'puma_sim',
                     params=dict(BASE, min_truth_subscribers=1, diagnostics_period=0.05))
    wait_for(lambda: 'ground truth and clock 0 of 1' in process.output(), STARTUP,
             what='the sim saying it waits for a ground-truth reader')
    assert controller.received() == []
    truth = test_node.collect('/puma/ground_truth', JointState)
    test_node.collect('/clock', Clock)
    wait_for(lambda: len(controller.received()) >= 51 and len(truth) >= 51, STARTUP,
             what='the run once its ground truth is read')
    assert stamp_to_ns(truth.messages[0].header.stamp) == 0      # none published before


def test_bad_parameter_exits_non_zero_naming_it(launch):
    process = launch('puma_sim', 'puma_sim', params={'substeps': -1})
    assert process.wait(timeout=STARTUP) == 2
    assert "'substeps'" in process.output()


def _set(test_node, name, value):
    client = test_node.node.create_client(SetParameters, '/puma_sim/set_parameters')
    wait_for(lambda: client.wait_for_service(timeout_sec=0.1), STARTUP, what='set_parameters')
    request = SetParameters.Request(parameters=[Parameter(
        name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value))])
    # A service response sent before the client's response reader is matched is
    # lost (a known DDS service race): send the (idempotent) request again.
    for _ in range(5):
        future = client.call_async(request)
        try:
            wait_for(future.done, 2.0, what='set_parameters response')
            break
        except TimeoutError:
            continue
    wait_for(future.done, 2.0, what='set_parameters response')
    return future.result().results[0]


@pytest.mark.parametrize('name, value, allowed', [
    ('velocity_noise_variance', 0.02, True),
    ('velocity_noise_variance', -1.0, False),
    ('sample_time', 0.02, False),
])
def test_runtime_parameter_changes(launch, test_node, name, value, allowed):
    launch('puma_sim', 'puma_sim', params=dict(BASE, duration=0.0))
    result = _set(test_node, name, value)
    assert result.successful == allowed, result.reason
