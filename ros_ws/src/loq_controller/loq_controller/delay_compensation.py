"""One sample ahead: the state at k+1 a command computed at k will meet (realtime loops).

On a real robot (and in ``puma_sim`` realtime with ``command_delay: 1``) the
command computed from state k acts from sample k+1 on; over k -> k+1 the
previous command u(k-1) acts.  With ``delay_compensation: predict`` the
controller predicts that state with the identified model and computes the
command for k+1 (docs/method.md, "Realtime")::

    ydot_hat(k+1) = g(A^T ydot(k) + B^T u(k-1) + C^T E_o(k))       (7.3, the
                    identifier's own one-step prediction; the law at k+1 then
                    takes E_o(k+1) as its mean, 0)
    Y_hat(k+1)    = Y(k) + (Ts/2) (ydot(k) + ydot_hat(k+1))           (2.48)
    Y_hat(k+2)    = Y(k) + (Ts/2) ydot(k) + (3 Ts/2) ydot_hat(k+1)    (7.5 at k+1)

With tapped delays (identifier ``order_u``/``order_y`` above 1) the net input
gets the snapshot's ``B_d^T d(k)`` as well (:mod:`sernn_ident.scaling`), and
the law at k+1 uses the shifted taps d(k+1) (:func:`delayed_ahead`).

The model is used per joint only while its own one-step predictions have
been good (:class:`OneSampleAhead`: running RMS of ydot(k) - ydot_hat(k|k-1)
below ``startup_error_threshold``, time constant ``error_window``); before
that (random initial weights, no weights yet) the velocity is held:
ydot_hat(k+1) = ydot(k).
"""

import numpy as np
from sernn_ident.scaling import shift_delayed, snapshot_scales, snapshot_taps, split_input_weights

#: Values of ``delay_compensation``: ``auto`` = ``predict`` when the node runs
#: with ``loop_mode: realtime``, else ``none`` (the core alone: ``none``).
DELAY_COMPENSATIONS = ('auto', 'none', 'predict')

#: Values of ``delay_trust`` (when a joint's prediction is the model's, see
#: :class:`OneSampleAhead`).
DELAY_TRUSTS = ('compare', 'threshold')


def predict_velocity(snapshot, ydot, u, activation):
    """ydot_hat(k+1) of the snapshot's model for ``ydot`` = ydot(k), ``u`` acting over k -> k+1.

    ``snapshot`` None: ``ydot`` (held).  Scaled snapshots (sernn_ident.scaling)
    are applied in their units: y_s = (y - o_y) / s_y, u_s = (u - o_u) / s_u.
    """
    ydot = np.asarray(ydot, dtype=float)
    if snapshot is None:
        return ydot.copy()
    A, B, C = (np.asarray(snapshot[name], dtype=float) for name in ('A', 'B', 'C'))
    E_o = np.asarray(snapshot['E_o'], dtype=float).reshape(-1)
    u = np.asarray(u, dtype=float)
    scales = snapshot_scales(snapshot)
    y_in, u_in = ydot, u
    if scales is not None:
        y_in = (ydot - scales.y_offset) / scales.y_scale
        u_in = (u - scales.u_offset) / scales.u_scale
        E_o = E_o / scales.y_scale
    B, B_d = split_input_weights(B, u.size)
    taps = snapshot_taps(snapshot)
    # ydot_hat(k+1) = g(A^T ydot(k) + B^T u(k-1) + C^T E_o(k))   (+ B_d^T d(k))
    v = A.T @ y_in + B.T @ u_in + C.T @ E_o
    if taps is not None:
        v = v + B_d.T @ taps.delayed
    y_next = activation.g(v)
    if scales is not None:
        y_next = y_next * scales.y_scale + scales.y_offset
    return y_next


def delayed_ahead(snapshot, ydot, u):
    """d(k+1) of the snapshot's tapped delays after ``u`` over k -> k+1 and ``ydot`` = y(k).

    In network units (the snapshot's signal map); None without taps (order 1).
    """
    taps = snapshot_taps(snapshot)
    if taps is None:
        return None
    u_in, y_in = np.asarray(u, dtype=float), np.asarray(ydot, dtype=float)
    scales = snapshot_scales(snapshot)
    if scales is not None:
        u_in, y_in = scales.scale_u(u_in), scales.scale_y(y_in)
    return shift_delayed(taps.delayed, u_in, y_in, taps.orders)


def advance_snapshot(snapshot, ydot_previous, u_applied, ydot, activation):
    """Snapshot k-1 made into snapshot k's prediction error, for a law that has only k-1.

    A realtime controller answers state k at once, before the identifier's
    snapshot k (weights W(k), E_o(k)) arrives, so it nearly always holds snapshot
    k-1.  Its E_o(k-1) is one sample old; the a-priori error of sample k follows
    from the same snapshot, as the identifier computes it (7.3)::

        E_o(k) = ydot(k) - g(A^T ydot(k-1) + B^T u(k-1) + C^T E_o(k-1))

    with ``u_applied`` = u(k-1), the torque applied over k-1 -> k (the effort
    of ``/joint_states`` k).  Returns a dict of the snapshot's matrices with
    that ``E_o`` (the weights stay W(k-1)); with tapped delays also d(k).
    """
    matrices = dict(getattr(snapshot, 'matrices', snapshot))
    predicted = predict_velocity(snapshot, ydot_previous, u_applied, activation)
    E_o = np.asarray(ydot, dtype=float) - predicted
    matrices['E_o'] = E_o.reshape(np.shape(snapshot['E_o']))
    delayed = delayed_ahead(snapshot, ydot_previous, u_applied)
    if delayed is not None:
        matrices['delayed_input'] = delayed.reshape(np.shape(snapshot['delayed_input']))
    return matrices


def positions_ahead(Y, ydot, ydot_next, Ts):
    """``(Y_hat(k+1), Y_hat(k+2))`` from Y(k), ydot(k) and ydot_hat(k+1) (module docstring)."""
    # Y(k+1) = Y(k) + (Ts/2) (ydot(k) + ydot(k+1))                   (2.48)
    Y_next = Y + 0.5 * Ts * (ydot + ydot_next)
    # Y(k+2) = Y(k) + (Ts/2) ydot(k) + (3 Ts/2) ydot(k+1)             (7.5)
    return Y_next, Y + 0.5 * Ts * ydot + 1.5 * Ts * ydot_next


class OneSampleAhead:
    """ydot_hat(k+1), per joint from the model where it has predicted well, else held.

    ``trust``: ``compare`` (default) uses a joint's model prediction while its
    running mean-square one-step error is below that of holding the velocity,
    (ydot(k) - ydot(k-1))^2 with the same time constant; ``threshold`` while
    its running RMS is below ``threshold``.  (With ``threshold`` a joint whose
    error rose above it was held, uncompensated, which made it worse: the
    light joint 3 of the PUMA then oscillated until the supervisor fell back.)

    Parameters
    ----------
    activation : Activation
    Ts, window : float
        Sampling period and time constant of the running means [s].
    threshold : float
        ``trust: threshold``: running RMS of the model's one-step error below
        which it is used [rad/s].
    trust : str
        One of :data:`DELAY_TRUSTS`.
    """

    def __init__(self, activation, Ts, window, threshold, trust='compare'):
        if trust not in DELAY_TRUSTS:
            raise ValueError(f'trust={trust!r} is not allowed: one of {DELAY_TRUSTS}')
        self.activation = activation
        self.lam = min(1.0, Ts / window)
        self.threshold = threshold
        self.trust = trust
        self.mean_square = None           # running mean of (ydot - ydot_hat(k|k-1))^2
        self.hold_square = None           # running mean of (ydot(k) - ydot(k-1))^2
        self._predicted = None            # the model's ydot_hat(k+1) of the last call
        self._previous = None             # ydot(k-1)

    def predict(self, snapshot, ydot, u):
        """ydot_hat(k+1) for ydot = ydot(k), u acting over k -> k+1 (module docstring)."""
        ydot = np.asarray(ydot, dtype=float)
        if self._predicted is not None:
            # e^2 <- e^2 + lam ((ydot(k) - ydot_hat(k|k-1))^2 - e^2)
            error = (ydot - self._predicted) ** 2
            self.mean_square = error if self.mean_square is None else \
                self.mean_square + self.lam * (error - self.mean_square)
        self._predicted = None if snapshot is None else predict_velocity(
            snapshot, ydot, u, self.activation)
        if self._previous is not None:
            # h^2 <- h^2 + lam ((ydot(k) - ydot(k-1))^2 - h^2)
            held = (ydot - self._previous) ** 2
            self.hold_square = held if self.hold_square is None else \
                self.hold_square + self.lam * (held - self.hold_square)
        self._previous = ydot.copy()
        if self._predicted is None or self.mean_square is None:
            return ydot.copy()
        if self.trust == 'compare':
            trusted = self.mean_square < self.hold_square
        else:
            trusted = np.sqrt(self.mean_square) < self.threshold
        return np.where(trusted, self._predicted, ydot)
