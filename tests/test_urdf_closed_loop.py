"""In-process closed loop on URDF arms named by a scenario's sim section.

The scenario's sim section names the arm; the loop sizes the identifier and
the controller from it (2, 6, 7 joints; torque limits from the URDF) and the
oracle's computed torque (the simulator's model, payload picked up at 2 s)
must track at the dead-reckoning floor of the velocity noise: true-position
RMS within 1.5x the floor, no divergence.  (The oracle is the simulator's own
model here; the URDF dynamics themselves are checked in test_urdf_arm.py.)
"""

import pytest

from sernn_experiment.closed_loop import run
from sernn_experiment.scenario import load_scenario
from test_urdf_arm import NEEDS_ROBOTS, TWO_LINK


def _arm_scenario(sim, n, payload):
    reference = {'name': 'sines', 'joints': [
        {'profile': 'sinusoid', 'amplitude': 0.3, 'frequency': 0.3 + 0.05 * j, 'onset': 1.0}
        for j in range(n)]}
    # the safe-law gains and dither are per arm (issue 12): given here, unused by
    # computed torque
    controller = {'mode': 'computed_torque', 'pd_kp': [50.0], 'pd_kd': [5.0],
                  'dither_amplitude': [0.0]}
    return load_scenario('thesis_7_4_2').with_changes(
        sim=dict({'initial_position': [0.0]}, payload_mass=payload, payload_pickup_time=2.0,
                 **sim),
        reference=reference, controller=controller, duration=5.0)


def _tracks(scenario):
    metrics = run(scenario).metrics
    assert not metrics['diverged']
    assert metrics['rms_true_position'] < 1.5 * metrics['dead_reckoning_floor'], metrics


def test_computed_torque_tracks_on_a_urdf_arm():
    _tracks(_arm_scenario({'arm_model': 'urdf', 'robot_description': TWO_LINK}, 2, 1.0))


@NEEDS_ROBOTS
@pytest.mark.parametrize('name, n, sim', [
    ('ur5', 6, {}),
    ('panda', 7, {'initial_position': [0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0]}),
])
def test_computed_torque_tracks_on_example_robots(name, n, sim):
    _tracks(_arm_scenario(dict(sim, arm_model=name), n, 1.0))
