"""One guarded online step of an identifier: predict, update, divergence test, roll back.

The ``sernn_ident`` node and the in-process closed loop
(:mod:`sernn_experiment.closed_loop`) both run sample k through
:meth:`GuardedIdentifier.step`, so that their results are the same by
construction::

    yhat(k) = net.predict(u(k-1))            (k > 0; from x_o(k-1))
    net.update(y(k) [, y_des(k)])            (E_o(k), weights, covariances)
    if diverged(net): restore the state after the last good update (counted)
    else:             checkpoint this state
    snapshot(k) = A, B, C, E_o(k), forgetting and covariance traces

An update that leaves non-finite or exploding weights or covariance is thus
never published (SPEC: detect, recover, never publish).  The checkpoint is
:class:`sernn_ident.checkpoint.Checkpoint` (arrays copied into reused
buffers), not a deep copy of the network per sample.
"""

import numpy as np

from .checkpoint import Checkpoint
from .divergence import diverged


class GuardedIdentifier:
    """A network with the divergence guard of the node.

    Parameters
    ----------
    net : a network of :mod:`sernn_ident.network`
    weight_limit : float
        An update leaving any ``|w|`` above this is undone.
    covariance_trace_limit : float
        An update leaving any ``trace(P_j)`` above this is undone.

    Attributes
    ----------
    recoveries : int
        Updates undone.
    recovered : bool
        Whether the last :meth:`step` was undone.
    """

    def __init__(self, net, weight_limit, covariance_trace_limit):
        self.net = net
        self.weight_limit = weight_limit
        self.covariance_trace_limit = covariance_trace_limit
        self.recoveries = 0
        self.recovered = False
        self._checkpoint = Checkpoint()
        self._checkpoint.save(net)          # the initial state: a first update can be undone

    def step(self, y, u_previous=None, y_des=None):
        """Sample k: ``yhat(k)`` from ``u(k-1)`` (None at k = 0), then the guarded update.

        ``y_des``: the desired output of eq. 7.6 (averaged forgetting signal),
        used if given with the size of ``y``.  Returns ``yhat(k)`` or None.
        """
        net = self.net
        yhat = net.predict(u_previous) if u_previous is not None else None
        if y_des is not None and np.size(y_des) == np.size(y):
            net.update(y, y_des=y_des)
        else:
            net.update(y)
        self.recovered = diverged(net, self.weight_limit, self.covariance_trace_limit)
        if self.recovered:
            self.recoveries += 1
            self._checkpoint.restore()
        else:
            self._checkpoint.save(net)
        return yhat

    @property
    def _core(self):
        """The network itself (behind a :class:`~sernn_ident.scaling.ScaledIdentifier`)."""
        return getattr(self.net, 'net', self.net)

    def reset(self, weights=True, covariance=True):
        """Run-time reset (:meth:`sernn_ident.network._Network.reset`); the reset state
        becomes the last good one."""
        self._core.reset(weights=weights, covariance=covariance)
        self._checkpoint.save(self.net)

    @property
    def adapting(self):
        """Whether updates change the weights (the ``enable_adaptation`` service)."""
        return self._core.adapting

    @adapting.setter
    def adapting(self, enabled):
        self._core.adapting = enabled
        self._checkpoint.save(self.net)

    def snapshot(self):
        """The matrices of ``/sernn/weights``: weights, ``E_o``, the signal scales if the
        identifier scales (:meth:`sernn_ident.scaling.ScaledIdentifier.signal_scales`),
        the tapped delays' ``input_orders``, ``delayed_input`` if it has any
        (:meth:`sernn_ident.scaling.ScaledIdentifier.input_taps`),
        ``forgetting_<layer>``, ``covariance_trace_<layer>``
        (:mod:`sernn_node_common.weight_snapshot`)."""
        net = self.net
        matrices = dict(net.weights, E_o=net.prediction_error.copy())
        matrices.update(getattr(net, 'signal_scales', lambda: None)() or {})
        matrices.update(getattr(net, 'input_taps', lambda: None)() or {})
        for layer, gamma in net.forgetting.items():
            matrices[f'forgetting_{layer}'] = np.ravel(gamma)
        for layer, trace in net.covariance_trace.items():
            matrices[f'covariance_trace_{layer}'] = np.ravel(trace)
        return matrices
