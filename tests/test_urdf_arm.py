"""URDF arms in puma_sim: against Pinocchio on the same URDF, energy, the PUMA 3 URDF.

* config/arms/puma3.urdf (scripts/write_puma3_urdf.py) equals the built-in
  3-joint model and the closed form of Appendix A;
* one thesis-Euler step (substeps 1: ``qd+ = qd + a Ts``) of the simulator
  gives an acceleration whose inverse dynamics (RNEA on a model the test
  parses itself) is the applied torque less the URDF's damping and friction
  (``friction_integration: explicit``), and with the default implicit friction
  the rigid-body step followed by the friction law at the step's end;
* zero torque and no friction conserve energy (RK4);
* limits, damping, friction, locked fingers and the payload link come from the URDF.

Tests on robots of example-robot-data skip when the wheel is not installed.
"""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from puma_sim import closed_form as cf
from puma_sim.arm_model import make_arm
from puma_sim.simulator import ArmSimulator, SimulatorConfig
from puma_sim.urdf_arm import example_robot_urdf, example_robots_installed

PUMA3_URDF = Path(__file__).resolve().parents[1] / 'config' / 'arms' / 'puma3.urdf'
NEEDS_ROBOTS = pytest.mark.skipif(
    not example_robots_installed(),
    reason='example-robot-data not installed (make arms, or pip install --no-deps -r '
           'requirements/arms.txt)')

L1, L2, M1, M2 = 0.5, 0.4, 3.0, 2.0
#: A planar 2-link arm (axes along y) with damping, friction and a prismatic finger.
TWO_LINK = f"""<?xml version="1.0"?>
<robot name="two_link">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><axis xyz="0 1 0"/>
    <limit effort="40" lower="-2" upper="2" velocity="2.5"/>
    <dynamics damping="0.7" friction="0.2"/>
  </joint>
  <link name="upper"><inertial><origin xyz="{L1 / 2} 0 0"/><mass value="{M1}"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.07" iyz="0" izz="0.07"/></inertial></link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/><origin xyz="{L1} 0 0"/><axis xyz="0 1 0"/>
    <limit effort="15" lower="-2.5" upper="2.5" velocity="3"/>
    <dynamics damping="0.3" friction="0.1"/>
  </joint>
  <link name="fore"><inertial><origin xyz="{L2 / 2} 0 0"/><mass value="{M2}"/>
    <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial></link>
  <joint name="tip_joint" type="fixed">
    <parent link="fore"/><child link="tip"/><origin xyz="{L2} 0 0"/>
  </joint>
  <link name="tip"/>
  <joint name="finger_joint" type="prismatic">
    <parent link="tip"/><child link="finger"/><axis xyz="1 0 0"/>
    <limit effort="10" lower="0.01" upper="0.04" velocity="0.1"/>
  </joint>
  <link name="finger"><inertial><mass value="0.1"/>
    <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
</robot>
"""


def _configurations(n, count=5, seed=3):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.5, 1.5, (count, n)), rng.uniform(-2, 2, (count, n))


def test_puma3_urdf_equals_built_in_model_and_closed_form():
    urdf = make_arm(description=SimulatorConfig.from_dict(
        {'arm_model': 'urdf', 'urdf_path': str(PUMA3_URDF)}).arm())
    built_in = make_arm('puma3')
    # a URDF carries no gravity: Pinocchio's 9.81 m/s^2; Appendix A's GR = 9.80
    np.testing.assert_allclose(urdf.model.gravity.linear, [0, 0, -9.81])
    urdf.model.gravity = pin.Motion(np.array([0, 0, -9.80]), np.zeros(3))
    for payload in (0.0, 2.3):
        urdf.set_payload(payload)
        built_in.set_payload(payload)
        for q, v in zip(*_configurations(3, 20)):
            np.testing.assert_allclose(urdf.inertia(q), built_in.inertia(q), atol=1e-12)
            np.testing.assert_allclose(urdf.nonlinear_effects(q, v),
                                       built_in.nonlinear_effects(q, v), atol=1e-11)
            # Appendix A's closed form: independent of both Pinocchio models
            np.testing.assert_allclose(urdf.inertia(q), cf.inertia(q, payload), atol=1e-9)
            np.testing.assert_allclose(urdf.gravity(q), cf.gravity(q, payload), atol=1e-9)


def test_urdf_limits_friction_fingers_come_from_the_urdf():
    config = SimulatorConfig.from_dict({'arm_model': 'urdf', 'robot_description': TWO_LINK})
    arm = config.arm()
    assert config.joint_names == ['shoulder', 'elbow']          # the finger is locked
    np.testing.assert_array_equal(config.effort_limit, [40.0, 15.0])
    np.testing.assert_array_equal(config.viscous_friction, [0.7, 0.3])
    np.testing.assert_array_equal(config.coulomb_friction, [0.2, 0.1])
    np.testing.assert_array_equal(arm.velocity_limit, [2.5, 3.0])
    np.testing.assert_array_equal(arm.lower_position_limit, [-2.0, -2.5])
    # the locked finger (0.1 kg at q_finger clipped to its lower limit 0.01) and the
    # payload (at 'tip', the link fixed to the last joint farthest from it) weigh on
    # the joints as point masses at x = L1 + L2 (+ 0.01): hand-derived statics
    # with the arm stretched along x, gravity -9.81 z: G = -g sum m_i x_i (about y)
    g = 9.81
    model = make_arm(description=arm)
    unloaded = model.gravity(np.zeros(2))
    expected = -g * np.array([M1 * L1 / 2 + M2 * (L1 + L2 / 2) + 0.1 * (L1 + L2 + 0.01),
                              M2 * L2 / 2 + 0.1 * (L2 + 0.01)])
    np.testing.assert_allclose(unloaded, expected, rtol=1e-12)
    model.set_payload(1.5)
    np.testing.assert_allclose(model.gravity(np.zeros(2)) - unloaded,
                               -g * 1.5 * np.array([L1 + L2, L2]), rtol=1e-12)


def test_continuous_joint_is_a_revolute_one_without_position_limits():
    xml = TWO_LINK.replace('type="revolute"', 'type="continuous"', 1)
    config = SimulatorConfig.from_dict({'arm_model': 'urdf', 'robot_description': xml})
    arm, same = config.arm(), SimulatorConfig.from_dict(
        {'arm_model': 'urdf', 'robot_description': TWO_LINK}).arm()
    assert arm.n == 2 and arm.model.nq == 2
    lower, upper = same.lower_position_limit[1], same.upper_position_limit[1]
    np.testing.assert_array_equal(arm.lower_position_limit, [-np.inf, lower])
    np.testing.assert_array_equal(arm.upper_position_limit, [np.inf, upper])
    np.testing.assert_array_equal(arm.effort_limit, same.effort_limit)
    # the same dynamics as the revolute joint, one step from a configuration past a turn
    sims = [ArmSimulator(SimulatorConfig.from_dict(dict(
        {'arm_model': 'urdf', 'robot_description': x}, initial_position=[7.0, 0.3],
        initial_velocity=[1.0, -0.5], velocity_noise_variance=0.0))) for x in (xml, TWO_LINK)]
    for sim in sims:
        sim.step(np.array([1.0, -0.5]))
    np.testing.assert_array_equal(sims[0].q, sims[1].q)
    np.testing.assert_array_equal(sims[0].qd, sims[1].qd)


@NEEDS_ROBOTS
def test_kinova_with_continuous_joints_loads_by_name():
    arm = SimulatorConfig.from_dict({'arm_model': 'kinova'}).arm()
    assert arm.n == 6 and arm.model.nq == 6
    assert np.isinf(arm.upper_position_limit[[0, 3, 5]]).all()     # its continuous joints
    assert np.isfinite(arm.upper_position_limit[[1, 2, 4]]).all()


@pytest.mark.parametrize('xml, allowed', [
    (TWO_LINK.replace('<parent link="upper"/>', '<parent link="base"/>'), 'not the child'),
    ('<robot name="bad"', 'not a URDF'),
], ids=['branch', 'unparsable'])
def test_urdf_that_is_not_a_serial_revolute_chain_is_refused(xml, allowed):
    with pytest.raises(ValueError, match='arm_model') as error:
        SimulatorConfig.from_dict({'arm_model': 'urdf', 'robot_description': xml})
    assert allowed in str(error.value)


def test_urdf_arm_without_a_description_is_refused():
    with pytest.raises(ValueError, match='robot_description'):
        SimulatorConfig.from_dict({'arm_model': 'urdf'})


def _independent_model(xml):
    """The test's own Pinocchio model of ``xml``: prismatic joints locked at their lower limit."""
    full = pin.buildModelFromXML(xml)
    lock = [j for j in range(1, full.njoints) if 'JointModelP' in full.joints[j].shortname()]
    q_lock = np.clip(pin.neutral(full), full.lowerPositionLimit, full.upperPositionLimit)
    return pin.buildReducedModel(full, lock, q_lock) if lock else full


def _step_satisfies_inverse_dynamics(params, xml):
    model = _independent_model(xml)
    data = model.createData()
    n = model.nv
    for q, v in zip(*_configurations(n)):
        config = SimulatorConfig.from_dict(dict(
            params, integrator='euler', substeps=1, initial_position=q.tolist(),
            initial_velocity=v.tolist(), velocity_noise_variance=0.0,
            payload_pickup_time=-1.0, friction_integration='explicit'))
        sim = ArmSimulator(config)
        tau = 0.2 * config.effort_limit * np.sin(np.arange(1, n + 1))
        sim.step(tau)
        a = (sim.qd - v) / sim.Ts
        expected = tau - config.viscous_friction * v - config.coulomb_friction * np.sign(v)
        np.testing.assert_allclose(pin.rnea(model, data, q, v, a), expected,
                                   atol=1e-8 * np.abs(tau).max())
        # and the position update of eq. 2.46
        np.testing.assert_allclose(sim.q, q + v * sim.Ts + 0.5 * a * sim.Ts ** 2, atol=1e-12)
        # implicit friction (the default): the rigid-body step, then at q+ the friction
        # acts on the new velocity: D(q+) (qd+ - qd_free) / Ts = -b qd+ - F sign(qd+)
        implicit = ArmSimulator(SimulatorConfig.from_dict(dict(
            config.to_dict(), friction_integration='implicit')))
        implicit.step(tau)
        a_free = pin.aba(model, data, q, v, tau)
        np.testing.assert_allclose(implicit.q, q + v * sim.Ts + 0.5 * a_free * sim.Ts ** 2,
                                   atol=1e-12)
        D = pin.crba(model, data, implicit.q)
        D = np.triu(D) + np.triu(D, 1).T
        v_next, v_free = implicit.qd, v + a_free * sim.Ts
        assert np.all(v_next != 0)                         # these configurations slip
        np.testing.assert_allclose(
            D @ (v_next - v_free) / sim.Ts,
            -config.viscous_friction * v_next - config.coulomb_friction * np.sign(v_next),
            atol=1e-8 * np.abs(tau).max())


def test_step_of_urdf_arm_satisfies_rnea_of_the_same_urdf():
    _step_satisfies_inverse_dynamics({'arm_model': 'urdf', 'robot_description': TWO_LINK},
                                     TWO_LINK)
    _step_satisfies_inverse_dynamics({'arm_model': 'urdf', 'urdf_path': str(PUMA3_URDF)},
                                     PUMA3_URDF.read_text())


@NEEDS_ROBOTS
@pytest.mark.parametrize('name', ['ur5', 'panda'])
def test_step_of_example_robot_satisfies_rnea(name):
    _step_satisfies_inverse_dynamics({'arm_model': name}, example_robot_urdf(name).read_text())


def _energy_drift(params, seconds=2.0):
    sim = ArmSimulator(SimulatorConfig.from_dict(dict(
        params, velocity_noise_variance=0.0, effort_limit=[1e5], viscous_friction=[0.0],
        coulomb_friction=[0.0], payload_pickup_time=-1.0, initial_position=[0.3],
        initial_velocity=[0.8])))
    E0, worst = sim.energy(), 0.0
    for _ in range(int(round(seconds / sim.Ts))):
        sim.step(np.zeros(sim.n))
        worst = max(worst, abs(sim.energy() - E0))
    kinetic = 0.5 * sim.qd @ sim.model.inertia(sim.q) @ sim.qd
    return worst, E0, kinetic


def test_urdf_arm_conserves_energy_without_torque_and_friction():
    worst, E0, kinetic = _energy_drift({'arm_model': 'urdf', 'robot_description': TWO_LINK})
    assert kinetic > 0.1                        # it moves
    assert worst < 1e-6 * max(1.0, abs(E0))


@NEEDS_ROBOTS
@pytest.mark.parametrize('name', ['ur5', 'panda'])
def test_example_robot_conserves_energy(name):
    """The drift is RK4's (it falls as h^4: 4^4 = 256 from 4 to 16 substeps), not the model's."""
    coarse, E0, kinetic = _energy_drift({'arm_model': name, 'substeps': 4})
    fine, _, _ = _energy_drift({'arm_model': name, 'substeps': 16})
    assert kinetic > 0.1
    assert fine < 1e-6 * max(1.0, abs(E0))
    assert fine < coarse / 100


@NEEDS_ROBOTS
def test_panda_fingers_locked_and_payload_at_the_tcp():
    arm = SimulatorConfig.from_dict({'arm_model': 'panda'}).arm()
    assert arm.joint_names == tuple(f'panda_joint{i}' for i in range(1, 8))
    np.testing.assert_array_equal(arm.effort_limit, [87.0] * 4 + [12.0] * 3)
    # panda_joint8 (0.107 m) + hand (rotated about z) + TCP (0.1034 m) along joint 7's z
    np.testing.assert_allclose(arm.payload_placement.translation, [0, 0, 0.2104], atol=1e-9)
