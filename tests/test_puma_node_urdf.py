"""The puma_sim node on a URDF arm: robot_description (XML) and urdf_path parameters.

Over topics in lockstep, the node's measured velocities equal the core
simulator's bit for bit, with the URDF's joint names and its number of joints.
"""

from pathlib import Path

import numpy as np
import pytest

from test_puma_node import BASE, core_velocities, run_lockstep
from test_urdf_arm import TWO_LINK

PUMA3_URDF = Path(__file__).resolve().parents[1] / 'config' / 'arms' / 'puma3.urdf'


@pytest.mark.parametrize('arm, names', [
    ({'arm_model': 'urdf', 'robot_description': TWO_LINK}, ['shoulder', 'elbow']),
    ({'arm_model': 'urdf', 'urdf_path': str(PUMA3_URDF)}, ['joint_1', 'joint_2', 'joint_3']),
], ids=['robot_description', 'urdf_path'])
def test_lockstep_urdf_arm_equals_core(launch, test_node, arm, names):
    params = dict(BASE, duration=0.3, **arm)
    n = len(names)
    k = np.arange(30)[:, None]
    torques = 5.0 * np.sin(0.2 * k + np.arange(1, n + 1))
    states, diags = run_lockstep(launch, test_node, params, torques.tolist())
    assert len(states) == 31
    assert all(list(s.name) == names for s in states)
    received = np.array([s.velocity for s in states])
    assert np.array_equal(received, core_velocities(params, torques))
    assert np.abs(received).max() > 1e-3                      # it moved
    assert diags[-1]['rejected_commands'] == '0'
