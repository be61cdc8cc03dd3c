"""The identified safe law and dither over topics on a URDF arm (issue 12).

Three node processes and the recorder over DDS, lockstep (the experiment
runner), on the 2-link URDF arm of test_urdf_arm.py with velocity noise 0.01
and a 0.3 kg payload picked up at 2 s: the controller's fallback PD and its
dither come from the identified model (``safe_law: identified``,
``dither_velocity``), the start-up keeps a PD tuned once for the arm.  The run
must stay bounded and track within 0.05 rad RMS after 0.5 s (in process the
same scenario gives 0.024 rad; the dead-reckoning floor is 0.013 rad).
"""

from ros_harness import answered_stamps
from sernn_experiment.runner import run_experiment
from sernn_experiment.scenario import load_scenario
from test_urdf_arm import TWO_LINK

CONTROLLER = {'preset': 'puma3', 'pd_kp': [600.0, 150.0], 'pd_kd': [20.0, 5.0],
              'dither_amplitude': [0.0], 'safe_law': 'identified', 'dither_velocity': [0.005]}


def test_identified_safe_law_over_topics_on_a_urdf_arm(tmp_path):
    reference = {'name': 'sines', 'joints': [
        {'profile': 'sinusoid', 'amplitude': 0.3, 'frequency': 0.3 + 0.05 * j, 'onset': 1.0}
        for j in range(2)]}
    scenario = load_scenario('thesis_7_4_2').with_changes(
        sim={'arm_model': 'urdf', 'robot_description': TWO_LINK, 'initial_position': [0.0],
             'payload_mass': 0.3, 'payload_pickup_time': 2.0},
        reference=reference, controller=CONTROLLER, duration=4.0, seed=1)
    summary = run_experiment(scenario, tmp_path / 'run')
    metrics = summary['metrics']
    assert len(answered_stamps(tmp_path / 'run' / 'bag')) == 401     # (a resend repeats a stamp)
    assert not metrics['diverged']
    assert metrics['rms_true_position'] < 0.05, metrics
    assert metrics['rms_estimated_position'] < 0.05, metrics
