"""With signal scaling on, the lockstep nodes still give the in-process torques, bit for bit.

The identifier node publishes the scale blocks once its ``auto`` warm-up ends;
the controller node reads them (sernn_ident.scaling.snapshot_scales) as the
in-process loop does.
"""

import numpy as np
from test_lockstep_equals_in_process import DURATION, run_over_dds

from sernn_experiment.closed_loop import run
from sernn_experiment.scenario import load_scenario


def test_dds_torques_equal_in_process_torques_with_auto_scaling(launch, test_node, tmp_path):
    scenario = load_scenario('thesis_7_4_2').with_changes(
        duration=DURATION, seed=7,
        identifier={'overrides': {'scaling': 'auto', 'scaling_warmup': 30}})
    result = run(scenario)
    expected = result.log['u']
    plain = run(load_scenario('thesis_7_4_2').with_changes(duration=DURATION, seed=7)).log['u']
    assert not np.array_equal(expected[40:], plain[40:])     # the scales changed something
    torques, _ = run_over_dds(launch, test_node, scenario, tmp_path)
    samples = expected.shape[0]
    assert torques.shape[0] >= samples
    np.testing.assert_array_equal(torques[:samples], expected)


def test_dds_torques_equal_in_process_torques_with_input_taps(launch, test_node, tmp_path):
    """order_u 2, order_y 2: the snapshot's taps blocks (input_orders, delayed_input) travel
    over /sernn/weights and the controller node's law gives the in-process torques."""
    scenario = load_scenario('thesis_7_4_2').with_changes(
        duration=DURATION, seed=7, identifier={'overrides': {'order_u': 2, 'order_y': 2}})
    expected = run(scenario).log['u']
    plain = run(load_scenario('thesis_7_4_2').with_changes(duration=DURATION, seed=7)).log['u']
    assert not np.array_equal(expected, plain)        # the taps changed something
    torques, _ = run_over_dds(launch, test_node, scenario, tmp_path)
    samples = expected.shape[0]
    assert torques.shape[0] >= samples
    np.testing.assert_array_equal(torques[:samples], expected)
