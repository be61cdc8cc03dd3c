"""The LOQ law with a snapshot that carries signal scales computes in the user's units."""

import numpy as np
from sernn_ident.activation import Activation

from loq_controller.controller import ControllerConfig, LoqController
from loq_controller.references import Reference


def _reference():
    return Reference.from_dict({'joints': [
        {'profile': 'sinusoid', 'amplitude': 0.2, 'frequency': 0.5}] * 3}, [0.0, 0.0, 0.0])


def _snapshot(rng, scales=None):
    snap = {'A': np.eye(3) + 0.1 * rng.normal(size=(3, 3)),
            'B': 0.5 * np.eye(3) + 0.05 * rng.normal(size=(3, 3)),
            'C': 0.1 * rng.normal(size=(3, 3)),
            'E_o': 0.01 * rng.normal(size=(3, 1))}
    if scales:
        snap.update({k: np.reshape(v, (3, 1)) for k, v in scales.items()})
    return snap


def _controller():
    cfg = ControllerConfig.from_dict({'preset': 'thesis', 'reference_prediction': 'exact',
                                      'R': 0.0})
    return cfg, LoqController(cfg, _reference())


def test_scaled_model_meets_the_desired_velocity_in_user_units():
    """R = 0: the scaled model's v(k+1), mapped back, hits qd_d(k+1) with u in N m."""
    rng = np.random.default_rng(5)
    s_y, o_y = np.array([2.0, 0.5, 4.0]), np.array([0.1, -0.2, 0.05])
    s_u, o_u = np.array([30.0, 10.0, 3.0]), np.array([5.0, -1.0, 0.0])
    snap = _snapshot(rng, dict(y_scale=s_y, y_offset=o_y, u_scale=s_u, u_offset=o_u))
    cfg, ctrl = _controller()
    act = Activation(cfg.activation_a, cfg.activation_b)
    ydot = np.array([0.3, -0.1, 0.2])
    u = ctrl.compute(0, ydot, snap)
    Y_next = cfg.Ts * ydot
    q_d_next, qd_d_next = _reference()(cfg.Ts)
    rho = np.asarray(cfg.rho)
    # v(k+1) = A^T y_s + B^T u_s + C^T E_s with y_s = (y - o_y) / s_y, u_s = (u - o_u) / s_u
    v_next = (snap['A'].T @ ((ydot - o_y) / s_y) + snap['B'].T @ ((u - o_u) / s_u)
              + snap['C'].T @ (snap['E_o'].ravel() / s_y))
    np.testing.assert_allclose(
        v_next + rho * (act.ginv(Y_next / s_y) - act.ginv(q_d_next / s_y)),
        act.ginv((qd_d_next - o_y) / s_y), atol=1e-8)


def test_unit_scales_give_the_unscaled_torque():
    rng = np.random.default_rng(6)
    snap = _snapshot(rng)
    unit = dict(snap, y_scale=np.ones((3, 1)), y_offset=np.zeros((3, 1)),
                u_scale=np.ones((3, 1)), u_offset=np.zeros((3, 1)))
    _, a = _controller()
    _, b = _controller()
    ydot = np.array([0.3, -0.1, 0.2])
    np.testing.assert_array_equal(a.compute(0, ydot, snap), b.compute(0, ydot, unit))
