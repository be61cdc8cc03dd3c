"""Implicit joint damping and Coulomb friction (puma_sim/joint_friction.py).

* one joint, by hand: ``v+ = sign(v) max(0, I |v| - h F) / (I + h B)``;
* coupled joints (random SPD inertias, seeded): the result satisfies the
  optimality conditions of the set-valued friction law, and the active-set
  solver equals scipy's BVLS on the dual problem, an independent solution;
* the example robots whose URDF damping makes the explicit step unstable
  (xArm7, Z1): implicit, zero torque, the energy never grows and stays finite;
  explicit, the same run blows up (why implicit is the default);
* without friction both rules integrate bit for bit alike.
"""

import numpy as np
import pytest

from puma_sim.joint_friction import _active_set, _bounded_least_squares, dissipate
from puma_sim.simulator import ArmSimulator, SimulatorConfig
from puma_sim.urdf_arm import example_robots_installed

NEEDS_ROBOTS = pytest.mark.skipif(
    not example_robots_installed(),
    reason='example-robot-data not installed (make arms, or pip install --no-deps -r '
           'requirements/arms.txt)')

H = 0.0025


@pytest.mark.parametrize('v, B, F, expected', [
    (2.0, 0.0, 0.0, 2.0),
    (2.0, 4.0, 0.0, 0.5 * 2.0 / (0.5 + H * 4.0)),
    (2.0, 0.0, 100.0, (0.5 * 2.0 - H * 100.0) / 0.5),        # slips, slowed
    (-2.0, 1.0, 100.0, -(0.5 * 2.0 - H * 100.0) / (0.5 + H)),
    (0.3, 1.0, 100.0, 0.0),                                  # I |v| < h F: it sticks
    (0.0, 0.0, 1.0, 0.0),
])
def test_one_joint_by_hand(v, B, F, expected):
    out = dissipate(np.array([[0.5]]), np.array([v]), H, np.array([B]), np.array([F]))
    assert out[0] == pytest.approx(expected, rel=1e-12, abs=1e-15)


def _optimality_error(A, b, bound, v_next):
    """Largest violation of ``A v+ = b - p`` with p in the friction law, relative to the bound."""
    p = b - A @ v_next
    rubbing = bound > 0
    moving = rubbing & (v_next != 0)
    stuck = rubbing & ~moving
    err = np.concatenate([np.abs(p[~rubbing]),
                          np.abs(p[moving] - bound[moving] * np.sign(v_next[moving])),
                          np.maximum(0.0, np.abs(p[stuck]) - bound[stuck])])
    return err.max(initial=0.0) / bound.max()


def test_coupled_joints_satisfy_the_friction_law_and_equal_bvls():
    rng = np.random.default_rng(7)
    checked = sticking = 0
    for _ in range(500):
        n = int(rng.integers(2, 8))
        X = rng.normal(size=(n, n))
        M = X @ X.T + 0.01 * np.eye(n)
        B = rng.uniform(0, 2, n) * (rng.random(n) < 0.7)
        F = rng.uniform(0, 3, n) * (rng.random(n) < 0.8)
        v = rng.normal(size=n) * (rng.random(n) < 0.7)
        if not F.any():
            continue
        A, b, bound = M + H * np.diag(B), M @ v, H * F
        fast = _active_set(A, b, bound, v)
        assert fast is not None
        reference = _bounded_least_squares(A, b, bound)
        assert _optimality_error(A, b, bound, fast) < 1e-9
        np.testing.assert_allclose(fast, reference, atol=1e-10 * max(1.0, np.abs(fast).max()))
        np.testing.assert_array_equal(dissipate(M, v, H, B, F), fast)
        checked += 1
        sticking += int(np.any((fast == 0) & (F > 0)))
    assert checked > 300 and sticking > 50          # both regimes were exercised


def _zero_torque_energies(arm, q0, rule, steps=300):
    sim = ArmSimulator(SimulatorConfig.from_dict({
        'arm_model': arm, 'initial_position': q0, 'velocity_noise_variance': 0.0,
        'payload_pickup_time': -1.0, 'friction_integration': rule}))
    energies = [sim.energy()]
    with np.errstate(all='ignore'):
        for _ in range(steps):
            sim.step(np.zeros(sim.n))
            energies.append(sim.energy())
    return np.array(energies), sim


@NEEDS_ROBOTS
@pytest.mark.parametrize('arm, q0', [('xarm7', [0, 0, 0, 1.0, 0, 1.0, 0]),
                                     ('z1', [0, 1.0, -1.0, 0, 0, 0])])
def test_urdf_damping_is_stable_implicitly_and_not_explicitly(arm, q0):
    energies, sim = _zero_torque_energies(arm, q0, 'implicit')
    assert np.all(np.isfinite(energies)) and np.all(np.abs(sim.qd) < 10.0)
    assert np.all(np.diff(energies) <= 1e-9 * abs(energies[0]))
    assert energies[-1] < energies[0] - 1.0                  # it fell and lost energy
    explicit, _ = _zero_torque_energies(arm, q0, 'explicit')
    assert not np.all(np.isfinite(explicit)) or np.nanmax(explicit) > 1e3 * abs(energies[0])


def test_without_friction_both_rules_are_the_same_integration():
    runs = []
    for rule in ('implicit', 'explicit'):
        sim = ArmSimulator(SimulatorConfig.from_dict({
            'initial_position': [0.2, -0.3, 0.4], 'initial_velocity': [0.5, 0.0, -1.0],
            'velocity_noise_variance': 0.0, 'friction_integration': rule}))
        for k in range(50):
            sim.step(np.array([10.0, 40.0 * np.sin(0.1 * k), 1.0]))
        runs.append((sim.q.copy(), sim.qd.copy()))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])
