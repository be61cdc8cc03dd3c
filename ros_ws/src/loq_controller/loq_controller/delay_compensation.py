"""One sample ahead: the state at k+1 a command computed at k will meet (realtime loops).

On a real robot (and in ``puma_sim`` realtime with ``command_delay: 1``) the
command computed from state k acts from sample k+1 on; over k -> k+1 the
previous command u(k-1) acts.  With ``delay_compensation: predict`` the
controller predicts that state with the identified model and computes the
command for k+1 (docs/method.md, "Realtime")::

    ydot_hat(k+1) = g(A^T ydot(k) + B^T u(k-1))      (7.3 with E_o(k+1) ~ 0: its mean)
    Y_hat(k+1)    = Y(k) + (Ts/2) (ydot(k) + ydot_hat(k+1))           (2.48)
    Y_hat(k+2)    = Y(k) + (Ts/2) ydot(k) + (3 Ts/2) ydot_hat(k+1)    (7.5 at k+1)

Without weights yet the velocity is held: ydot_hat(k+1) = ydot(k).
"""

import numpy as np
from sernn_ident.scaling import snapshot_scales

#: Values of ``delay_compensation``: ``auto`` = ``predict`` when the node runs
#: with ``loop_mode: realtime``, else ``none`` (the core alone: ``none``).
DELAY_COMPENSATIONS = ('auto', 'none', 'predict')


def predict_velocity(snapshot, ydot, u, activation):
    """ydot_hat(k+1) of the snapshot's model for ``ydot`` = ydot(k), ``u`` acting over k -> k+1.

    ``snapshot`` None: ``ydot`` (held).  Scaled snapshots (sernn_ident.scaling)
    are applied in their units: y_s = (y - o_y) / s_y, u_s = (u - o_u) / s_u.
    """
    ydot = np.asarray(ydot, dtype=float)
    if snapshot is None:
        return ydot.copy()
    A = np.asarray(snapshot['A'], dtype=float)
    B = np.asarray(snapshot['B'], dtype=float)
    u = np.asarray(u, dtype=float)
    scales = snapshot_scales(snapshot)
    y_in, u_in = ydot, u
    if scales is not None:
        y_in = (ydot - scales.y_offset) / scales.y_scale
        u_in = (u - scales.u_offset) / scales.u_scale
    # ydot_hat(k+1) = g(A^T ydot(k) + B^T u(k-1))
    y_next = activation.g(A.T @ y_in + B.T @ u_in)
    if scales is not None:
        y_next = y_next * scales.y_scale + scales.y_offset
    return y_next


def positions_ahead(Y, ydot, ydot_next, Ts):
    """``(Y_hat(k+1), Y_hat(k+2))`` from Y(k), ydot(k) and ydot_hat(k+1) (module docstring)."""
    # Y(k+1) = Y(k) + (Ts/2) (ydot(k) + ydot(k+1))                   (2.48)
    Y_next = Y + 0.5 * Ts * (ydot + ydot_next)
    # Y(k+2) = Y(k) + (Ts/2) ydot(k) + (3 Ts/2) ydot(k+1)             (7.5)
    return Y_next, Y + 0.5 * Ts * ydot + 1.5 * Ts * ydot_next
