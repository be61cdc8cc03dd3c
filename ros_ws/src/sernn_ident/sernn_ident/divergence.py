"""When an identifier update has diverged (SPEC: detect, recover, never publish)."""

import numpy as np


def diverged(net, weight_limit, trace_limit):
    """True if any weight or covariance trace of ``net`` is non-finite or beyond its limit.

    Parameters
    ----------
    net : a network of :mod:`sernn_ident.network`
    weight_limit : float
        Largest allowed ``|w|``.
    trace_limit : float
        Largest allowed ``trace(P_j)``.
    """
    values = np.concatenate([w.ravel() for w in net.weights.values()])
    traces = np.concatenate([np.ravel(t) for t in net.covariance_trace.values()])
    return bool(not np.all(np.isfinite(values)) or not np.all(np.isfinite(traces))
                or np.max(np.abs(values)) > weight_limit or np.max(traces) > trace_limit)
