"""sernn-experiment sweep over arm scenario files: the arm's tuning under catalogue entries."""

import pytest

from sernn_experiment.sweep import _run_one, _with_arm_tuning, per_arm

ARM = {'preset': 'default', 'pd_kp': [10.0, 20.0], 'pd_kd': [1.0, 2.0],
       'dither_amplitude': [0.1, 0.2], 'Q': [1.0, 1.0]}


def test_arm_tuning_is_kept_unless_the_preset_sets_it():
    pd = _with_arm_tuning({'preset': 'default', 'mode': 'pd'}, ARM)
    assert pd == {'preset': 'default', 'mode': 'pd', 'pd_kp': [10.0, 20.0],
                  'pd_kd': [1.0, 2.0], 'dither_amplitude': [0.1, 0.2]}     # Q: not tuning
    thesis = _with_arm_tuning({'preset': 'thesis'}, ARM)
    assert 'dither_amplitude' not in thesis        # the thesis law has no dither
    assert thesis['pd_kp'] == [10.0, 20.0]
    # an entry's own value wins over the arm's
    assert _with_arm_tuning({'preset': 'default', 'pd_kp': 5.0}, ARM)['pd_kp'] == 5.0


def test_sweep_runs_an_arm_scenario_and_tabulates_it(tmp_path):
    """A 2-joint URDF arm with a limit-relative reference: each baseline tracks, per-arm row."""
    import yaml
    from test_urdf_arm import TWO_LINK
    path = tmp_path / 'arm_two_link.yaml'
    path.write_text(yaml.safe_dump({
        'sim': {'arm_model': 'urdf', 'robot_description': TWO_LINK,
                'velocity_noise_variance': 0.01, 'payload_mass': 0.3,
                'payload_pickup_time': 2.0},
        'controller': {'preset': 'default', 'pd_kp': [600.0, 150.0], 'pd_kd': [20.0, 5.0],
                       'dither_amplitude': [0.0]},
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
