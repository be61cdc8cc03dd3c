"""How the LOQ law observes a position p (eq. 7.1): linearised (default), ginv, linear.

* ``linearised`` is ginv's slope at 0, 2 / (a b), checked against a numerical
  derivative of ginv;
* with it the torque does not depend on where a joint's zero lies (the same
  arm state, reference and model about another q0 give the same torque), with
  ginv it does;
* for small angles the two give the same torque;
* any q0 is allowed with the default; ginv refuses |q0| >= b for the LOQ law.
"""

import numpy as np
import pytest
from sernn_ident.activation import Activation

from loq_controller.control_law import position_slope
from loq_controller.controller import ControllerConfig, LoqController
from loq_controller.references import Reference


def test_linearised_is_the_slope_of_ginv_at_zero():
    act = Activation(1.3, 2.5)
    h = 1e-6
    numeric = (act.ginv(np.array([h]))[0] - act.ginv(np.array([-h]))[0]) / (2 * h)
    assert position_slope(act, 'linearised') == pytest.approx(2.0 / (1.3 * 2.5), rel=1e-15)
    assert position_slope(act, 'linearised') == pytest.approx(numeric, rel=1e-8)
    assert position_slope(act, 'linear') == 1.0
    with pytest.raises(ValueError, match='ginv'):
        position_slope(act, 'ginv')


def _snapshot():
    rng = np.random.default_rng(11)
    return {'A': 0.9 * np.eye(3) + 0.05 * rng.normal(size=(3, 3)),
            'B': 0.02 * np.eye(3) + 0.002 * rng.normal(size=(3, 3)),
            'C': 0.1 * rng.normal(size=(3, 3)),
            'E_o': 0.01 * rng.normal(size=(3, 1))}


def _torques(observation, q0, amplitude=0.2, velocities=((0.3, -0.1, 0.2),) * 5):
    cfg = ControllerConfig.from_dict({'preset': 'thesis', 'reference_prediction': 'exact',
                                      'position_observation': observation, 'q0': q0})
    reference = Reference.from_dict({'joints': [
        {'profile': 'sinusoid', 'amplitude': amplitude, 'frequency': 0.5}] * 3}, q0)
    controller = LoqController(cfg, reference)
    snap = _snapshot()
    return np.array([controller.compute(k, np.array(v), snap)
                     for k, v in enumerate(velocities)])


def test_linearised_torque_does_not_depend_on_where_the_zero_lies():
    at_zero = _torques('linearised', [0.0, 0.0, 0.0])
    shifted = _torques('linearised', [1.5, -2.0, 2.5])
    np.testing.assert_allclose(shifted, at_zero, rtol=1e-9, atol=1e-9 * np.abs(at_zero).max())
    # ginv weighs the same position error by ginv'(q): another torque about another zero
    ginv_zero = _torques('ginv', [0.0, 0.0, 0.0])
    ginv_shifted = _torques('ginv', [1.5, -2.0, 2.5])
    assert np.abs(ginv_shifted - ginv_zero).max() > 0.05 * np.abs(ginv_zero).max()


def test_small_angles_give_ginvs_torque():
    small = dict(amplitude=1e-4, velocities=((3e-4, -1e-4, 2e-4),) * 5)
    np.testing.assert_allclose(_torques('linearised', [0.0] * 3, **small),
                               _torques('ginv', [0.0] * 3, **small), rtol=1e-3)


def test_any_initial_angle_with_the_default_and_ginv_refuses_beyond_b():
    base = {'n_joints': 2, 'torque_limit': [10.0, 10.0], 'q0': [0.0, 4.2]}
    assert ControllerConfig.from_dict(base).position_observation == 'linearised'
    with pytest.raises(ValueError, match='q0.*activation_b'):
        ControllerConfig.from_dict(dict(base, position_observation='ginv'))
    # the PD baseline never observes positions through ginv
    assert ControllerConfig.from_dict(dict(base, position_observation='ginv', mode='pd'))
