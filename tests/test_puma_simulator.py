"""puma_sim.simulator: integrators, energy, noise, events, limits, configuration."""

import numpy as np
import pytest

from puma_sim import closed_form as cf
from puma_sim.simulator import ArmSimulator, SimulatorConfig, clock_seed

QUIET = dict(velocity_noise_variance=0.0, effort_limit=[1e5])
Q0 = [0.3, -0.5, 1.0]
QD0 = [1.0, -0.5, 0.8]


def make(**params):
    return ArmSimulator(SimulatorConfig.from_dict(params))


def energy_drift(integrator, substeps, seconds=10.0):
    sim = make(integrator=integrator, substeps=substeps, initial_position=Q0,
               initial_velocity=QD0, **QUIET)
    E0, worst = sim.energy(), 0.0
    for _ in range(int(round(seconds / sim.Ts))):
        sim.step(np.zeros(3))
        worst = max(worst, abs(sim.energy() - E0))
    return E0, sim.energy() - E0, worst


def test_rk4_conserves_energy_and_thesis_euler_drifts():
    """Zero torque, no friction, no noise, 10 s (1000 samples of 0.01 s)."""
    E0, final_rk4, worst_rk4 = energy_drift('rk4', 4)
    _, final_euler, worst_euler = energy_drift('euler', 1)
    print(f'\nenergy E0 = {E0:.4f} J over 10 s: rk4 (4 substeps) final {final_rk4:+.3e} J, '
          f'max |dE| {worst_rk4:.3e} J; thesis Euler final {final_euler:+.3e} J, '
          f'max |dE| {worst_euler:.3e} J')
    assert worst_rk4 < 1e-4                 # stated tolerance: 1e-4 J (2.5e-6 of E0)
    assert worst_euler > 1.0                # Euler eq. 2.45-2.46 gains energy


def test_euler_is_the_thesis_formula():
    sim = make(integrator='euler', substeps=1, initial_position=Q0, initial_velocity=QD0,
               **QUIET)
    tau = np.array([5.0, -20.0, 3.0])
    q, qd = np.array(Q0), np.array(QD0)
    a = cf.forward_dynamics(q, qd, tau)
    sim.step(tau)
    np.testing.assert_allclose(sim.qd, qd + a * 0.01, rtol=1e-12)                  # eq. 2.45
    np.testing.assert_allclose(sim.q, q + qd * 0.01 + 0.5 * a * 0.01 ** 2, rtol=1e-12)  # 2.46


def test_rk4_converges_to_fine_solution():
    coarse = make(substeps=1, initial_position=Q0, initial_velocity=QD0, **QUIET)
    default = make(initial_position=Q0, initial_velocity=QD0, **QUIET)
    fine = make(substeps=64, initial_position=Q0, initial_velocity=QD0, **QUIET)
    tau = np.array([2.0, 30.0, 1.0])
    for _ in range(100):
        for sim in (coarse, default, fine):
            sim.step(tau)
    err_coarse = np.abs(coarse.q - fine.q).max()
    err_default = np.abs(default.q - fine.q).max()
    assert err_default < err_coarse / 50
    assert err_default < 1e-5


def test_same_seed_is_bit_identical_and_other_seed_differs():
    def run(seed):
        sim = make(noise_seed=seed, publish_position=True, position_noise_variance=1e-4)
        out = []
        for k in range(200):
            out.append(np.concatenate([sim.measured_velocity, sim.measured_position, sim.q]))
            sim.step(np.array([1.0, 40.0 * np.sin(0.05 * k), 2.0]))
        return np.array(out)

    a, b, c = run(7), run(7), run(8)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_noise_statistics_and_runtime_variance_change():
    sim = make(velocity_noise_variance=0.01, noise_seed=3, initial_velocity=[0.0])
    samples = []
    for _ in range(4000):
        samples.append(sim.measured_velocity - sim.qd)
        sim.step_braked()
    samples = np.array(samples)
    assert np.var(samples, axis=0) == pytest.approx([0.01] * 3, rel=0.1)
    assert np.abs(samples.mean(axis=0)).max() < 0.01
    sim.set_noise_variance(velocity=0.0)
    sim.step_braked()
    np.testing.assert_array_equal(sim.measured_velocity, sim.qd)
    with pytest.raises(ValueError, match='velocity_noise_variance'):
        sim.set_noise_variance(velocity=-1.0)


def test_noise_is_drawn_once_per_sample():
    sim = make(noise_seed=11)
    assert np.array_equal(sim.measured_velocity, sim.measured_velocity)
    noise_0 = sim.measured_velocity - sim.qd
    sim.step(np.zeros(3))
    assert not np.array_equal(noise_0, sim.measured_velocity - sim.qd)


def test_clock_seed_is_eq_2_49():
    import datetime
    assert clock_seed(datetime.datetime(2026, 1, 1, 13, 45, 7)) == 134507
    assert 0 <= make(noise_seed=-1).seed <= 235959


def test_payload_gravity_changes_by_its_contribution_at_pickup_sample():
    q = np.array([0.2, -0.4, 0.9])
    sim = make(payload_mass=2.3, payload_pickup_time=0.05, payload_release_time=0.08)
    contribution = cf.gravity(q, 2.3) - cf.gravity(q, 0.0)
    G_before = None
    seen = {}
    while sim.k <= 9:
        seen[sim.k] = sim.model.gravity(q)
        sim.step_braked()
    G_before = seen[4]
    np.testing.assert_allclose(seen[5] - G_before, contribution, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(seen[7], seen[5], rtol=0, atol=0)
    np.testing.assert_allclose(seen[8], G_before, rtol=0, atol=1e-12)     # released at k = 8
    assert np.abs(contribution).max() > 1.0


def test_saturation_clips_and_counts():
    sim = make(effort_limit=[10.0, 20.0, 5.0])
    sim.step(np.array([15.0, -25.0, 1.0]))
    np.testing.assert_array_equal(sim.applied_effort, [10.0, -20.0, 1.0])
    sim.step(np.array([1.0, 1.0, 1.0]))
    np.testing.assert_array_equal(sim.applied_effort, [1.0, 1.0, 1.0])
    sim.step(np.array([0.0, 0.0, -9.0]))
    assert sim.saturation_count == 2
    np.testing.assert_array_equal(sim.saturation_per_joint, [1, 1, 1])


def test_disturbance_equal_to_gravity_holds_arm_until_it_ends():
    q0 = np.array([0.0, -0.3, 0.6])
    G = cf.gravity(q0)
    sim = make(initial_position=q0, disturbance_torque=G, disturbance_end_time=0.5, **QUIET)
    for _ in range(50):
        sim.step(np.zeros(3))
    np.testing.assert_allclose(sim.q, q0, atol=1e-12)
    for _ in range(10):
        sim.step(np.zeros(3))
    assert np.abs(sim.q - q0).max() > 1e-3


@pytest.mark.parametrize('friction', [{'viscous_friction': [2.0]},
                                      {'coulomb_friction': [1.0]}], ids=['viscous', 'coulomb'])
def test_friction_dissipates_energy(friction):
    sim = make(initial_position=Q0, initial_velocity=QD0, **friction, **QUIET)
    energies = [sim.energy()]
    for _ in range(300):
        sim.step(np.zeros(3))
        energies.append(sim.energy())
    assert np.all(np.diff(energies) < 1e-6)
    assert energies[-1] < energies[0] - 1.0


def test_step_rejects_bad_torque_and_changes_nothing():
    sim = make()
    for bad in ([1.0, 2.0], [np.nan, 0.0, 0.0], [np.inf, 0.0, 0.0]):
        with pytest.raises(ValueError):
            sim.step(bad)
    assert sim.k == 0


def test_braked_step_and_time():
    sim = make(initial_velocity=QD0, initial_position=Q0)
    sim.step_braked()
    assert sim.k == 1 and sim.t == pytest.approx(0.01)
    np.testing.assert_array_equal(sim.qd, np.zeros(3))
    np.testing.assert_array_equal(sim.q, Q0)


def test_state_accessors_are_copies_and_position_measurement_optional():
    sim = make()
    sim.q[0] = 99.0
    assert sim.q[0] == 0.0
    assert sim.measured_position is None
    assert sim.joint_names == ['joint_1', 'joint_2', 'joint_3']
    assert make(publish_position=True).measured_position.shape == (3,)


def test_duration_finishes():
    sim = make(duration=0.05)
    assert sim.duration_samples == 5
    while not sim.finished:
        sim.step(np.zeros(3))
    assert sim.k == 5


def test_six_joint_simulator_runs():
    sim = make(arm_model='puma600', **QUIET)
    assert sim.joint_names == [f'joint_{i}' for i in range(1, 7)]
    for _ in range(10):
        sim.step(np.zeros(6))
    assert np.all(np.isfinite(sim.q))


@pytest.mark.parametrize('params, pattern', [
    ({'sample_time': -0.01}, r"'sample_time' = -0.01 .*\[0.0001, 1.0\]"),
    ({'integrator': 'midpoint'}, r"'integrator' = 'midpoint' .*\['rk4', 'euler'\]"),
    ({'substeps': -1}, r"'substeps' = -1"),
    ({'substeps': 2.5}, r"'substeps' = 2.5 .*integer"),
    ({'velocity_noise_variance': float('nan')}, r"'velocity_noise_variance' = nan"),
    ({'effort_limit': [1.0, 2.0]}, r"'effort_limit' .* 1 or 3 finite numbers"),
    ({'joint_names': ['a', 'a', 'b']}, r"'joint_names' .* 3 unique"),
    ({'arm_model': 'puma560'}, r"'arm_model' = 'puma560'"),
    ({'payload_pickup_time': 3.0, 'payload_release_time': 2.0}, r"'payload_release_time'"),
    ({'publish_position': 'yes'}, r"'publish_position'"),
    ({'bogus': 1}, r"unknown parameter\(s\) \['bogus'\]"),
], ids=lambda x: x if isinstance(x, str) else None)
def test_config_rejects_bad_values_naming_parameter_value_and_range(params, pattern):
    with pytest.raises(ValueError, match=pattern):
        SimulatorConfig.from_dict(params)


def test_config_defaults_and_broadcast():
    cfg = SimulatorConfig.from_dict({'viscous_friction': [0.5]})
    np.testing.assert_array_equal(cfg.viscous_friction, [0.5, 0.5, 0.5])
    np.testing.assert_array_equal(cfg.effort_limit, [97.6, 186.4, 89.4])
    six = SimulatorConfig.from_dict({'arm_model': 'puma600'})
    assert len(six.joint_names) == 6 and six.effort_limit.shape == (6,)
    assert SimulatorConfig().substeps == 4
    assert SimulatorConfig.from_dict({'integrator': 'euler'}).substeps == 1     # the thesis
    assert SimulatorConfig.from_dict({'integrator': 'euler', 'substeps': 3}).substeps == 3
    with pytest.raises(ValueError):
        SimulatorConfig(substeps=-1)


def test_default_yaml_is_valid():
    from pathlib import Path
    import yaml
    path = Path(__file__).resolve().parents[1] / 'config' / 'puma_sim.yaml'
    params = yaml.safe_load(path.read_text())['/**']['ros__parameters']
    from puma_sim.node import NODE_ONLY_PARAMETERS
    cfg = SimulatorConfig.from_dict(
        {k: v for k, v in params.items() if k not in NODE_ONLY_PARAMETERS})
    assert cfg.mode == 'lockstep' and cfg.sample_time == 0.01


def test_bench_prints_a_table_for_3_and_6_joints(capsys):
    from puma_sim import bench
    assert bench.main(['--steps', '20', '--repeats', '1']) == 0
    out = capsys.readouterr().out
    assert 'us/step' in out
    assert out.count('puma3 ') == 3 and out.count('puma600') == 3
