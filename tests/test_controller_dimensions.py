"""The controller's per-joint defaults and the number of joints.

Per-joint defaults that hold for any arm are one value, broadcast to
``n_joints``.  Four are still tuned for the 3-joint PUMA (``torque_limit``,
which a scenario takes from the simulator's ``effort_limit``, and the safe-law
gains and dither, which depend on the arm's inertia): the test lists them, so
that a new 3-element default fails here.
"""

import dataclasses

import pytest

from loq_controller.controller import ControllerConfig

#: Defaults tuned for the PUMA 3 (issue 12: still to be derived from the arm).
PUMA3_TUNED = {'torque_limit', 'pd_kp', 'pd_kd', 'dither_amplitude'}


def test_only_the_listed_per_joint_defaults_depend_on_the_arm():
    defaults = ControllerConfig()
    arrays = {f.name for f in dataclasses.fields(ControllerConfig)
              if isinstance(getattr(defaults, f.name), list)}
    tuned = {name for name in arrays if len(set(getattr(defaults, name))) > 1}
    assert tuned == PUMA3_TUNED


@pytest.mark.parametrize('n', [2, 3, 6, 7])
def test_broadcast_defaults_take_the_number_of_joints(n):
    arm = {'torque_limit': [50.0], 'pd_kp': [100.0], 'pd_kd': [10.0],
           'dither_amplitude': [0.1]}
    config = ControllerConfig.from_dict(dict(arm, n_joints=n))
    for name in ('q0', 'Q', 'R', 'rho', 'pd_ki', 'ct_kp', 'ct_kd', *arm):
        assert len(getattr(config, name)) == n, name
    assert config.Q == [1.0] * n and config.rho == [20.0] * n and config.ct_kd == [40.0] * n
