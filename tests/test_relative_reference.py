"""References relative to the joint limits: one reference file for several arms."""

import numpy as np
import pytest
import yaml

from loq_controller.references import Reference, resolve_limits
from sernn_experiment.scenario import load_scenario
from test_urdf_arm import TWO_LINK

SPEC = {'name': 'r', 'relative_to': 'joint_limits', 'joints': [
    {'profile': 'sinusoid', 'amplitude': 0.1, 'frequency': 0.5},
    {'profile': 'min_jerk', 'points': [[0.0, 0.0], [1.0, -0.2]]},
]}


def test_angles_scale_with_the_half_range_and_joints_cycle():
    lower, upper = np.array([-2.0, -1.0, 0.0]), np.array([2.0, 3.0, 1.0])
    spec = resolve_limits(SPEC, lower, upper)
    assert 'relative_to' not in spec
    assert spec['joints'][0]['amplitude'] == pytest.approx(0.2)           # 0.1 * 2
    assert spec['joints'][1]['points'] == [[0.0, 0.0], [1.0, pytest.approx(-0.4)]]
    assert spec['joints'][2]['amplitude'] == pytest.approx(0.05)          # entry 0, half 0.5
    reference = Reference.from_dict(spec, [0.0, 1.0, 0.5])
    q_d, _ = reference(0.5)                          # sin(2 pi 0.5 0.5) = 1
    np.testing.assert_allclose(q_d, [0.2, 1.0 - 0.4 * 0.5, 0.5 + 0.05])
    assert yaml.safe_load(yaml.safe_dump(spec)) == spec       # plain floats (node files)


def test_reference_in_radians_is_unchanged_and_unlimited_joints_count_one_turn():
    plain = {'joints': [{'profile': 'hold'}]}
    assert resolve_limits(plain, [-np.inf], [np.inf]) is plain
    # a joint without limits (URDF continuous) takes the half range pi
    spec = resolve_limits(SPEC, [-np.inf, -1.0], [np.inf, 1.0])
    assert spec['joints'][0]['amplitude'] == pytest.approx(0.1 * np.pi)
    assert spec['joints'][1]['points'][1][1] == pytest.approx(-0.2)
    with pytest.raises(ValueError, match='lower < upper'):
        resolve_limits(SPEC, [1.0, -1.0], [0.5, 1.0])


def test_one_reference_file_serves_arms_of_2_and_3_joints():
    base = load_scenario('ref_relative_sines')
    puma = base.absolute_reference()                             # PUMA 3: +-pi nominal
    assert len(puma['joints']) == 3
    assert puma['joints'][0]['components'][0][0] == pytest.approx(0.06 * np.pi)
    two = base.with_changes(
        sim={'arm_model': 'urdf', 'robot_description': TWO_LINK},
        controller={'pd_kp': [50.0], 'pd_kd': [5.0], 'dither_amplitude': [0.0]})
    joints = two.absolute_reference()['joints']
    assert len(joints) == 2
    assert joints[1]['components'][0][0] == pytest.approx(0.06 * 2.5)   # elbow half range


def test_reference_leaving_the_joint_limits_is_refused():
    with pytest.raises(ValueError, match='outside its limits'):
        load_scenario('ref_relative_sines').with_changes(
            sim={'arm_model': 'urdf', 'robot_description': TWO_LINK,
                 'initial_position': [1.95, 0.0]},
            controller={'pd_kp': [50.0], 'pd_kd': [5.0], 'dither_amplitude': [0.0]})


def test_reference_over_the_velocity_limit_is_refused():
    fast = {'name': 'fast', 'relative_to': 'joint_limits', 'joints': [
        {'profile': 'sinusoid', 'amplitude': 0.5, 'frequency': 2.0}]}    # 2 pi 2 1 = 12.6 rad/s
    with pytest.raises(ValueError, match='velocity limit 2.5'):
        load_scenario('ref_relative_sines').with_changes(
            sim={'arm_model': 'urdf', 'robot_description': TWO_LINK}, reference=fast,
            controller={'pd_kp': [50.0], 'pd_kd': [5.0], 'dither_amplitude': [0.0]})
