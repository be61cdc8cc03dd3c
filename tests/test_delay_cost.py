"""sernn_experiment.delay_cost (scripts/bench_delay.py): the runs and arithmetic of its table."""

import math

import pytest

from sernn_experiment.delay_cost import _controller, delay_cost_run, delay_cost_tasks, summarise


def test_laws_take_their_gains_from_the_scenarios():
    # the lockstep scenario's PD (the controller's defaults) and the retuned joint 3 only
    assert _controller('pd_lockstep_gains', 'thesis_7_4_2') == {
        'mode': 'pd', 'pd_kp': [3000.0, 6000.0, 300.0], 'pd_kd': [100.0, 200.0, 3.0]}
    assert _controller('pd_retuned', 'thesis_7_4_2') == {
        'mode': 'pd', 'pd_kp': [3000.0, 6000.0, 100.0], 'pd_kd': [100.0, 200.0, 1.0]}
    tasks = delay_cost_tasks(['pd'], [1, 2], duration=2.0)
    assert [t[0] for t in tasks] == ['reference', 'reference'] + ['pd'] * 4
    assert {(t[2], t[4]) for t in tasks if t[0] == 'reference'} == {('thesis_7_4_2', 0)}
    assert [(t[3], t[4]) for t in tasks if t[0] == 'pd'] == [(1, 0), (1, 1), (2, 0), (2, 1)]
    assert all(t[2] == 'thesis_7_4_2_realtime' for t in tasks if t[0] == 'pd')
    extra = delay_cost_tasks([], [1], duration=2.0, extra={'soft': {'mode': 'pd', 'R': [1.0]}})
    assert [(t[0], t[1], t[4]) for t in extra[1:]] == [
        ('soft', {'mode': 'pd', 'R': [1.0]}, 0), ('soft', {'mode': 'pd', 'R': [1.0]}, 1)]


def test_one_sample_delay_breaks_the_lockstep_tuned_pd_but_not_computed_torque():
    # joint 3's kd 3 (one sample's velocity error about removed per sample) is
    # stable at once and unstable one sample late; computed torque's model
    # predicts the state the command meets, so it loses little
    tasks = delay_cost_tasks(['pd_lockstep_gains', 'computed_torque'], [1], duration=2.0)
    pd, ct = summarise([delay_cost_run(task) for task in tasks])
    assert (pd['diverged_lockstep'], pd['diverged_delayed']) == (0, 1)
    assert math.isinf(pd['own_median'])
    assert (ct['diverged_lockstep'], ct['diverged_delayed']) == (0, 0)
    assert 1.0 < ct['own_median'] < 1.3


def test_summarise_ratios_per_seed_and_a_diverged_run_as_inf():
    def m(rms, diverged=False, fallbacks=None):
        return {'rms_true_position': rms, 'diverged': diverged, 'fallbacks': fallbacks}
    results = [('reference', 1, 0, m(0.02)), ('reference', 2, 0, m(0.04)),
               ('loq', 1, 0, m(0.03)), ('loq', 1, 1, m(0.06, fallbacks=2)),
               ('loq', 2, 0, m(0.04)), ('loq', 2, 1, m(0.5, diverged=True, fallbacks=1))]
    row, = summarise(results)
    assert row['own'] == [pytest.approx(2.0), math.inf]
    assert row['reference'] == [pytest.approx(3.0), math.inf]
    assert row['rms_lockstep'] == pytest.approx(0.035)
    assert (row['within_1_5'], row['diverged_lockstep'], row['diverged_delayed']) == (0, 0, 1)
    assert row['fallbacks_delayed'] == [2, 1]


def test_the_true_velocity_oracle_removes_exactly_the_measurement_noise():
    # fed to both, the noisy scenario is its noise-free twin bit for bit; fed to one, not
    import numpy as np
    from sernn_experiment.closed_loop import run_scenario
    both = run_scenario('thesis_7_4_2', seed=1, duration=1.0,
                        true_velocity=('identifier', 'controller')).log
    quiet = run_scenario('thesis_7_4_2', seed=1, duration=1.0,
                         sim={'velocity_noise_variance': 0.0}).log
    one = run_scenario('thesis_7_4_2', seed=1, duration=1.0, true_velocity=('identifier',)).log
    assert np.array_equal(both['u'], quiet['u']) and np.array_equal(both['q'], quiet['q'])
    assert not np.array_equal(one['u'], quiet['u'])
    with pytest.raises(ValueError, match='estimator'):
        run_scenario('thesis_7_4_2', seed=1, duration=0.1, true_velocity=('estimator',))


def test_a_law_can_carry_the_true_velocity_oracle():
    task = ('oracle', {'_true_velocity': ['identifier', 'controller']}, 'thesis_7_4_2', 1, 0, 1.0)
    _, _, _, oracle = delay_cost_run(task)
    _, _, _, quiet = delay_cost_run(('quiet', {}, 'thesis_7_4_2', 1, 0, 1.0))
    assert oracle['rms_true_position'] < quiet['rms_true_position']


def test_the_realtime_scenarios_reset_period_is_what_holds_its_delayed_loop():
    # docs/method.md 8, "Resetting the covariance less often": seed 8, 10 s, in process.
    # With the scenario's 200 updates between resets the delayed loop stays within
    # 1.5x of its own lockstep run (measured 1.31x); with the thesis's 35 it does not
    # (3.1x: joint 3's identified A_33 drifts to about 2.3 against 0.76 in lockstep)
    # Measured with the controller the scenario had then (the puma3 start-up PD lowered
    # by hand, the identifier unscaled); the default controller the scenario has since
    # holds with either period on this seed (1.19x with 200, 1.03x with 35).
    from sernn_experiment.closed_loop import run_scenario
    from sernn_experiment.scenario import load_scenario
    scenario = load_scenario('thesis_7_4_2_realtime')
    assert scenario.identifier['overrides']['reset_period'] == 200
    hand_tuned = {'preset': 'puma3', 'pd_kp': [1500.0, 3000.0, 60.0], 'pd_kd': [50.0, 100.0, 0.6]}

    def rms(reset_period, delay):
        return run_scenario(
            scenario, seed=8, duration=10.0, command_delay=delay,
            controller=dict(hand_tuned, **({'delay_compensation': 'predict'} if delay else {})),
            identifier={'overrides': {'reset_period': reset_period, 'scaling': 'none'}},
        ).metrics['rms_true_position']
    assert rms(200, 1) < 1.5 * rms(200, 0)
    assert rms(35, 1) > 2.0 * rms(35, 0)


def test_a_law_can_carry_identifier_overrides():
    # the '_identifier' key reaches the identifier (the reset table of method.md 8)
    law = {'_identifier': {'reset_period': 35}}
    _, _, _, changed = delay_cost_run(('r35', law, 'thesis_7_4_2_realtime', 8, 1, 2.0))
    _, _, _, shipped = delay_cost_run(('loq', {}, 'thesis_7_4_2_realtime', 8, 1, 2.0))
    assert law == {'_identifier': {'reset_period': 35}}          # not consumed
    assert changed['rms_true_position'] != shipped['rms_true_position']
