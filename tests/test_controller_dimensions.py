"""The controller's per-joint defaults and the number of joints.

Per-joint defaults that hold for any arm are one value, broadcast to
``n_joints``.  One is the arm's own: ``torque_limit`` (a scenario takes it from
the simulator's ``effort_limit``; on a robot the user gives it).  The start-up
and safe-law gains and the dither, once tuned for the 3-joint PUMA, are derived
from the probe and the identified model (they live in the ``puma3`` preset):
the test lists the arm's own, so that a new 3-element default fails here.
"""

import dataclasses

import pytest

from loq_controller.controller import ControllerConfig

#: Defaults that are the arm's own (the user gives them).
ARM_GIVEN = {'torque_limit'}


def test_only_the_listed_per_joint_defaults_depend_on_the_arm():
    defaults = ControllerConfig()
    arrays = {f.name for f in dataclasses.fields(ControllerConfig)
              if isinstance(getattr(defaults, f.name), list)}
    tuned = {name for name in arrays if len(set(getattr(defaults, name))) > 1}
    assert tuned == ARM_GIVEN
    # the hand-tuned PUMA 3 gains are a preset, not a default
    puma3 = ControllerConfig.from_dict({'preset': 'puma3'})
    assert puma3.pd_kp == [3000.0, 6000.0, 300.0] and not any(defaults.pd_kp)


@pytest.mark.parametrize('n', [2, 3, 6, 7])
def test_broadcast_defaults_take_the_number_of_joints(n):
    arm = {'torque_limit': [50.0]}
    config = ControllerConfig.from_dict(dict(arm, n_joints=n))
    for name in ('q0', 'Q', 'R', 'rho', 'pd_kp', 'pd_kd', 'pd_ki', 'ct_kp', 'ct_kd',
                 'dither_amplitude', 'dither_velocity', *arm):
        assert len(getattr(config, name)) == n, name
    assert config.Q == [1.0] * n and config.rho == [30.0] * n and config.ct_kd == [40.0] * n
