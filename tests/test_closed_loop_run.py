"""The in-process closed loop: node order, determinism, tracking, scenarios, metrics, sweep."""

import json

import numpy as np
import pytest

from sernn_experiment.closed_loop import build_identifier, run_scenario
from sernn_experiment.metrics import compute_metrics
from sernn_experiment.scenario import Scenario, list_scenarios, load_scenario


def test_all_scenarios_load():
    names = list_scenarios()
    assert {'thesis_7_4_1', 'thesis_7_4_2'} <= set(names) and len(names) >= 5
    from puma_sim.config import SimulatorConfig
    from puma_sim.urdf_arm import EXAMPLE_ROBOTS, example_robots_installed
    for name in names:
        if name.startswith('arm_') and not example_robots_installed() and any(
                name == f'arm_{robot}' for robot in EXAMPLE_ROBOTS):
            continue                     # that arm's URDF is an optional extra
        sc = load_scenario(name)
        sim = SimulatorConfig.from_dict(sc.sim)
        assert sc.controller['q0'] == sim.initial_position.tolist()
        limit = sim.effort_limit.tolist()
        assert sc.controller['torque_limit'] == limit       # the arm's, as the sim's
        if sc.sim.get('arm_model', 'puma3') == 'puma3':
            assert limit == [97.6, 186.4, 89.4]


def test_short_run_tracks_within_bound():
    """7.4.1, 3 s: the default LOQ controller tracks within 0.02 rad RMS after 0.5 s."""
    result = run_scenario('thesis_7_4_1', duration=3.0)
    m = result.metrics
    assert not m['diverged'] and not m['saturated_long']
    assert m['rms_true_position'] < 0.02, m
    assert result.log['phase'][-1] == 2            # LOQ in charge at the end


def test_same_seed_gives_identical_torques_and_other_seed_does_not():
    a = run_scenario('thesis_7_4_2', seed=5, duration=1.5).log['u']
    b = run_scenario('thesis_7_4_2', seed=5, duration=1.5).log['u']
    c = run_scenario('thesis_7_4_2', seed=6, duration=1.5).log['u']
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_loop_feeds_the_identifier_in_node_order():
    """Replaying the logged y(k) and u(k-1) through a fresh identifier in the
    sernn_ident node's order (predict(u(k-1)) then update(y(k))) reproduces the
    E_o(k) the controller was given."""
    sc = load_scenario('thesis_7_4_2').with_changes(duration=1.0, seed=2)
    result = run_scenario(sc)
    log = result.log
    net = build_identifier(sc)
    for k in range(len(log['t'])):
        if k > 0:
            net.predict(log['applied'][k - 1])
        net.update(log['ydot'][k], y_des=log['qd_d'][k])
        np.testing.assert_array_equal(net.prediction_error, log['E_o'][k])


def test_pd_and_oracle_run_and_the_thesis_law_is_reported_not_hidden():
    for ctrl in ({'mode': 'pd'}, {'mode': 'computed_torque'}, {'preset': 'thesis'}):
        m = run_scenario('thesis_7_4_1', duration=1.0, controller=ctrl).metrics
        for key in ('diverged', 'rms_true_position', 'torque_rms', 'dead_reckoning_floor'):
            assert key in m


@pytest.mark.parametrize('change, key', [
    ({'bogus': 1}, 'bogus'),
    ({'controller': {'Ts': 0.02}}, 'Ts'),
    ({'controller': {'rho': -1}}, 'rho'),
    ({'identifier': {'overrides': {'network': 'two_layer'}}}, 'network'),
    ({'duration': 0}, 'duration'),
])
def test_invalid_scenarios_name_the_key(change, key):
    d = load_scenario('thesis_7_4_1').to_dict()
    for k, v in change.items():
        if isinstance(v, dict) and isinstance(d.get(k), dict):
            d[k].update(v)
        else:
            d[k] = v
    for derived in ('Ts', 'q0', 'torque_limit', 'activation_a', 'activation_b', 'dither_seed',
                    'n_joints'):
        if derived not in change.get('controller', {}):
            d['controller'].pop(derived, None)
    d['sim'].pop('noise_seed', None)
    with pytest.raises(ValueError, match=key):
        Scenario.from_dict(d)


def _log(K=200, Ts=0.01, P=3):
    t = np.arange(K) * Ts
    z = np.zeros((K, P))
    return {'t': t, 'q': z.copy(), 'qd': z.copy(), 'Y': z.copy(), 'q_d': z.copy(),
            'qd_d': z.copy(), 'u': z.copy()}


def test_metrics_on_a_hand_made_log():
    log = _log()
    log['q'][:, 0] = 0.1                     # constant 0.1 rad error on joint 1
    log['Y'][:, 0] = 0.1
    log['u'][:80, 1] = 186.4                 # 0.8 s at the joint-2 limit
    m = compute_metrics(log, 0.01, [97.6, 186.4, 89.4])
    assert m['rms_true_position'] == pytest.approx(0.1 / np.sqrt(3))
    assert m['rms_true_position_j1'] == pytest.approx(0.1)
    assert m['dead_reckoning_floor'] == 0.0
    assert m['saturated_long'] and m['longest_saturation'] == pytest.approx(0.8)
    assert m['time_to_reach'] == float('inf') and not m['diverged']
    log['q'][150, 2] = 2.0
    assert compute_metrics(log, 0.01, [97.6, 186.4, 89.4])['diverged']


def test_payload_compensation_time():
    log = _log(K=600)
    t = log['t']
    bump = (t >= 3.0) & (t < 3.4)             # error 0.05 rad for 0.4 s after pick-up
    log['Y'][bump, 1] = 0.05
    m = compute_metrics(log, 0.01, [97.6, 186.4, 89.4], pickup_time=3.0)
    # 0.2 s moving RMS falls below 0.005 rad 0.2 s after the bump ends
    assert 0.4 <= m['payload_compensation_time'] <= 0.65
    assert compute_metrics(_log(K=600), 0.01, [97.6, 186.4, 89.4],
                           pickup_time=3.0)['payload_compensation_time'] == 0.0


def test_sweep_quick_writes_markdown_and_json(tmp_path):
    from sernn_experiment import sweep
    from sernn_experiment.sweep_catalogue import CONTROLLERS
    rc = sweep.main(['--seeds', '1', '--duration', '0.7', '--workers', '1',
                     '--references', 'thesis_7_4_1', '--out', str(tmp_path)])
    assert rc == 0
    data = json.loads((tmp_path / 'sweep.json').read_text())
    assert len(data['runs']) == 2 * len(CONTROLLERS)
    assert not any(r['error'] for r in data['runs'])
    text = (tmp_path / 'sweep.md').read_text()
    assert '| 7.4.2 | loq_default |' in text
    # the smoothness table (issue 17): the PD row's per-joint dU medians are its runs' values
    assert '## Torque smoothness' in text
    pd_run, = (r for r in data['runs'] if r['controller'] == 'pd' and r['condition'] == '7.4.2')
    du = ' / '.join(format(pd_run['metrics'][f'du_rms_j{j}'], '.3g') for j in (1, 2, 3))
    assert any(line.startswith('| 7.4.2 | pd | 1 |') and du in line for line in text.splitlines())


def test_payload_effect_counterfactual():
    from sernn_experiment.closed_loop import payload_effect
    sc = load_scenario('thesis_7_4_2').with_changes(duration=4.0, seed=3)
    eff = payload_effect(sc)
    assert np.isfinite(eff['payload_excess_peak']) and eff['payload_excess_peak'] < 0.05
    assert eff['with_payload']['payload_compensation_time'] == \
        eff['with_payload']['payload_compensation_time']          # computed (not nan)
    assert np.isnan(eff['without_payload']['payload_compensation_time'])
