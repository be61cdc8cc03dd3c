"""The realtime rules without ROS: the sim's command latch, the run's timing summary,
the controller's one-sample-ahead prediction, and the runner honouring ``sim.mode``.

Every expected number is derived by hand in the comments.
"""

import numpy as np
import pytest
from loq_controller.controller import ControllerConfig, LoqController
from loq_controller.delay_compensation import OneSampleAhead, positions_ahead, predict_velocity
from loq_controller.references import Reference
from puma_sim.command_latch import CommandLatch
from sernn_experiment.realtime_timing import realtime_timing
from sernn_ident.activation import Activation

U1, U2, U3 = np.array([1.0, 0, 0]), np.array([2.0, 0, 0]), np.array([3.0, 0, 0])


def test_delay_one_applies_the_command_of_the_previous_state_and_counts_misses():
    latch = CommandLatch(3, delay=1)
    # tick publishing state 1 latches the period 1 -> 2, due: the answer to state 0
    latch.receive(U1, 0, 2_000_000)
    assert np.array_equal(latch.latch(0), U1) and latch.missed_deadlines == 0
    # nothing for state 1 by the tick of state 2: U1 held (1 held, 1 missed)
    assert np.array_equal(latch.latch(1), U1)
    assert (latch.held_commands, latch.missed_deadlines) == (1, 1)
    # the answer to state 1 arrives after its latch: late by 1 sample
    latch.receive(U2, 1, 12_000_000)
    assert (latch.late_commands, latch.max_command_lateness) == (1, 1)
    # latch due 2: only the (older) answer to 1 is there: applied late
    assert np.array_equal(latch.latch(2), U2)
    assert (latch.applied_late, latch.missed_deadlines) == (1, 2)
    # on time again
    latch.receive(U3, 3, 1_000_000)
    assert np.array_equal(latch.latch(3), U3)
    assert latch.as_values() == {'held_commands': 1, 'applied_late': 1, 'missed_deadlines': 2,
                                 'late_commands': 1, 'max_command_lateness': 1,
                                 'revised_commands': 0, 'late_revisions': 0}
    assert latch.records == [[0, 2_000_000, 0], [1, 12_000_000, 1], [3, 1_000_000, 0]]


def test_two_commands_in_one_period_the_newest_acts_and_a_stop_forgets_it():
    latch = CommandLatch(3, delay=0)
    latch.receive(U1, 4, 0)
    latch.receive(U2, 5, 0)
    assert np.array_equal(latch.latch(5), U2) and latch.missed_deadlines == 0
    latch.stop()
    assert latch.applied_sample is None and not latch.applied.any()
    # in the safe stop nothing is counted
    latch.latch(6, running=False)
    assert latch.missed_deadlines == 0


def test_a_revision_replaces_the_command_until_its_latch_and_not_after():
    latch = CommandLatch(3, delay=1)
    latch.receive(U1, 0, 2_000_000)
    assert latch.revise(U2, 0)                 # before the latch of state 0's answer
    assert np.array_equal(latch.latch(0), U2) and latch.applied_sample == 0
    latch.receive(U3, 1, 1_000_000)
    assert np.array_equal(latch.latch(1), U3)
    assert not latch.revise(U1, 1)             # after its latch: the first one acts
    assert not latch.revise(U1, 7)             # a sample never answered
    assert np.array_equal(latch.latch(2), U3)  # held: nothing new
    assert (latch.revised_commands, latch.late_revisions) == (1, 2)
    # the latency recorded is the first command's (the one that met the deadline)
    assert latch.records == [[0, 2_000_000, 0], [1, 1_000_000, 0]]
    assert latch.missed_deadlines == 1


def test_timing_summary_of_a_synthetic_log():
    # latencies 1, 2, ..., 10 ms and one unknown (-1: not counted)
    records = [[k, (k + 1) * 1_000_000, 0] for k in range(10)] + [[10, -1, 2]]
    statistics = {'samples': 20, 'realtime': {
        'sample_time': 0.01, 'speed_factor': 1.0, 'command_delay': 1, 'commands': records,
        'missed_deadlines': 5, 'held_commands': 3, 'applied_late': 2, 'late_commands': 4,
        'max_command_lateness': 2, 'overrun_ticks': 1, 'safe_stops': 0,
        'revised_commands': 6, 'late_revisions': 1}}
    timing = realtime_timing(statistics)
    # linear interpolation over the sorted 1..10: p50 at rank 4.5 -> 5.5;
    # p99 at rank 0.99 * 9 = 8.91 -> 9 + 0.91 * (10 - 9) = 9.91
    assert timing['latency_ms']['p50'] == pytest.approx(5.5)
    assert timing['latency_ms']['p99'] == pytest.approx(9.91)
    assert timing['latency_ms']['max'] == pytest.approx(10.0)
    assert timing['commands'] == 11
    assert timing['missed_deadlines'] == 5 and timing['missed_deadline_fraction'] == 0.25
    assert realtime_timing({'samples': 3}) is None           # a lockstep run


def test_one_sample_ahead_prediction_by_hand():
    act = Activation(1.0, 3.0)
    snapshot = {'A': np.eye(2) * 0.5, 'B': np.array([[0.2, 0.0], [0.0, 0.1]]),
                'C': np.eye(2), 'E_o': np.array([0.1, -0.1])}
    y, u = np.array([0.4, -0.2]), np.array([1.0, 2.0])
    # v = A^T y + B^T u + C^T E_o = [0.2 + 0.2 + 0.1, -0.1 + 0.2 - 0.1] = [0.5, 0.0]
    expected = 3.0 * np.tanh(0.5 * np.array([0.5, 0.0]))
    np.testing.assert_allclose(predict_velocity(snapshot, y, u, act), expected)
    np.testing.assert_array_equal(predict_velocity(None, y, u, act), y)     # held
    Y1, Y2 = positions_ahead(np.array([1.0]), np.array([2.0]), np.array([4.0]), 0.1)
    # Y(k+1) = 1 + 0.05 (2 + 4) = 1.3; Y(k+2) = 1 + 0.05 * 2 + 0.15 * 4 = 1.7
    assert (Y1[0], Y2[0]) == (pytest.approx(1.3), pytest.approx(1.7))


def test_which_joints_use_the_model_compare_and_threshold():
    act = Activation(1.0, 3.0)
    # A = C = 0: the model's ydot_hat(k+1) = 3 tanh(0.5 B^T u) = 3 tanh([0.2, 0.1]) whatever y
    snapshot = {'A': np.zeros((2, 2)), 'B': np.diag([0.4, 0.2]), 'C': np.zeros((2, 2)),
                'E_o': np.zeros(2)}
    u = np.array([1.0, 1.0])
    p = 3.0 * np.tanh(np.array([0.2, 0.1]))
    # joint 1: model error 0.2 (above the threshold 0.1), holding's 0.5;
    # joint 2: model error 0.05 (below it), holding's 0.01
    y1 = p + np.array([0.2, 0.05])
    y0 = y1 - np.array([0.5, 0.01])
    chosen = {}
    for trust in ('compare', 'threshold'):
        # window = Ts: the running means are the last squared errors
        ahead = OneSampleAhead(act, Ts=0.01, window=0.01, threshold=0.1, trust=trust)
        np.testing.assert_array_equal(ahead.predict(snapshot, y0, u), y0)   # no error yet
        chosen[trust] = ahead.predict(snapshot, y1, u)
    # compare: the model where its error is below holding's (joint 1), else held
    np.testing.assert_allclose(chosen['compare'], [p[0], y1[1]])
    # threshold: the model where its error RMS is below 0.1 (joint 2), else held
    np.testing.assert_allclose(chosen['threshold'], [y1[0], p[1]])
    with pytest.raises(ValueError, match="trust='both'"):
        OneSampleAhead(act, 0.01, 0.01, 0.1, trust='both')


def _pd_controller(delay_compensation):
    cfg = ControllerConfig.from_dict({'mode': 'pd', 'n_joints': 1, 'q0': [0.0],
                                      'pd_kp': [10.0], 'pd_kd': [1.0],
                                      'torque_limit': [100.0], 'dither_amplitude': [0.0],
                                      'delay_compensation': delay_compensation})
    reference = Reference.from_dict({'name': 'ramp', 'joints': [
        {'profile': 'sum_of_sines', 'onset': 0.0, 'components': [[1.0, 1.0, 0.0]]}]}, [0.0])
    return LoqController(cfg, reference), reference


def test_predict_computes_the_command_for_the_next_sample():
    # PD, no weights: ydot_hat(k+1) = ydot(k) (held), Y_hat(k+1) = Y(k) + Ts ydot(k)
    ahead, reference = _pd_controller('predict')
    plain, _ = _pd_controller('none')
    for ctrl in (ahead, plain):
        ctrl.compute(0, [0.0], None)
    u_ahead = ahead.compute(1, [0.5], None)[0]
    u_plain = plain.compute(1, [0.5], None)[0]
    Ts = 0.01
    Y1 = 0.5 * Ts * 0.5                      # trapezoid from ydot(0) = 0, ydot(1) = 0.5
    q_d, qd_d = reference(1 * Ts)
    assert u_plain == pytest.approx(10.0 * (q_d[0] - Y1) + 1.0 * (qd_d[0] - 0.5))
    q_d2, qd_d2 = reference(2 * Ts)
    Y2 = Y1 + 0.5 * Ts * (0.5 + 0.5)         # positions_ahead with ydot_hat = 0.5
    assert u_ahead == pytest.approx(10.0 * (q_d2[0] - Y2) + 1.0 * (qd_d2[0] - 0.5))
    assert ahead.last['Y'][0] == pytest.approx(Y1)          # the estimate stays measured
    # the diagnostics' reference is sample 1's (the tracking metrics compare q(1) with
    # it), the law's sample 2's
    assert ahead.last['q_d'][0] == q_d[0] and ahead.last['qd_d'][0] == qd_d[0]
    assert ahead.last['q_d_ahead'][0] == q_d2[0] and ahead.last['qd_d_ahead'][0] == qd_d2[0]


def test_auto_is_none_in_the_core_and_the_lockstep_loop_is_unchanged():
    auto, _ = _pd_controller('auto')
    none, _ = _pd_controller('none')
    for k, y in enumerate([0.0, 0.3, -0.2, 0.1]):
        assert auto.compute(k, [y], None)[0] == none.compute(k, [y], None)[0]


def test_the_runner_honours_the_scenarios_mode():
    from sernn_experiment.node_params import controller_parameters, sim_parameters
    from sernn_experiment.scenario import load_scenario
    realtime = load_scenario('thesis_7_4_2_realtime')
    lockstep = load_scenario('thesis_7_4_2')
    assert sim_parameters(realtime)['mode'] == 'realtime'
    assert sim_parameters(realtime)['command_delay'] == 1
    assert sim_parameters(lockstep)['mode'] == 'lockstep'
    assert 'loop_mode' not in controller_parameters(lockstep, 'ref.yaml')   # set by the writer


def test_write_node_params_gives_the_controller_the_sims_mode(tmp_path):
    import yaml
    from sernn_experiment.node_params import write_node_params
    from sernn_experiment.scenario import load_scenario
    for name, mode in (('thesis_7_4_2_realtime', 'realtime'), ('thesis_7_4_2', 'lockstep')):
        paths = write_node_params(load_scenario(name), tmp_path / name)
        ctrl = yaml.safe_load(paths['loq_controller'].read_text())
        sim = yaml.safe_load(paths['puma_sim'].read_text())
        assert ctrl['/**']['ros__parameters']['loop_mode'] == mode
        assert sim['/**']['ros__parameters']['mode'] == mode
