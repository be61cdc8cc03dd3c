"""Scaling hook: every learner sees the same per-channel affine map of the data.

The map is the identifier's own :class:`sernn_ident.scaling.SignalScaling`:
``z = (x - offset) / scale`` per channel of u and y on the way in; the
learner's prediction is mapped back, ``yhat = offset_y + scale_y * zhat``, so
errors and every reported figure are in the data's own units.
"""

import numpy as np


class ScaledLearner:
    """A learner (or network) behind a ``SignalScaling``, with the same online API.

    Attributes not defined here (``layer_names``, the networks' layers, ...)
    are those of the wrapped learner, so :func:`sernn_ident.online.run_online`
    records the same diagnostics.
    """

    def __init__(self, learner, scaling):
        self.learner = learner
        self.scaling = scaling

    def __getattr__(self, name):
        if name in ('learner', 'scaling'):
            raise AttributeError(name)
        return getattr(self.learner, name)

    def update(self, y):
        """Train the learner on the scaled y(k)."""
        self.learner.update(self.scaling.scale_y(y))

    def predict(self, u):
        """yhat(k+1) in the data's units from the learner's scaled prediction."""
        z = self.learner.predict(self.scaling.scale_u(u))
        return self.scaling.unscale_y(np.asarray(z, dtype=float))

    def step(self, y, u):
        """``update(y)`` then ``predict(u)``."""
        self.update(y)
        return self.predict(u)

    def is_finite(self):
        """That of the wrapped learner."""
        return self.learner.is_finite()
