"""A revised command (loq_controller.command_revision) is the command of snapshot k.

The realtime controller sends u(k) from snapshot k-1 and computes it again from its
state before u(k) once snapshot k arrives; that revised u(k), and every sample after
it, must be exactly what a controller that had snapshot k in time computes (the
in-process delayed loop), and nothing of the first compute may leak into it.
"""

import numpy as np
import pytest

from loq_controller.command_revision import CommandRevision, copy_core
from sernn_experiment.closed_loop import build_controller, build_simulator, run_scenario
from sernn_experiment.scenario import load_scenario

CONTROLLER = {'delay_compensation': 'predict'}


def test_revised_commands_equal_the_commands_of_the_own_snapshot_bit_for_bit():
    runs = {lag: run_scenario('thesis_7_4_2_realtime', seed=3, duration=2.0, command_delay=1,
                              controller=CONTROLLER, snapshot_lag=lag).log
            for lag in (None, 'revised', 'previous')}
    np.testing.assert_array_equal(runs['revised']['u'], runs[None]['u'])
    np.testing.assert_array_equal(runs['revised']['q'], runs[None]['q'])
    # the first compute (snapshot k-1) is a different command: the revision did something
    assert np.abs(runs['previous']['u'] - runs[None]['u']).max() > 1.0


def _core():
    scenario = load_scenario('thesis_7_4_2_realtime').with_changes(controller=CONTROLLER)
    return build_controller(scenario, build_simulator(scenario).model)


def test_the_copy_shares_the_configuration_and_owns_its_state():
    core = _core()
    core.compute(0, np.array([0.01, -0.02, 0.03]), None)
    copy = copy_core(core)
    assert copy.cfg is core.cfg and copy.reference is core.reference
    assert copy.integrator is not core.integrator and copy.supervisor is not core.supervisor
    y = np.array([0.02, 0.01, -0.01])
    u_copy = copy.compute(1, y, None)
    # the original, untouched by the copy's compute, gives the same command from the
    # same state, and its own integrated position is still Y(1) before sample 1
    u_core = core.compute(1, y, None)
    np.testing.assert_array_equal(u_copy, u_core)
    np.testing.assert_array_equal(copy.position, core.position)


def test_only_a_command_computed_without_its_own_snapshot_after_a_checkpoint_is_revisable():
    core, revision = _core(), CommandRevision()
    y = np.zeros(3)
    core.compute(0, y, None)
    revision.computed(0, own_snapshot=False, ydot_k=y)
    assert not revision.pending(0)                 # no checkpoint before it
    revision.checkpoint(core)
    core.compute(1, y, None)
    revision.computed(1, own_snapshot=True, ydot_k=y)
    assert not revision.pending(1)                 # it had its own snapshot
    revision.checkpoint(core)
    core.compute(2, y, None)
    revision.computed(2, own_snapshot=False, ydot_k=y)
    assert revision.pending(2) and not revision.pending(1)
    assert revision.revise(1, None) is None        # another sample
    revised_core, u = revision.revise(2, None)
    assert revised_core is not core and u.shape == (3,)
    assert revision.revise(2, None) is None        # once


def test_the_runs_option_is_checked_by_name():
    with pytest.raises(ValueError, match="'revised'"):
        run_scenario('thesis_7_4_2_realtime', duration=0.1, command_delay=1,
                     snapshot_lag='revise')
