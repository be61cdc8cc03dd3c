"""Dynamic order of the identifier by a documented rule (``--order auto``, extension).

Rule: for n = 1, 2, ... ``max_order`` (``n_y = n_u = n``, tapped delays of
:mod:`sernn_ident.scaling`) identify the first half of the record online and
score the one-step NRMSE over the second half of that half
(:func:`sernn_ident.online.nrmse`); the order is the smallest n whose next
order improves that NRMSE by less than ``min_gain`` (relative). Only the
first half of the data decides, so the second half stays a fair test.
"""

import numpy as np

from sernn_ident.network import build_network
from sernn_ident.online import nrmse, run_online

MAX_ORDER = 4
MIN_GAIN = 0.1


def select_order(config, u, y, initial_weights=None, max_order=MAX_ORDER, min_gain=MIN_GAIN):
    """Order n (``n_y = n_u = n``) by the rule of the module docstring.

    Parameters
    ----------
    config : IdentifierConfig
    u, y : numpy.ndarray, shapes (n, M), (n, P)
    initial_weights : callable or value
        A callable is called once per candidate (fresh generators).

    Returns
    -------
    order : int
    table : list of (n, NRMSE on the first half)
    """
    u = np.asarray(u, dtype=float).reshape(len(u), -1)
    y = np.asarray(y, dtype=float).reshape(len(y), -1)
    half = len(y) // 2
    table = []
    for n in range(1, max_order + 1):
        cfg = config.replace(order_y=n, order_u=n)
        init = initial_weights() if callable(initial_weights) else initial_weights
        net = build_network(y.shape[1], u.shape[1], cfg, init)
        table.append((n, nrmse(run_online(net, u[:half], y[:half]), fraction=0.5)))
    for (n, e), (_, e_next) in zip(table, table[1:]):
        if not (np.isfinite(e_next) and e_next < (1.0 - min_gain) * e) and np.isfinite(e):
            return n, table
    finite = [(e, n) for n, e in table if np.isfinite(e)]
    return (min(finite)[1] if finite else 1), table
