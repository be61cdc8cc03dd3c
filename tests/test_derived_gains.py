"""Safe-law gains and dither from the identified model (loq_controller.derived_gains).

Hand-computed values for each formula, the input gain against a finite
difference of the identifier's own prediction, and the controller using them:
the fixed PD in the start-up, the identified gains and dither after it, on 2,
3, 6 and 7 joints with one configuration (a decoupled plant whose inertias
span four decades, its exact input matrix as the snapshot).
"""

import numpy as np
import pytest

from loq_controller.controller import ControllerConfig, LoqController
from loq_controller.derived_gains import (StartupProbe, TrustedInertia, dither_sigma,
                                          effective_inertia, input_gain, safe_gains)
from sernn_ident.activation import Activation
from sernn_ident.scaling import SignalScaling

ACT = Activation(1.0, 3.0, 1e-6)
B = np.array([[0.002, 0.0], [0.001, 0.004]])


def test_input_gain_at_rest_is_the_slope_of_g_times_b_transpose():
    # g(v) = 3 tanh(v / 2): g'(0) = a b / 2 = 1.5
    np.testing.assert_allclose(input_gain(B, ACT, [0.0, 0.0]),
                               [[0.003, 0.0015], [0.0, 0.006]])
    # at ydot_1 = 1: g' = a (b^2 - y^2) / (2 b) = 8 / 6
    np.testing.assert_allclose(input_gain(B, ACT, [1.0, 0.0])[0], [0.002 * 4 / 3, 0.001 * 4 / 3])


def test_input_gain_is_the_derivative_of_the_scaled_prediction():
    """Finite difference of ydot(k+1) = s_y g(A^T y_s + B^T u_s) + o_y at a hold model."""
    scales = SignalScaling(np.array([0.1, -0.2]), np.array([2.0, 0.5]),
                           np.array([1.0, 0.0]), np.array([10.0, 40.0]))
    ydot = np.array([0.9, 0.4])
    y_s = (ydot - scales.y_offset) / scales.y_scale
    A = np.diag(ACT.ginv(y_s) / y_s)                 # A^T y_s = ginv(y_s): ydot(k+1) = ydot(k)

    def predict(u):
        u_s = (u - scales.u_offset) / scales.u_scale
        return scales.y_scale * ACT.g(A.T @ y_s + B.T @ u_s) + scales.y_offset

    u0, h = scales.u_offset.copy(), 1e-4
    numeric = np.column_stack([(predict(u0 + h * e) - predict(u0 - h * e)) / (2 * h)
                               for e in np.eye(2)])
    np.testing.assert_allclose(predict(u0), ydot)
    np.testing.assert_allclose(input_gain(B, ACT, ydot, scales), numeric, rtol=1e-6)


def test_effective_inertia_is_one_over_the_inverse_inertia_diagonal():
    D = np.array([[2.0, 0.5], [0.5, 1.0]])           # D^-1 = [[1, -0.5], [-0.5, 2]] / 1.75
    np.testing.assert_allclose(effective_inertia(0.01 * np.linalg.inv(D), 0.01), [1.75, 0.875])
    assert effective_inertia(np.zeros((2, 2)), 0.01).tolist() == [np.inf, np.inf]


def test_safe_gains_and_dither_by_hand():
    kp, kd, ki = safe_gains([2.0, 0.01], 0.01, 0.3, [0.3, 0.6], 0.05)
    np.testing.assert_allclose(kd, [60.0, 0.3])      # kappa_d m / Ts
    np.testing.assert_allclose(kp, [1800.0, 18.0])   # kappa_p kd / Ts
    np.testing.assert_allclose(ki, [9000.0, 90.0])   # kappa_i kp / Ts
    np.testing.assert_allclose(dither_sigma([2.0, 0.01], 0.01, 0.005, [100.0, 100.0], 0.02),
                               [1.0, 0.005])          # dv m / Ts
    np.testing.assert_allclose(dither_sigma([2.0, 0.01], 0.01, 0.005, [10.0, 1e-3], 0.02),
                               [0.2, 2e-5])           # at most 2 % of the limit


def test_trusted_inertia_drops_at_once_grows_slowly_and_freezes_when_untrusted():
    trusted = TrustedInertia(2, growth=1.1)
    assert trusted.update([np.inf, 1.0]) is None     # nothing finite yet
    np.testing.assert_allclose(trusted.update([1.0, 1.0]), [1.0, 1.0])
    np.testing.assert_allclose(trusted.update([5.0, 0.5]), [1.1, 0.5])
    np.testing.assert_allclose(trusted.update([0.1, 0.1], trusted=False), [1.1, 0.5])
    np.testing.assert_allclose(trusted.update([np.inf, 0.6]), [1.21, 0.55])


def test_startup_probe_estimate_by_hand():
    """lam = 1, one joint, dydot = 2, 1, 3 after the probes 1, -1, 1 (by hand)."""
    probe = StartupProbe(1, 0.01, [10.0], floor=0.1, ramp_rate=2.0, torque_fraction=0.5,
                         probe_velocity=0.05, t=3.0, forgetting=1.0)
    probe._y_prev = np.zeros(1)
    y = 0.0
    for d, dy in ((1.0, 2.0), (-1.0, 1.0), (1.0, 3.0)):
        probe._probes.append(np.array([d]))      # as if probe() had drawn d
        y += dy
        probe.update([y])
    # G = S_yd / S_dd = (2 - 1 + 3) / 3; rss = S_yy - S_yd G = 14 - 16 / 3
    G = 4.0 / 3.0
    se = np.sqrt((14.0 - 16.0 / 3.0) / 2.0) / np.sqrt(3.0)
    np.testing.assert_allclose(probe.gain, [G])
    np.testing.assert_allclose(probe.standard_error, [se])
    assert not probe.known[0]                        # G < 3 se
    np.testing.assert_allclose(probe.inertia, [0.01 / (G + 3.0 * se)])


def test_startup_probe_ramps_from_the_floor_and_finds_the_gain_under_gravity():
    """dydot = G d + gravity + noise: the estimate is unbiased, the probe stops ramping."""
    rng = np.random.default_rng(3)
    G_true = np.array([0.002, 50.0])                  # inertias 5 and 2e-4 kg m^2
    probe = StartupProbe(2, 0.01, [100.0, 10.0], floor=1e-6, ramp_rate=2.0,
                         torque_fraction=0.5, probe_velocity=0.05, t=3.0, forgetting=0.98)
    first = probe.probe()
    np.testing.assert_allclose(np.abs(first), [1e-4, 1e-5])       # floor x torque limit
    y, d, known_at = np.zeros(2), first, [None, None]
    for k in range(300):
        y = y + G_true * d + 0.2 + rng.normal(0.0, 0.1, 2)          # gravity: +0.2 rad/s / sample
        probe.update(y)
        for j in range(2):
            if known_at[j] is None and probe.known[j]:
                known_at[j] = k
        d = probe.probe()
    assert None not in known_at
    assert known_at[1] < known_at[0]                  # the light joint responds first
    assert np.all(np.abs(probe.gain - G_true) < 3.0 * probe.standard_error)   # its interval
    np.testing.assert_allclose(probe.gain, G_true, rtol=0.5)
    assert abs(d[1]) == pytest.approx(0.05 / abs(probe.gain[1]))  # a kick of probe_velocity
    assert np.all(probe.inertia < 0.01 / G_true)      # the conservative side


D_COUPLED = np.array([[2.0, 0.6], [0.6, 0.25]])      # inertia matrix of a coupled 2-joint arm
GRAVITY = np.array([15.0, 3.0])                    # constant gravity torque [N m]


def _coupled_run(samples, noise, seed, estimator='integrated'):
    """ydot(k+1) = ydot(k) + Ts D^-1 (U(k) - gravity): a random probe plus a PD on the true
    velocity (any feedback: the regression takes the whole applied torque)."""
    rng = np.random.default_rng(seed)
    Ts, D_inv = 0.01, np.linalg.inv(D_COUPLED)
    probe = StartupProbe(2, Ts, [100.0, 100.0], floor=1e-6, ramp_rate=2.0, torque_fraction=0.5,
                         probe_velocity=0.05, forgetting=0.98, estimator=estimator)
    qd, q, u_prev = np.zeros(2), np.zeros(2), None
    for k in range(samples):
        y = qd + rng.normal(0.0, noise, 2)
        probe.update(y, u_prev)
        u = -np.array([40.0, 5.0]) * y - np.array([400.0, 50.0]) * q + probe.probe()
        qd = qd + Ts * D_inv @ (u - GRAVITY)
        q = q + Ts * qd
        u_prev = u
    return probe, Ts * np.diag(D_inv)


def test_integrated_response_is_exact_on_a_noise_free_coupled_plant():
    """Without noise ydot(k) = ydot(0) + D^-1 (T(k) - gravity t_k) exactly: W = D^-1."""
    probe, _ = _coupled_run(12, noise=0.0, seed=1)
    np.testing.assert_allclose(probe.response.W, np.linalg.inv(D_COUPLED), rtol=1e-6)
    assert np.all(probe.response.W_se < 1e-6)


def test_integrated_response_under_noise_is_unbiased_and_tighter_than_one_step():
    """Velocity noise 0.1 rad/s, 150 samples, 20 seeds: inside its 3-se interval 19 of 20 times,
    with a standard error a third or less of the one-step correlation's on the same data."""
    inside, ratio = 0, []
    for seed in range(20):
        integrated, G_true = _coupled_run(150, noise=0.1, seed=seed)
        one_step, _ = _coupled_run(150, noise=0.1, seed=seed, estimator='one_step')
        inside += bool(np.all(np.abs(integrated.gain - G_true) < 3 * integrated.standard_error))
        ratio.append(integrated.response.standard_error / one_step.standard_error)
    assert inside >= 19
    assert np.median(ratio) < 1 / 3


def test_integrated_probe_takes_the_tighter_estimate_per_joint():
    """Before n + 4 samples only the one-step estimate exists; after 150 the integrated one."""
    early, _ = _coupled_run(4, noise=0.1, seed=2)
    assert np.all(np.isinf(early.response.standard_error))
    np.testing.assert_array_equal(early.standard_error, early._one_step()[1])
    late, _ = _coupled_run(150, noise=0.1, seed=2)
    np.testing.assert_array_equal(late.gain, late.response.gain)
    np.testing.assert_array_equal(late.standard_error, late.response.standard_error)


def test_precise_waits_for_the_relative_confidence_half_width():
    probe = StartupProbe(1, 0.01, [10.0], floor=0.1, ramp_rate=2.0, torque_fraction=0.5,
                         probe_velocity=0.05, estimator='integrated', precision=0.3)
    probe.response.W, probe.response.W_se = np.array([[2.0]]), np.array([0.25])
    assert probe.known[0] and not probe.precise[0]        # 3 se = 0.75 > 0.3 |W|
    probe.response.W_se = np.array([0.2])
    assert probe.precise[0]                               # 3 se = 0.6 <= 0.6
    with pytest.raises(ValueError, match='estimator'):
        StartupProbe(1, 0.01, [10.0], 0.1, 2.0, 0.5, 0.05, estimator='two_step')


def test_probed_start_up_measures_the_puma3_inertia():
    """On the simulated PUMA 3 (velocity noise 0.01), the probe ends within 1 s with every
    joint's inertia between half and 1.1 times 1 / (D^-1)_jj at q0 (measured: 0.72-0.96)."""
    import dataclasses

    from sernn_experiment.closed_loop import build_controller, build_simulator
    from sernn_experiment.scenario import load_scenario

    scenario = load_scenario('arm_puma3')
    scenario = dataclasses.replace(scenario, controller=dict(
        scenario.controller, startup_law='probed', pd_kp=[0.0], pd_kd=[0.0],
        dither_amplitude=[0.0]))
    sim = build_simulator(scenario)
    ctrl = build_controller(scenario, sim.model)
    D = sim.model.inertia(np.asarray(sim.config.initial_position, dtype=float))
    free = 1.0 / np.diag(np.linalg.inv(D))
    for k in range(100):
        sim.step(ctrl.compute(k, sim.measured_velocity, None))
        if not ctrl._probing:
            break
    assert not ctrl._probing, 'the probe did not end within 1 s'
    assert np.all((ctrl.inertia > 0.5 * free) & (ctrl.inertia < 1.1 * free)), ctrl.inertia / free


def _config(n, **extra):
    # the fixed start-up PD (startup_law fixed), then the identified safe law
    values = dict(n_joints=n, torque_limit=[100.0], pd_kp=[1e4], pd_kd=[1e3],
                  safe_law='identified', dither_amplitude=[0.0], dither_velocity=[0.005],
                  startup_law='fixed', probe_velocity_step=0.0)
    return ControllerConfig.from_dict(dict(values, **extra))


def _plant_snapshot(m, Ts):
    """The snapshot of a decoupled plant ydot(k+1) = ydot(k) + Ts / m u(k) near rest."""
    n = len(m)
    return {'A': np.eye(n) / 1.5, 'B': np.diag(Ts / (1.5 * np.asarray(m))), 'C': np.zeros((n, n)),
            'E_o': np.zeros(n)}


def test_the_controller_uses_the_fixed_pd_in_start_up_then_the_identified_gains():
    m = np.array([4.0, 0.5, 1e-3])
    cfg = _config(3)
    ctrl = LoqController(cfg, lambda t: (np.zeros(3), np.zeros(3)))
    snap = _plant_snapshot(m, cfg.Ts)
    ctrl.compute(0, np.zeros(3), snap)
    assert ctrl.phase == 'startup'
    np.testing.assert_allclose(ctrl.pd.kd, [1e3] * 3)
    assert np.all(ctrl._dither_sigma() == 0.0)           # no dither before the model counts
    for k in range(1, 80):
        ctrl.compute(k, np.zeros(3), snap)
    assert ctrl.phase == 'loq'
    np.testing.assert_allclose(ctrl.inertia, m)
    np.testing.assert_allclose(ctrl.pd.kd, 0.45 * m / cfg.Ts)      # kappa_d 0.45 (default)
    np.testing.assert_allclose(ctrl.pd.kp, 0.3 * 0.45 * m / cfg.Ts ** 2)
    np.testing.assert_allclose(ctrl.pd.ki, 0.05 * 0.3 * 0.45 * m / cfg.Ts ** 3)
    np.testing.assert_allclose(ctrl._dither_sigma(), 0.005 * m / cfg.Ts)
    # the start-up PD bounds the inertia: m <= pd_kd Ts / kappa_d
    low = LoqController(_config(3, pd_kd=[30.0]), lambda t: (np.zeros(3), np.zeros(3)))
    for k in range(80):
        low.compute(k, np.zeros(3), snap)
    np.testing.assert_allclose(low.inertia, np.minimum(m, 30.0 * cfg.Ts / 0.45))


@pytest.mark.parametrize('n', [2, 3, 6, 7])
def test_one_configuration_tracks_on_2_3_6_and_7_joints(n):
    """Decoupled plant, inertias 10 .. 1e-3 kg m^2, velocity noise 0.01: bounded and tracking."""
    rng = np.random.default_rng(n)
    cfg = _config(n, pd_kp=[0.0], pd_kd=[0.0], startup=False)   # identified from sample 0
    m = np.logspace(1, -3, n)
    Ts = cfg.Ts

    def reference(t):
        w = 0.5 + 0.1 * np.arange(n)
        return 0.2 * np.sin(w * t), 0.2 * w * np.cos(w * t)

    ctrl = LoqController(cfg, reference)
    snap = _plant_snapshot(m, Ts)
    q, qd, err = np.zeros(n), np.zeros(n), []
    for k in range(1000):
        y = qd + rng.normal(0.0, 0.1, n)
        u = ctrl.compute(k, y, snap)
        qd = qd + Ts * np.clip(u, -100.0, 100.0) / m
        q = q + Ts * qd
        if k >= 200:
            err.append(q - reference((k + 1) * Ts)[0])
    rms = float(np.sqrt(np.mean(np.square(err))))
    assert np.all(np.isfinite(err)) and rms < 0.05, rms
    np.testing.assert_allclose(ctrl.inertia, m, rtol=0.05)


def test_the_probes_velocity_step_bounds_the_hand_over_on_a_light_wrist():
    # docs/results/arms.md, "The identifier scaling its signals": PUMA 600 (joint 6's
    # inertia 1.6e-5 kg m^2 at a 21.3 N m limit), seed 4, relative sines. At the
    # start-up's hand-over (0.93 s) 0.033 of the LOQ torque, 0.1 N m, whips joint 6 from
    # -0.4 to 69 rad/s in one sample; bounded by the probe's inertia (1 rad/s per sample
    # more than the safe law) it stays near the reference's speed
    from sernn_experiment.closed_loop import run_scenario
    from sernn_experiment.scenario import load_scenario
    from sernn_experiment.sweep_catalogue import ALL_CONTROLLERS
    reference = load_scenario('ref_relative_sines').reference

    def wrist_speed(**change):
        controller = dict(ALL_CONTROLLERS['loq_probed+scaled'], **change)
        controller.pop('_identifier')
        log = run_scenario('arm_puma600', seed=4, controller=controller, duration=1.2,
                           identifier={'overrides': {'scaling': 'auto'}},
                           reference=reference).log
        return np.nanmax(np.abs(log['qd'][:, 5]))
    assert wrist_speed() > 50.0
    assert wrist_speed(probe_velocity_step=1.0) < 5.0


def test_a_negative_probe_velocity_step_is_refused_by_name():
    with pytest.raises(ValueError, match='probe_velocity_step'):
        ControllerConfig.from_dict({'probe_velocity_step': -1.0})


def test_the_default_is_the_measured_nothing_per_arm_configuration():
    # the controller's default (and its old name any_arm) = the catalogue's
    # loq_probed+scaled+step, measured on 240 runs of four arms (docs/results/arms.md),
    # with the identifier node's default scaling its signals as that entry's did; an arm
    # scenario's tuned_pd never reaches it
    import yaml
    from sernn_experiment.sweep import _with_arm_tuning
    from sernn_experiment.sweep_catalogue import ALL_CONTROLLERS
    from sernn_ident.node_parameters import DEFAULTS
    measured = dict(ALL_CONTROLLERS['loq_probed+scaled+step'])
    assert measured.pop('_identifier') == {'scaling': 'auto'}
    assert yaml.safe_load(DEFAULTS['preset_overrides'])['scaling'] == 'auto'
    default = ControllerConfig.from_dict({})
    # since the eleventh session the default observes positions through ginv linearised at
    # 0 (the same numbers on these arms to 4 digits; any angle allowed), the entry ginv; since
    # the twelfth, rho 30 (the entry, a puma3 variant, has the preset's 20)
    assert ControllerConfig.from_dict(measured).position_observation == 'ginv'
    assert ControllerConfig.from_dict(measured).rho == [20.0] * 3
    assert default == ControllerConfig.from_dict(dict(measured, rho=30.0,
                                                      position_observation='linearised'))
    assert default == ControllerConfig.from_dict({'preset': 'any_arm'})
    assert default.startup_law == 'probed' and not any(default.pd_kp)
    tuned = {'pd_kp': [1.0, 2.0], 'pd_kd': [3.0, 4.0], 'dither_amplitude': [0.5, 0.5]}
    assert _with_arm_tuning({'preset': 'default'}, tuned) == {'preset': 'default'}


@pytest.mark.parametrize('delay', [0, 1])
def test_the_probe_pairs_each_kick_with_the_sample_it_acts_over(delay):
    """Behind a one-sample command delay a kick d(k) moves ydot(k+2), not ydot(k+1): the
    probe told the delay finds the gain, one pairing it with the next sample finds none
    (with delay 0 the roles swap: the plant has no delay)."""
    rng = np.random.default_rng(11)
    G_true = 0.5
    probes = {told: StartupProbe(1, 0.01, [10.0], floor=0.1, ramp_rate=1.0,
                                 torque_fraction=0.5, probe_velocity=0.05, forgetting=0.99,
                                 delay=told) for told in (0, 1)}
    kicks = {told: [np.zeros(1)] * 2 for told in probes}
    y = {told: np.zeros(1) for told in probes}
    for _ in range(400):
        for told, probe in probes.items():
            acting = kicks[told][-1 - delay]          # d(k-delay) acts over k -> k+1
            y[told] = y[told] + G_true * acting + rng.normal(0.0, 0.02, 1)
            probe.update(y[told])
            kicks[told] = kicks[told][-2:] + [probe.probe()]
    right, wrong = probes[delay], probes[1 - delay]
    assert right.known[0] and right.gain[0] == pytest.approx(G_true, rel=0.1)
    assert not wrong.known[0] and abs(wrong.gain[0]) < 0.25 * G_true
