"""Snapshot k-1 in the law (what the realtime node without snapshot_wait uses).

``advance_snapshot`` must give the identifier's own a-priori error E_o(k) from
snapshot k-1, y(k-1), u(k-1) and y(k), scaled or not; and the in-process
``snapshot_lag`` option must change what the law sees and nothing else.
"""

import numpy as np
import pytest

from loq_controller.delay_compensation import advance_snapshot
from sernn_experiment.closed_loop import build_controller, build_identifier, run_scenario
from sernn_experiment.scenario import load_scenario
from sernn_ident.guarded_step import GuardedIdentifier


@pytest.mark.parametrize('scaling', ['none', 'auto'])
def test_advanced_snapshot_has_the_identifiers_own_next_prediction_error(scaling):
    scenario = load_scenario('thesis_7_4_2_realtime').with_changes(
        identifier={'overrides': {'network': 'single_layer', 'estimator': 'srls',
                                  'scaling': scaling}})
    net = build_identifier(scenario)
    identifier = GuardedIdentifier(net, 1e6, 1e12)
    activation = build_controller(scenario, None).activation    # the law's g
    rng = np.random.default_rng(7)
    P = 3
    y_prev = u_prev = snapshot_prev = None
    compared = stale_differs = 0
    for k in range(300):
        y = 0.8 * np.sin(0.03 * k + np.arange(P)) + 0.05 * rng.standard_normal(P)
        u = 40.0 * np.cos(0.05 * k + np.arange(P)) + 5.0 * rng.standard_normal(P)
        identifier.step(y, u_prev)
        snapshot = identifier.snapshot()
        # scaling auto calibrates its scales over the first samples (no scale blocks, no
        # model yet): compared from the first pair of scaled snapshots on
        calibrated = scaling == 'none' or (snapshot_prev is not None and all(
            'y_scale' in s.keys() for s in (snapshot_prev, snapshot)))
        if snapshot_prev is not None and k > 1 and calibrated:
            advanced = advance_snapshot(snapshot_prev, y_prev, u_prev, y, activation)
            np.testing.assert_allclose(np.ravel(advanced['E_o']), np.ravel(snapshot['E_o']),
                                       rtol=1e-9, atol=1e-12)
            np.testing.assert_array_equal(advanced['A'], snapshot_prev['A'])   # W(k-1) kept
            compared += 1
            stale_differs += not np.allclose(np.ravel(snapshot_prev['E_o']),
                                             np.ravel(snapshot['E_o']))
        y_prev, u_prev, snapshot_prev = y, u, snapshot
    assert compared > 190
    assert stale_differs == compared      # snapshot k-1's own E_o would fail the comparison


def test_snapshot_lag_changes_the_delayed_run_and_is_refused_by_name():
    controller = {'delay_compensation': 'predict'}
    runs = {lag: run_scenario('thesis_7_4_2_realtime', seed=2, duration=1.5, command_delay=1,
                              controller=controller, snapshot_lag=lag)
            for lag in (None, 'previous')}
    own, previous = runs[None].log, runs['previous'].log
    # sample 0 uses its own snapshot either way; the law differs from sample 1 on
    np.testing.assert_array_equal(own['u'][0], previous['u'][0])
    assert not np.allclose(own['u'][1:], previous['u'][1:])
    with pytest.raises(ValueError, match='snapshot_lag'):
        run_scenario('thesis_7_4_2_realtime', duration=0.1, command_delay=1,
                     snapshot_lag='late')
