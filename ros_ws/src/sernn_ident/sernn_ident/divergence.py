"""When an identifier update has diverged (SPEC: detect, recover, never publish)."""

import numpy as np


def diverged(net, weight_limit, trace_limit):
    """True if any weight or covariance trace of ``net`` is non-finite or beyond its limit.

    A network of :mod:`sernn_ident.network` (also behind a scaling wrapper)
    is read in place, layer by layer (its estimators' ``W`` and ``trace(P_j)``);
    any other model through its ``weights`` and ``covariance_trace``.

    Parameters
    ----------
    net : a network of :mod:`sernn_ident.network` or a learner
    weight_limit : float
        Largest allowed ``|w|``.
    trace_limit : float
        Largest allowed ``trace(P_j)``.
    """
    core = getattr(net, 'net', net)
    layer_names = getattr(core, 'layer_names', ())
    if not layer_names:
        values = np.concatenate([w.ravel() for w in net.weights.values()])
        traces = np.concatenate([np.ravel(t) for t in net.covariance_trace.values()])
        return _beyond(values, traces, weight_limit, trace_limit)
    for name in layer_names:
        est = getattr(core, '_' + name).est
        if _beyond(est.W, np.trace(est.P, axis1=1, axis2=2), weight_limit, trace_limit):
            return True
    return False


def _beyond(values, traces, weight_limit, trace_limit):
    return bool(not np.isfinite(values).all() or not np.isfinite(traces).all()
                or np.abs(values).max() > weight_limit or traces.max() > trace_limit)
