"""The simulator's actuator model (issue 17): step response and rate limit measured on the sim.

A step of the command on a held-still arm (gravity off is not needed: only the
torque the joints receive is looked at). The time constant is measured from
the published (applied) torque, the mean over each sample of the lag's output:
for a first-order lag the remainder ``u - applied(k)`` shrinks by
``exp(-Ts / T)`` per sample, whatever the mean's constant factor.
"""

import numpy as np
import pytest

from puma_sim.actuator import Actuator, rate_limits
from puma_sim.simulator import ArmSimulator, SimulatorConfig

Ts = 0.01


def _sim(**params):
    return ArmSimulator(SimulatorConfig.from_dict(dict(velocity_noise_variance=0.0, **params)))


def _step_response(sim, u, samples):
    applied = []
    for _ in range(samples):
        sim.step(u)
        applied.append(sim.applied_effort)
    return np.array(applied)


@pytest.mark.parametrize('bandwidth', [5.0, 20.0])
def test_step_response_time_constant_matches_the_bandwidth(bandwidth):
    sim = _sim(actuator_model=True, actuator_bandwidth=[bandwidth], actuator_rate_limit=[1e9])
    u = np.array([10.0, -20.0, 5.0])            # small: never at the rate limit
    applied = _step_response(sim, u, 8)
    remainder = u - applied
    # u - applied(k+1) = exp(-Ts/T) (u - applied(k))  ->  T = -Ts / ln(ratio)
    ratio = remainder[1:] / remainder[:-1]
    T = -Ts / np.log(ratio)
    np.testing.assert_allclose(T, 1.0 / (2 * np.pi * bandwidth), rtol=1e-9)
    # the commanded torque is the step itself; the actuator's state is the lag's value
    np.testing.assert_array_equal(sim.commanded_effort, u)
    np.testing.assert_allclose(sim.actuator_torque,
                               u * (1 - np.exp(-8 * Ts * 2 * np.pi * bandwidth)), rtol=1e-9)


def test_rate_limit_from_the_parameter_and_from_the_joint_limits():
    limits = np.array([97.6, 186.4, 89.4])
    sim = _sim(actuator_model=True, actuator_bandwidth=[0.0], actuator_rate_limit=[0.0],
               actuator_slew_time=0.05)
    applied = _step_response(sim, limits, 10)    # full-limit step: rises at limit / 0.05 s
    rate = np.diff(applied, axis=0) / Ts
    np.testing.assert_allclose(rate[:3], np.tile(limits / 0.05, (3, 1)), rtol=1e-9)
    np.testing.assert_allclose(applied[-1], limits)  # there after 0.05 s, and held
    sim = _sim(actuator_model=True, actuator_bandwidth=[20.0], actuator_rate_limit=[1000.0])
    applied = _step_response(sim, -limits, 5)
    # lag + rate limit: the initial slew is the rate limit (the lag would ask for more)
    np.testing.assert_allclose(np.diff(applied, axis=0)[:3] / Ts, -1000.0, rtol=1e-9)


def test_off_is_the_thesis_and_saturation_comes_first():
    u = np.array([300.0, -5.0, 1.0])
    off = _sim()
    on = _sim(actuator_model=True, actuator_bandwidth=[0.0], actuator_rate_limit=[1e9],
              actuator_slew_time=0.0)
    off.step(u)
    on.step(u)
    np.testing.assert_array_equal(off.applied_effort, off.commanded_effort)
    np.testing.assert_array_equal(off.commanded_effort, [97.6, -5.0, 1.0])
    assert off.actuator_torque is None
    # a 1e9 N m/s actuator (97.6 N m in 0.1 us) = no actuator, up to the sub-stepped
    # integration and the mean over that 0.1 us
    np.testing.assert_allclose(on.applied_effort, off.applied_effort, rtol=1e-5)
    np.testing.assert_allclose(on.q, off.q, rtol=1e-4)


def test_exact_interval_solution():
    act = Actuator([20.0], [100.0])
    T = 1 / (2 * np.pi * 20.0)
    # 10 N m: slews at 100 N m/s until |u - x| = r T, then the exponential
    t1 = (10.0 - 100.0 * T) / 100.0
    end, mean = act.advance([10.0], 0.2)
    x1 = 100.0 * t1
    expected_end = 10.0 - (10.0 - x1) * np.exp(-(0.2 - t1) / T)
    expected_mean = (x1 / 2 * t1 + 10.0 * (0.2 - t1)
                     - (10.0 - x1) * T * (1 - np.exp(-(0.2 - t1) / T))) / 0.2
    assert end[0] == pytest.approx(expected_end) and mean[0] == pytest.approx(expected_mean)
    np.testing.assert_array_equal(rate_limits([0.0, 50.0], 0.0, [1.0, 2.0]), [np.inf, 50.0])


def test_closed_loop_logs_command_and_received_torque():
    from sernn_experiment.closed_loop import run_scenario
    result = run_scenario('thesis_7_4_1', seed=1, duration=0.6,
                          sim={'actuator_model': True, 'actuator_bandwidth': [20.0]})
    u, applied = result.log['u'], result.log['applied']
    limits = np.array([97.6, 186.4, 89.4])
    assert np.max(np.abs(applied - np.clip(u, -limits, limits))) > 1.0   # the lag shows
    # never faster than the joint-limit rate (limit / 0.05 s), mean over a sample included
    assert np.all(np.abs(np.diff(applied, axis=0)) <= limits / 0.05 * Ts * (1 + 1e-9))
