"""The networks' online API, shared by every learner of this package.

::

    model.update(y)          # y(k): train on the regressor formed at k-1
    yhat = model.predict(u)  # u(k): form the regressor at k, return yhat(k+1), (P,)
    yhat = model.step(y, u)  # update(y); predict(u)

``layer_names = ()`` and ``clip_count`` let
:func:`sernn_ident.online.run_online` and :func:`sernn_ident.online.score`
run them unchanged; ``n_parameters`` counts the stored numbers that the
learner updates (weights, covariances, dictionary, optimiser moments).
"""

import numpy as np


class OnlineLearner:
    """Base of the learners: ``step`` and the attributes ``run_online`` reads."""

    layer_names = ()
    clip_count = 0

    def step(self, y, u):
        """``update(y)`` then ``predict(u)``; returns yhat(k+1), shape (P,)."""
        self.update(y)
        return self.predict(u)

    def _arrays(self):
        """The learner's estimated arrays (checked by :meth:`is_finite`)."""
        raise NotImplementedError

    def is_finite(self):
        """True when every estimated array is finite."""
        return all(bool(np.all(np.isfinite(a))) for a in self._arrays())


def upper_triangle(n):
    """Entries of a symmetric n x n matrix that need storing: n (n + 1) / 2."""
    return n * (n + 1) // 2
