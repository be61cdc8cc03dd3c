"""Closed loop over topics on the UR5 and the Franka Panda (issue 12).

Three node processes and the recorder over DDS, lockstep (the experiment
runner), on the scenario files ``arm_ur5`` / ``arm_panda`` (example-robot-data
URDFs; the Panda's finger joints locked, 7 arm joints): velocity noise 0.01,
20 % of the rated payload picked up at 3 s, the limit-relative sines, the
nodes' defaults (nothing tuned for the arm: the controller's probed start-up,
the identifier's scaling auto).  Over 5 s every command is recorded, no run
diverges, and the true and own-estimate position RMS stay below 0.05 rad and
within 2.5x the dead-reckoning floor of the velocity noise (in process the
same scenarios give UR5 0.0229 / 0.0160 rad, floor 0.0156; Panda 0.0171 /
0.0133, floor 0.0111; with the hand-tuned start-up of the ninth session UR5
0.025 / 0.016, Panda 0.018 / 0.017).  A wrong joint order, limit or payload link shows as a
divergence or an error far above the floor.
"""

import pytest

from ros_harness import answered_stamps
from sernn_experiment.runner import run_experiment
from sernn_experiment.scenario import load_scenario
from test_urdf_arm import NEEDS_ROBOTS


@NEEDS_ROBOTS
@pytest.mark.parametrize('arm, joints', [('arm_ur5', 6), ('arm_panda', 7)])
def test_example_robot_tracks_over_topics(tmp_path, arm, joints):
    scenario = load_scenario(arm).with_changes(duration=5.0, seed=1)
    summary = run_experiment(scenario, tmp_path / 'run')
    metrics = summary['metrics']
    assert len(answered_stamps(tmp_path / 'run' / 'bag')) == 501     # (a resend repeats a stamp)
    assert f'rms_true_position_j{joints}' in metrics
    assert f'rms_true_position_j{joints + 1}' not in metrics
    assert not metrics['diverged'], metrics
    floor = metrics['dead_reckoning_floor']
    for name in ('rms_true_position', 'rms_estimated_position'):
        assert metrics[name] < min(0.05, 2.5 * floor), (name, metrics)


def test_the_default_configuration_holds_the_puma600_over_topics(tmp_path):
    # nothing per arm (docs/results/arms.md): the arm scenario runs the nodes' defaults
    # (the controller's default preset, the identifier's scaling auto), which reach the
    # nodes through the scenario's parameters. Seed 4 is the run whose hand-over whips the
    # light wrist (joint 6, 1.6e-5 kg m^2) without the default's probe_velocity_step: in
    # process 1.11 rad worst error and diverged; with it 0.0147 rad RMS (floor 0.0125),
    # worst 0.10 rad
    scenario = load_scenario('arm_puma600').with_changes(duration=5.0, seed=4)
    assert scenario.controller['preset'] == 'default'
    assert 'pd_kp' not in scenario.controller               # nothing tuned for the arm
    assert scenario.identifier['overrides']['scaling'] == 'auto'
    metrics = run_experiment(scenario, tmp_path / 'run')['metrics']
    assert not metrics['diverged'], metrics
    assert metrics['max_true_position_error'] < 0.3, metrics
    assert metrics['rms_true_position'] < 1.5 * metrics['dead_reckoning_floor'], metrics
