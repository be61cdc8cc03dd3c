"""Tapped-delay regressor of the static-map learners (same convention as ``ArxRls``).

``phi(k) = [y(k), ..., y(k-n_y+1), u(k), ..., u(k-n_u+1)]``; before the first
sample the output taps hold y(0) and the input taps 0, as in
:class:`sernn_ident.linear_baselines.ArxRls`.
"""

import numpy as np


class TappedRegressor:
    """Delay lines of P outputs (``order_y`` taps) and M inputs (``order_u`` taps)."""

    def __init__(self, n_outputs, n_inputs, order_y=1, order_u=1):
        self.P = int(n_outputs)
        self.M = int(n_inputs)
        self.order_y = int(order_y)
        self.order_u = int(order_u)
        if self.P < 1 or self.M < 0 or self.order_y < 1 or self.order_u < 0:
            raise ValueError('need n_outputs >= 1, n_inputs >= 0, order_y >= 1, order_u >= 0; '
                             f'got {self.P}, {self.M}, {self.order_y}, {self.order_u}')
        self.size = self.P * self.order_y + self.M * self.order_u
        self._y_taps = np.zeros((self.order_y, self.P))
        self._u_taps = np.zeros((self.order_u, self.M))
        self._seen_y = 0

    def push_output(self, y):
        """Shift y(k) into the output taps (the first sample fills them)."""
        y = np.asarray(y, dtype=float).reshape(self.P)
        if self._seen_y == 0:
            self._y_taps[:] = y
        else:
            self._y_taps = np.roll(self._y_taps, 1, axis=0)
            self._y_taps[0] = y
        self._seen_y += 1

    def push_input(self, u):
        """Shift u(k) into the input taps; return phi(k), shape (size,)."""
        if self.order_u:
            u = np.asarray(u, dtype=float).reshape(self.M)
            self._u_taps = np.roll(self._u_taps, 1, axis=0)
            self._u_taps[0] = u
        return np.concatenate([self._y_taps.ravel(), self._u_taps.ravel()])
