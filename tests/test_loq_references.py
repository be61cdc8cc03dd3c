"""Reference trajectories: continuity, velocity = d/dt position, peak speeds, validation."""

import numpy as np
import pytest

from loq_controller.references import Reference, min_jerk_blend

SPECS = {
    'sinusoid': {'profile': 'sinusoid', 'amplitude': 0.4, 'frequency': 0.8, 'phase': 0.3,
                 'onset': 0.3},
    'raised_cosine': {'profile': 'raised_cosine', 'amplitude': 0.3, 'frequency': 0.5},
    'sum_of_sines': {'profile': 'sum_of_sines', 'onset': 0.5,
                     'components': [[0.3, 0.5, 0.0], [0.1, 1.3, 1.0]]},
    'min_jerk': {'profile': 'min_jerk',
                 'points': [[0.5, 0.0], [1.5, 0.8], [3.0, 0.8], [4.5, -0.2]]},
    'smoothed_steps': {'profile': 'smoothed_steps', 'levels': [[1.0, 0.5], [3.0, -0.3]],
                       'transition': 0.6},
    'hold': {'profile': 'hold'},
}


@pytest.mark.parametrize('name', sorted(SPECS))
def test_profile_velocity_is_derivative_and_continuous(name):
    ref = Reference.from_dict({'joints': [SPECS[name]]}, [0.2])
    t = np.arange(0.0, 6.0, 1e-3)
    q, qd = ref.sample(t)
    # central difference of q equals qd
    dq = (q[2:, 0] - q[:-2, 0]) / 2e-3
    np.testing.assert_allclose(dq, qd[1:-1, 0], atol=2e-3)
    # continuity: no jumps in q or qd bigger than max slope * dt
    assert np.max(np.abs(np.diff(q[:, 0]))) < 3e-3
    assert np.max(np.abs(np.diff(qd[:, 0]))) < 1e-1    # |qdd| < 100 rad/s^2
    assert q[0, 0] == pytest.approx(0.2)            # starts at q0


def test_onset_starts_at_rest():
    ref = Reference.from_dict({'joints': [SPECS['sinusoid']]}, [0.0])
    q, qd = ref(0.0)
    assert q[0] == 0.0 and qd[0] == 0.0


def test_peak_speed_of_a_sinusoid():
    ref = Reference.from_dict({'joints': [{'profile': 'sinusoid', 'amplitude': 0.4,
                                           'frequency': 0.8}]}, [0.0])
    assert ref.peak_speed(3.0)[0] == pytest.approx(0.4 * 2 * np.pi * 0.8, rel=1e-3)


def test_scenario_references_are_within_2_rad_per_s():
    from pathlib import Path

    import yaml
    from puma_sim.urdf_arm import EXAMPLE_ROBOTS, example_robots_installed
    from sernn_experiment.scenario import load_scenario
    root = Path(__file__).resolve().parents[1] / 'config' / 'scenarios'
    files = sorted(root.glob('*.yaml'))
    assert files, 'no scenarios'
    for path in files:
        sc = yaml.safe_load(path.read_text())
        if (sc.get('sim') or {}).get('arm_model') in EXAMPLE_ROBOTS \
                and not example_robots_installed():
            continue                     # that arm's URDF is an optional extra
        spec = load_scenario(path).absolute_reference()    # limit-relative: on its arm
        ref = Reference.from_dict(spec, [0.0] * len(spec['joints']))
        peak = ref.peak_speed(float(sc.get('duration', 20.0)), dt=0.005)
        assert np.all(peak <= 2.05), (path.name, peak)
        assert np.max(peak) >= 0.5, (path.name, peak)


@pytest.mark.parametrize('bad, key', [
    ({'profile': 'zigzag'}, 'profile'),
    ({'profile': 'sinusoid', 'frequency': -1.0}, 'frequency'),
    ({'profile': 'min_jerk', 'points': [[1.0, 0.0], [0.5, 1.0]]}, 'points'),
    ({'profile': 'sinusoid', 'speed': 1.0}, 'keys'),
])
def test_invalid_profiles_name_the_key(bad, key):
    with pytest.raises(ValueError, match=key):
        Reference.from_dict({'joints': [bad]}, [0.0])


def test_min_jerk_blend_float_path_equals_numpy_path():
    # the float path (per-sample references) must give the numbers numpy gave for a float
    # (a 0-d array takes numpy's path), bit for bit
    taus = np.concatenate([np.linspace(-0.5, 1.5, 4001),
                           np.random.default_rng(3).uniform(0.0, 1.0, 4000)]).tolist()
    fast = [min_jerk_blend(t) for t in taus]
    numpy_path = [min_jerk_blend(np.asarray(t)) for t in taus]
    assert all(isinstance(s, float) and isinstance(ds, float) for s, ds in fast)
    assert np.array_equal(np.array(fast), np.array(numpy_path, dtype=float))
    # hand values: s(1/2) = 1/2, s'(1/2) = 30/16; clipped outside [0, 1]
    assert min_jerk_blend(0.5) == (0.5, 1.875)
    assert min_jerk_blend(-1.0) == (0.0, 0.0) and min_jerk_blend(2.0) == (1.0, 0.0)


def test_reference_values_are_not_shared_between_calls():
    # the per-t cache hands out copies: a caller changing its arrays changes no later answer
    spec = {'joints': [{'profile': 'sinusoid', 'amplitude': 0.4, 'frequency': 0.8},
                       {'profile': 'hold'}]}
    ref = Reference.from_dict(spec, [0.1, -0.2])
    q_d, qd_d = ref(0.25)
    q_d[:] = 99.0
    qd_d[:] = 99.0
    q_again, qd_again = ref(0.25)
    # hand values: q_d = q0 + 0.4 sin(2 pi 0.8 0.25), qd_d = 0.4 (2 pi 0.8) cos(...)
    w = 2.0 * np.pi * 0.8
    assert np.allclose(q_again, [0.1 + 0.4 * np.sin(w * 0.25), -0.2], rtol=0, atol=1e-15)
    assert np.allclose(qd_again, [0.4 * w * np.cos(w * 0.25), 0.0], rtol=0, atol=1e-15)
    for t in (0.0, 0.01, 0.02, 0.03, 0.04, 0.25):      # more times than the cache holds
        ref(t)
    assert np.array_equal(ref(0.25)[0], q_again)
