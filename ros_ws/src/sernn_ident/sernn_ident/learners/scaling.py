"""Scaling hook: every learner sees the same per-channel affine map of the data.

``z = (x - offset) / scale`` per channel of u and y on the way in; the
learner's prediction is mapped back, ``yhat = offset_y + scale_y * zhat``, so
errors and every reported figure are in the data's own units.
"""

import numpy as np


class AffineScaling:
    """Per-channel ``z = (x - offset) / scale`` of inputs (M) and outputs (P)."""

    def __init__(self, u_offset, u_scale, y_offset, y_scale):
        self.u_offset = np.asarray(u_offset, dtype=float).reshape(-1)
        self.u_scale = np.asarray(u_scale, dtype=float).reshape(-1)
        self.y_offset = np.asarray(y_offset, dtype=float).reshape(-1)
        self.y_scale = np.asarray(y_scale, dtype=float).reshape(-1)
        for name in ('u_scale', 'y_scale'):
            s = getattr(self, name)
            if not np.all(np.isfinite(s) & (s > 0)):
                raise ValueError(f'{name} must be finite and > 0, got {s.tolist()}')

    @classmethod
    def identity(cls, n_inputs, n_outputs):
        """No scaling (the thesis's units)."""
        return cls(np.zeros(n_inputs), np.ones(n_inputs), np.zeros(n_outputs),
                   np.ones(n_outputs))

    @classmethod
    def from_warmup(cls, u, y, fraction=0.2, spread=2.0):
        """Offsets = mean, scales = ``spread`` x std over the first ``fraction`` of the record.

        Only the warm-up window is read, so the scored window (the last 30 %)
        never informs the map; a channel constant over the window gets scale 1.
        """
        u = np.asarray(u, dtype=float).reshape(len(u), -1)
        y = np.asarray(y, dtype=float).reshape(len(y), -1)
        n = max(2, int(np.ceil(fraction * len(y))))

        def stats(x):
            mu = x[:n].mean(axis=0)
            sd = spread * x[:n].std(axis=0)
            return mu, np.where(sd > 1e-12 * np.maximum(1.0, np.abs(mu)), sd, 1.0)

        mu_u, sd_u = stats(u)
        mu_y, sd_y = stats(y)
        return cls(mu_u, sd_u, mu_y, sd_y)

    def is_identity(self):
        """True when every offset is 0 and every scale 1."""
        return bool(np.all(self.u_offset == 0) and np.all(self.u_scale == 1)
                    and np.all(self.y_offset == 0) and np.all(self.y_scale == 1))


class ScaledLearner:
    """A learner (or network) behind an :class:`AffineScaling`, with the same online API.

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
        s = self.scaling
        self.learner.update((np.asarray(y, dtype=float) - s.y_offset) / s.y_scale)

    def predict(self, u):
        """yhat(k+1) in the data's units from the learner's scaled prediction."""
        s = self.scaling
        z = self.learner.predict((np.asarray(u, dtype=float) - s.u_offset) / s.u_scale)
        return s.y_offset + s.y_scale * np.asarray(z, dtype=float)

    def step(self, y, u):
        """``update(y)`` then ``predict(u)``."""
        self.update(y)
        return self.predict(u)

    def is_finite(self):
        """That of the wrapped learner."""
        return self.learner.is_finite()
