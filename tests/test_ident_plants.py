"""Plants 1-4 reproduce the printed equations; the swing leg conserves energy."""

import math

import numpy as np
import pytest

from sernn_ident.plants import (plant1_input, plant2_input, plant3_input, plant4_input,
                                simulate)
from sernn_ident.swing_leg import SwingLeg, simulate_swing_leg


def test_plant1_spot_values():
    u, y = simulate(1, 5)
    assert u[0] == pytest.approx(0.5 - 0.0 + 0.05)
    assert y[0] == 0.0
    assert y[1] == pytest.approx(0.3 * 0.55 - 0.01)                 # 0.155
    u1 = 0.5 * math.cos(2 * math.pi * 90 * 0.01 / 5) - 0.8 * math.sin(
        2 * math.pi * 90 * 0.01 / 30) + 0.05
    s = 0.155
    y2 = 0.25 * s ** 2 + 0.2 * s + 0.45 * math.sin(0.5 * s) * math.cos(0.4 * s) + 0.3 * u1 - 0.01
    assert y[2] == pytest.approx(y2, abs=1e-14)
    assert plant1_input(101) == pytest.approx(0.2 * 1.01 - 1.2)
    assert plant1_input(300) == pytest.approx(-0.05 * 3.0 + 0.4)
    assert plant1_input(500) == pytest.approx(0.6 * math.sin(2 * math.pi * 5 / 120)
                                              + 0.3 * math.cos(2 * math.pi * 100 * 5 / 45))


def test_plant2_spot_values():
    u, y = simulate(2, 3)
    assert u[0] == pytest.approx(0.5 + 0.075)
    assert y[1] == pytest.approx(0.3 * 0.575 - 0.02)
    s = y[1]
    assert y[2] == pytest.approx(0.25 * s ** 2 - 0.2 * s + 0.45 * math.sin(0.5 * s)
                                 * math.cos(0.4 * s) + 0.3 * u[1] - 0.02, abs=1e-14)
    assert plant2_input(300) == pytest.approx(0.2 * 3.0 - 1.2)
    assert plant2_input(600) == pytest.approx(0.3 * math.sin(2 * math.pi * 70 * 6 / 120)
                                              + 0.3 * math.cos(2 * math.pi * 10 * 6 / 45))


def test_plant3_spot_values():
    u, y = simulate(3, 4)
    assert u[0] == pytest.approx(0.3)
    assert y[1] == pytest.approx(0.25 * 0.3)
    a, b = y[2], y[1]
    assert y[3] == pytest.approx(0.2 * a ** 2 - 0.2 * a + 0.25 * b + 0.45 * math.sin(
        0.5 * (a + b)) * math.cos(0.5 * (a + b)) + 0.25 * u[2], abs=1e-14)
    assert plant3_input(150) == pytest.approx(0.45)
    assert plant3_input(250) == pytest.approx(0.47)


def test_plant4_spot_values():
    u, y = simulate(4, 2)
    assert u[0] == pytest.approx(0.45) and plant4_input(0) == pytest.approx(0.45)
    assert y[0] == pytest.approx(1.5 * (0.2 * math.exp(0.45 + math.sin(4.5))
                                        + 0.9 * math.sin(0.45 + 20 * math.exp(0.225))))


@pytest.mark.parametrize('plant, lo, hi', [(1, -0.70, 1.32), (2, -0.36, 0.44),
                                           (3, -0.32, 0.38), (4, -1.21, 1.87)])
def test_plant_ranges_match_benchmarks_md(plant, lo, hi):
    _, y = simulate(plant, 1000)
    assert y.min() == pytest.approx(lo, abs=0.006) and y.max() == pytest.approx(hi, abs=0.006)


def test_swing_leg_conserves_energy_without_damping_and_tendons():
    leg = SwingLeg()
    leg.b_hip = leg.b_knee = 0.0
    leg.k_el = 0.0
    leg.x = np.array([0.6, -0.4, 0.0, 0.0, 0.0])
    e0 = leg.energy()
    for _ in range(100):
        leg.step([0.0, 0.0])
    assert leg.energy() == pytest.approx(e0, rel=1e-6)


def test_swing_leg_rest_and_response():
    leg = SwingLeg()
    rest = leg.angles()
    for _ in range(50):
        out = leg.step([0.0, 0.0])
    np.testing.assert_allclose(out, rest, atol=1e-4)
    u, y = simulate_swing_leg(300)
    assert u.shape == (300, 2) and y.shape == (300, 2) and np.all(np.isfinite(y))
    assert np.ptp(y[:, 0]) > 0.1 and np.ptp(y[:, 1]) > 0.05
