"""Bipolar sigmoid activation of the SERNN neurons and its safe inverse.

Thesis: eq. under 5.34 (``g``), 8.1 item 11, and eq. 7.5 (``ginv`` of the
measurements used by the linear observation of 5.5.1).

.. math::

    g(v) = b \\tanh(a v / 2), \\qquad
    g'(v) = \\frac{a b}{2} (1 - (g(v)/b)^2), \\qquad
    g^{-1}(y) = \\frac{1}{a} \\ln \\frac{b + y}{b - y}

``ginv`` is only defined on ``(-b, b)``; measurements at or beyond the
saturation are clipped to ``+-(1 - eps) b`` and the clips are counted.
"""

import numpy as np


class Activation:
    """Bipolar sigmoid ``g(v) = b tanh(a v / 2)`` with a counted, clipped inverse.

    Parameters
    ----------
    a : float
        Slope, ``a > 0``.
    b : float
        Saturation limit, ``b > 0``.
    clip_eps : float
        Relative margin of the clip, ``0 < clip_eps < 1``: arguments of
        ``ginv`` are clipped to ``+-(1 - clip_eps) b``.
    """

    def __init__(self, a=1.0, b=3.0, clip_eps=1e-6):
        if not (a > 0 and b > 0 and 0 < clip_eps < 1):
            raise ValueError(f'need a > 0, b > 0, 0 < clip_eps < 1; got a={a}, b={b}, '
                             f'clip_eps={clip_eps}')
        self.a = float(a)
        self.b = float(b)
        self.clip_eps = float(clip_eps)
        self.clip_count = 0

    def g(self, v):
        """Activation, eq. under 5.34. ``v``: any shape; returns the same shape."""
        # g(v) = b tanh(a v / 2)
        return self.b * np.tanh(0.5 * self.a * np.asarray(v, dtype=float))

    def g_prime(self, v):
        """Derivative ``dg/dv`` (5.34). ``v``: any shape; returns the same shape."""
        # g'(v) = (a b / 2) (1 - (g(v)/b)^2)
        t = np.tanh(0.5 * self.a * np.asarray(v, dtype=float))
        return 0.5 * self.a * self.b * (1.0 - t * t)

    def clip(self, y, count=True):
        """Clip ``y`` inside ``+-(1 - clip_eps) b``; count the clipped entries.

        Parameters
        ----------
        y : array_like, any shape
        count : bool
            Add the number of clipped entries to :attr:`clip_count`.

        Returns
        -------
        numpy.ndarray, same shape as ``y``
        """
        y = np.asarray(y, dtype=float)
        lim = (1.0 - self.clip_eps) * self.b
        outside = ~(np.abs(y) <= lim)          # also catches NaN
        if outside.any():
            if count:
                self.clip_count += int(np.count_nonzero(outside))
            y = np.clip(np.nan_to_num(y, nan=0.0), -lim, lim)
        return y

    def ginv(self, y, count=True):
        """Inverse activation (linear observation, 5.5.1), safe for ``|y| >= b``.

        Parameters
        ----------
        y : array_like, any shape
            Values to invert; clipped first (see :meth:`clip`).
        count : bool
            Count the clips in :attr:`clip_count`.

        Returns
        -------
        numpy.ndarray, same shape as ``y``, always finite.
        """
        y = self.clip(y, count=count)
        # ginv(y) = (1/a) ln((b + y) / (b - y))
        return np.log((self.b + y) / (self.b - y)) / self.a
