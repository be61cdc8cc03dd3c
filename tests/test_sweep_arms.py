"""sernn-experiment sweep over arm scenario files: the arm's tuning under catalogue entries."""

import pytest

from sernn_experiment.sweep import _run_one, _with_arm_tuning, per_arm

TUNED = {'pd_kp': [10.0, 20.0], 'pd_kd': [1.0, 2.0], 'dither_amplitude': [0.1, 0.2]}


def test_the_arm_tuning_replaces_the_puma3_gains_only_under_the_hand_tuned_presets():
    pd = _with_arm_tuning({'preset': 'puma3', 'mode': 'pd'}, TUNED)
    assert pd == {'preset': 'puma3', 'mode': 'pd', 'pd_kp': [10.0, 20.0],
                  'pd_kd': [1.0, 2.0], 'dither_amplitude': [0.1, 0.2]}
    thesis = _with_arm_tuning({'preset': 'thesis'}, TUNED)
    assert 'dither_amplitude' not in thesis        # the thesis law has no dither
    assert thesis['pd_kp'] == [10.0, 20.0]
    # an entry's own value wins over the arm's
    assert _with_arm_tuning({'preset': 'puma3', 'pd_kp': 5.0}, TUNED)['pd_kp'] == 5.0
    # nothing per arm: the default (and an entry without a preset) never takes them
    assert _with_arm_tuning({'preset': 'default', 'mode': 'pd'}, TUNED) == {
        'preset': 'default', 'mode': 'pd'}
    assert _with_arm_tuning({'mode': 'pd'}, TUNED) == {'mode': 'pd'}


def test_a_tuned_pd_section_is_validated_and_kept_by_the_scenario():
    from sernn_experiment.scenario import load_scenario
    arm = load_scenario('arm_ur5')
    assert len(arm.tuned_pd['pd_kp']) == 6 and arm.controller['preset'] == 'default'
    assert arm.with_changes(seed=3).tuned_pd == arm.tuned_pd
    import pathlib
    import yaml
    d = yaml.safe_load(pathlib.Path(arm.source).read_text())
    d['tuned_pd'] = {'Q': [1.0]}
    with pytest.raises(ValueError, match=r"tuned_pd keys \['Q'\]"):
        type(arm).from_dict(d)
    d['tuned_pd'] = {'pd_kp': [-1.0]}
    with pytest.raises(ValueError, match="tuned_pd: 'pd_kp'"):
        type(arm).from_dict(d)


def test_an_arm_without_tuned_pd_runs_the_default_and_asks_for_it_under_the_pd(tmp_path):
    # a user's own arm: nothing tuned, so the scenario loads and the default runs; the
    # hand-tuned baselines name the missing section instead of the PUMA 3's gains
    import yaml
    from sernn_experiment.sweep import _scenario
    from test_urdf_arm import TWO_LINK
    path = tmp_path / 'arm_two_link.yaml'
    path.write_text(yaml.safe_dump({'sim': {'arm_model': 'urdf', 'robot_description': TWO_LINK},
                                    'reference': {'joints': [{'profile': 'hold'}] * 2}}))
    assert _scenario((str(path), 'ref_relative_sines', 'loq_default', 1, 1.0)).tuned_pd == {}
    with pytest.raises(ValueError, match='needs a tuned_pd section'):
        _scenario((str(path), 'ref_relative_sines', 'pd', 1, 1.0))


def test_sweep_runs_an_arm_scenario_and_tabulates_it(tmp_path):
    """A 2-joint URDF arm with a limit-relative reference: each baseline tracks, per-arm row."""
    import yaml
    from test_urdf_arm import TWO_LINK
    path = tmp_path / 'arm_two_link.yaml'
    path.write_text(yaml.safe_dump({
        'sim': {'arm_model': 'urdf', 'robot_description': TWO_LINK,
                'velocity_noise_variance': 0.01, 'payload_mass': 0.3,
                'payload_pickup_time': 2.0},
        'tuned_pd': {'pd_kp': [600.0, 150.0], 'pd_kd': [20.0, 5.0], 'dither_amplitude': [0.0]},
        'reference': {'joints': [{'profile': 'hold'}] * 2}}))
    records = [_run_one((str(path), 'ref_relative_sines', c, 1, 4.0))
               for c in ('pd', 'computed_torque')]
    assert [r['error'] for r in records] == ['', '']
    rows = per_arm(records)
    assert [(r['condition'], r['controller'], r['runs'], r['diverged']) for r in rows] == [
        (str(path), 'computed_torque', 1, 0), (str(path), 'pd', 1, 0)]
    for r in rows:
        assert r['true'] < 0.1                                 # bounded, tracking
    assert rows[0]['true'] < 1.5 * rows[0]['floor']           # the oracle at the floor
    assert rows[1]['true'] == pytest.approx(records[0]['metrics']['rms_true_position'])
