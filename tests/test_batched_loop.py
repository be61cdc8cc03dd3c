"""Batched runs (issue 15) equal the single in-process runs.

* ``dynamics='pinocchio'`` (batched identifier and controller, the single
  simulators): every log array and metric is bit-identical to
  ``closed_loop.run`` of each scenario (``np.array_equal``), for the
  default LOQ controller (start-up, hand-over, supervisor fallback, dither,
  observer, B floor), the thesis law and the PD baseline, several seeds,
  two references and noise/payload conditions in one batch, MRLS and the
  divergence guard.
* ``dynamics='closed_form'`` (the vectorised Appendix A arms): the dynamics
  differ from Pinocchio's ABA by rounding only (relative 1e-13 here); the
  closed loop carries that on: the PD runs and the default controller
  (whose start-up PD trains the identifier first) stay at rounding level
  (below 1e-9 of the signal over 1.2 s); the thesis law's runs start at it
  (1e-18 of the signal) and its dead-beat action on the learning identifier
  amplifies it (x10 about every 2 samples in the first 0.3 s, to 1e-6 ..
  3e-5 at 0.5 s), as two single runs with a 1e-15 perturbation would.
* Options outside the supported subset are refused by name.
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from puma_sim import closed_form
from puma_sim.arm_model import make_arm
from puma_sim.batched import BatchedArms, forward_dynamics, grouped_constants
from puma_sim.simulator import ArmSimulator, SimulatorConfig
from sernn_experiment.batched_loop import run_batch
from sernn_experiment.closed_loop import run
from sernn_experiment.scenario import load_scenario

DURATION = 0.5          # [s]: 50 samples
THESIS = {'preset': 'thesis'}
PUMA3 = {'preset': 'puma3'}
PD = {'mode': 'pd'}


def scenarios(name, controller, seeds, duration=DURATION, **changes):
    base = load_scenario(name).with_changes(controller=controller, duration=duration,
                                            **changes)
    return [base.with_changes(seed=s) for s in seeds]


def assert_bit_identical(batch, singles):
    for b, s in zip(batch, singles):
        assert sorted(b.log) == sorted(s.log)
        for key in s.log:
            assert np.array_equal(b.log[key], s.log[key], equal_nan=True), key
        assert b.metrics.keys() == s.metrics.keys()
        for key, value in s.metrics.items():
            assert np.array_equal(b.metrics[key], value, equal_nan=True), key
        assert b.identifier_recoveries == s.identifier_recoveries
        assert b.fallbacks == s.fallbacks


@pytest.mark.parametrize('controller', [THESIS, PD], ids=['thesis_loq', 'pd'])
def test_batch_with_single_arms_is_bit_identical(controller):
    # two references and conditions (7.4.1: no noise, no payload; 7.4.2: noise,
    # payload at 3 s moved to 0.2 s) and three seeds in one batch
    runs = scenarios('thesis_7_4_1', controller, [1]) + scenarios(
        'thesis_7_4_2', controller, [1, 2, 3], sim={'payload_pickup_time': 0.2})
    singles = [run(sc) for sc in runs]
    batch = run_batch(runs, dynamics='pinocchio')
    assert_bit_identical(batch, singles)
    # the runs differ from each other: the batch does not mix them up
    assert not np.array_equal(batch[1].log['u'], batch[2].log['u'])


def test_default_controller_bit_identical_through_every_phase():
    # 1.5 s: start-up PD (0.3 s at least), blended hand-over, LOQ; seed 3 of 7.4.2 falls
    # back (supervisor); dither and observer on
    runs = scenarios('thesis_7_4_2', PUMA3, [1, 3], duration=1.5) + scenarios(
        'thesis_7_4_1', PUMA3, [2], duration=1.5)
    singles = [run(sc) for sc in runs]
    phases = [set(np.unique(s.log['phase'])) for s in singles]
    assert phases[0] >= {0, 1, 2} and 3 in phases[1]          # startup, blend, loq; fallback
    assert singles[1].fallbacks >= 1
    assert_bit_identical(run_batch(runs, dynamics='pinocchio'), singles)


@pytest.mark.parametrize('preset', ['puma3', 'thesis'])
def test_smooth_law_options_bit_identical(preset):
    # weight filter, velocity blend, velocity approach, increment weight, relative R
    options = {'preset': preset, 'weight_filter_time': 0.03, 'velocity_blend': 0.7,
               'velocity_approach': [0.6, 0.8, 1.0], 'increment_weight': [2.0, 0.5, 0.0],
               'effort_weight': 'relative', 'R': 0.05}
    runs = scenarios('thesis_7_4_2', options, [1, 2], duration=0.8)
    singles = [run(sc) for sc in runs]
    plain = run(scenarios('thesis_7_4_2', {'preset': preset}, [1], duration=0.8)[0])
    assert not np.array_equal(plain.log['u'], singles[0].log['u'])    # the options act
    assert_bit_identical(run_batch(runs, dynamics='pinocchio'), singles)


@pytest.mark.parametrize('controller', [PUMA3, PD], ids=['loq_puma3', 'pd'])
def test_encoders_bit_identical(controller):
    # position_source measured: Y(k) is the sim's noisy encoder reading (own noise stream)
    runs = scenarios('thesis_7_4_2_encoders', controller, [1, 2], duration=0.8)
    singles = [run(sc) for sc in runs]
    assert_bit_identical(run_batch(runs, dynamics='pinocchio'), singles)
    fast = run_batch(runs)
    assert relative_difference(fast, singles, 'Y').max() < 1e-12


def test_mrls_and_guard_recoveries_bit_identical():
    # MRLS with the prior error and Q restarted at resets; a weight limit that the
    # learning weights exceed, so that the guard undoes updates run by run
    identifier = {'overrides': {'estimator': 'mrls', 'mrls_error': 'prior',
                                'mrls_q_reset': 'seed', 'reset_period': 10},
                  'weight_limit': 1.5}
    runs = scenarios('thesis_7_4_2', THESIS, [4, 5, 6], identifier=identifier)
    singles = [run(sc) for sc in runs]
    assert sum(s.identifier_recoveries for s in singles) > 0
    assert len({s.identifier_recoveries for s in singles}) > 1     # runs recover differently
    assert_bit_identical(run_batch(runs, dynamics='pinocchio'), singles)


def test_closed_form_dynamics_equal_pinocchio_to_rounding():
    rng = np.random.default_rng(7)
    S = 16
    q, v = rng.uniform(-3, 3, (S, 3)), rng.uniform(-4, 4, (S, 3))
    tau, payload = rng.uniform(-80, 80, (S, 3)), rng.choice([0.0, 2.3], S)
    a = forward_dynamics(q.T, v.T, tau.T, grouped_constants(payload)).T
    arm = make_arm()
    for s in range(S):
        arm.set_payload(payload[s])
        reference = arm.forward_dynamics(q[s], v[s], tau[s])
        scale = np.abs(reference).max()
        assert np.abs(a[s] - reference).max() <= 1e-13 * scale
        oracle = closed_form.forward_dynamics(q[s], v[s], tau[s], payload[s])
        assert np.abs(a[s] - oracle).max() <= 1e-13 * scale
        # a wrong Christoffel term would show at this size
        assert np.abs(oracle - closed_form.forward_dynamics(q[s], 0 * v[s], tau[s],
                                                            payload[s])).max() > 1e-6


def test_batched_arms_follow_the_single_simulator():
    configs = [SimulatorConfig.from_dict({'noise_seed': seed, 'velocity_noise_variance': var,
                                          'payload_mass': 2.3, 'payload_pickup_time': 0.3,
                                          'integrator': 'rk4', 'duration': 1.0})
               for seed, var in ((1, 0.01), (2, 0.0), (3, 0.04))]
    arms, sims = BatchedArms(configs), [ArmSimulator(c) for c in configs]
    rng = np.random.default_rng(3)
    for k in range(60):
        u = rng.uniform(-60, 60, (3, 3)) + np.array([0.0, 40.0, 10.0])
        arms.step(u)
        for s, sim in enumerate(sims):
            sim.step(u[s])
            assert np.allclose(arms.q[s], sim.q, rtol=0, atol=1e-12)
            assert np.allclose(arms.measured_velocity[s], sim.measured_velocity, rtol=0,
                               atol=1e-11)
            assert np.array_equal(arms.applied_effort[s], sim.applied_effort)
    assert np.array_equal(arms.saturation_count, [s.saturation_count for s in sims])
    assert sims[0].payload == 2.3


def test_noise_drawn_in_blocks_equals_one_draw_per_sample():
    configs = [SimulatorConfig.from_dict({'noise_seed': 9, 'velocity_noise_variance': 0.01,
                                          'duration': 4.0})]
    arms, sim = BatchedArms(configs), ArmSimulator(configs[0])
    zero = np.zeros((1, 3))
    for _ in range(300):      # crosses the 256-sample block boundary
        arms.step(zero)
        sim.step(zero[0])
    noise_batch = arms.measured_velocity[0] - arms.qd[0]
    noise_single = sim.measured_velocity - sim.qd
    assert np.allclose(noise_batch, noise_single, rtol=0, atol=1e-12)
    assert np.abs(noise_single).max() > 1e-3


def relative_difference(batch, singles, key):
    """Per sample, the largest |batch - single| over runs and joints, over the signal's size."""
    d = np.max([np.abs(b.log[key] - s.log[key]).max(axis=1) / np.abs(s.log[key]).max()
                for b, s in zip(batch, singles)], axis=0)
    return d


def test_closed_form_batch_pd_stays_at_rounding_level():
    runs = scenarios('thesis_7_4_2', PD, [1, 2]) + scenarios('thesis_7_4_1', PD, [3])
    singles = [run(sc) for sc in runs]
    batch = run_batch(runs)
    for key in ('q', 'qd', 'u', 'Y'):
        assert relative_difference(batch, singles, key).max() < 1e-11, key
    for b, s in zip(batch, singles):
        assert b.metrics['torque_rms'] == pytest.approx(s.metrics['torque_rms'], rel=1e-10)


def test_closed_form_batch_default_controller_stays_at_rounding_level():
    # the start-up PD trains the identifier before the law takes over: no amplification
    runs = scenarios('thesis_7_4_2', PUMA3, [1, 3], duration=1.2)
    singles = [run(sc) for sc in runs]
    batch = run_batch(runs)
    for key in ('q', 'u', 'E_o'):
        assert relative_difference(batch, singles, key).max() < 1e-9, key
    for b, s in zip(batch, singles):
        assert np.array_equal(b.log['phase'], s.log['phase'])
        assert b.metrics['rms_true_position'] == pytest.approx(s.metrics['rms_true_position'],
                                                               rel=1e-9)


def test_closed_form_batch_thesis_law_starts_at_rounding_level():
    runs = scenarios('thesis_7_4_2', THESIS, [1, 2]) + scenarios('thesis_7_4_1', THESIS, [3])
    singles = [run(sc) for sc in runs]
    batch = run_batch(runs)
    for key in ('q', 'u'):
        d = relative_difference(batch, singles, key)
        assert d[:5].max() < 1e-12, key           # rounding level
        assert d[:10].max() < 1e-8, key           # amplified by the learning loop
        assert d.max() < 1e-3, key                # ... 1e-6 .. 3e-5 at 0.5 s: not another run
    # the runs are not the same run: the comparison can fail
    assert relative_difference(batch[:1], singles[1:2], 'u').max() > 1e-2


def refused(runs, **kwargs):
    with pytest.raises(ValueError) as error:
        run_batch(runs, **kwargs)
    return str(error.value)


def test_unsupported_options_are_refused_by_name():
    base = load_scenario('thesis_7_4_2').with_changes(duration=0.05)
    message = refused([base.with_changes(controller={'delay_compensation': 'predict'})])
    assert "controller.delay_compensation='predict' is not supported with mode 'loq'" in message
    assert "supported: 'none', 'auto'" in message
    message = refused([base.with_changes(controller={'dither_velocity': [0.1, 0.0, 0.0]})])
    assert 'controller.dither_velocity=[0.1, 0.0, 0.0] is not supported' in message
    pd = base.with_changes(controller=PD)
    assert "controller.mode='computed_torque' is not supported" in refused(
        [base.with_changes(controller={'mode': 'computed_torque'})])
    assert 'sim.actuator_model=True is not supported' in refused(
        [pd.with_changes(sim={'actuator_model': True})])
    assert "identifier.scaling='auto' is not supported" in refused(
        [pd.with_changes(identifier={'overrides': {'scaling': 'auto'}})])
    assert 'duration differs between runs' in refused([pd, pd.with_changes(duration=0.1)])
    assert 'controller.mode differs between runs' in refused([pd, base])
    assert "dynamics='jax' is not supported" in refused([pd], dynamics='jax')


def test_runs_whose_arm_blows_up_stop_alone_and_exactly():
    # wild initial weights, no torque limit worth the name: every run's arm blows up,
    # each at its own sample; the single loop stops that run there, the batch too
    blow = scenarios('thesis_7_4_2', dict(THESIS, R=1e-12), [1, 2], duration=0.3,
                     sim={'effort_limit': [1e5, 1e5, 1e5]},
                     identifier={'initial_weights_scale': 2.0})
    calm = scenarios('thesis_7_4_2', THESIS, [3], duration=0.3)
    runs = blow + calm
    singles = [run(sc) for sc in runs]
    lengths = [int(np.isfinite(s.log['u']).all(axis=1).sum()) for s in singles]
    assert lengths[0] != lengths[1] and max(lengths[:2]) < 30 and lengths[2] == 30
    assert_bit_identical(run_batch(runs, dynamics='pinocchio'), singles)
    fast = run_batch(runs)
    assert [int(np.isfinite(b.log['u']).all(axis=1).sum()) for b in fast] == lengths
    assert [b.metrics['diverged'] for b in fast] == [s.metrics['diverged'] for s in singles]


def test_compiled_arms_kernel_equals_numpy_arms():
    pytest.importorskip('numba')
    for integrator in ('rk4', 'euler'):
        configs = [SimulatorConfig.from_dict({
            'noise_seed': s, 'velocity_noise_variance': 0.01, 'payload_mass': 2.3,
            'payload_pickup_time': 0.1, 'coulomb_friction': [1.0, 2.0, 0.5],
            'viscous_friction': [0.5], 'friction_integration': 'explicit',
            'integrator': integrator, 'duration': 1.0})
            for s in (1, 2)]
        numpy_arms, compiled = BatchedArms(configs), BatchedArms(configs, kernel='numba')
        rng = np.random.default_rng(5)
        for _ in range(60):
            u = rng.uniform(-50, 50, (2, 3)) + np.array([0.0, 40.0, 10.0])
            numpy_arms.step(u)
            compiled.step(u)
            assert np.abs(compiled.q - numpy_arms.q).max() <= \
                1e-13 * np.abs(numpy_arms.q).max()
    runs = scenarios('thesis_7_4_2', PUMA3, [1, 2], duration=0.6)
    for a, b in zip(run_batch(runs), run_batch(runs, arms_kernel='numba')):
        for key in ('q', 'u'):
            assert np.abs(a.log[key] - b.log[key]).max() <= 1e-9 * np.abs(a.log[key]).max()
    with pytest.raises(ValueError, match="kernel='fortran' is not supported"):
        BatchedArms(configs, kernel='fortran')


def test_batched_cores_run_without_ros():
    # a clean environment (only the package sources on PYTHONPATH, SERNN_ROS_ROOT for the
    # config folder): the batch runs, equals this process's, and never imports rclpy
    root = Path(__file__).resolve().parents[1]
    packages = ('sernn_node_common', 'sernn_ident', 'loq_controller', 'puma_sim',
                'sernn_experiment')
    env = {'PYTHONPATH': ':'.join(str(root / 'ros_ws' / 'src' / p) for p in packages),
           'SERNN_ROS_ROOT': str(root)}
    script = ('import json, sys\n'
              'from sernn_experiment.batched_loop import run_batch\n'
              'from sernn_experiment.scenario import load_scenario\n'
              "base = load_scenario('thesis_7_4_2').with_changes(duration=0.1)\n"
              'r = run_batch([base.with_changes(seed=s) for s in (1, 2)])\n'
              "print(json.dumps({'u': [x.log['u'].tolist() for x in r], "
              "'rclpy': 'rclpy' in sys.modules}))\n")
    result = subprocess.run([sys.executable, '-c', script], env=env, cwd='/',
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    clean = json.loads(result.stdout)
    assert not clean['rclpy']
    base = load_scenario('thesis_7_4_2').with_changes(duration=0.1)
    here = run_batch([base.with_changes(seed=s) for s in (1, 2)])
    assert clean['u'] == [x.log['u'].tolist() for x in here]
