"""Initial weight sets I-IV of the chapter 6 benchmarks (values not printed in the thesis).

The thesis uses three fixed sets (I, II, III) and one random set (IV) but does
not print them. They are defined here, as functions of a matrix's shape, so
that they exist for any P, N, M and every weight matrix of every network:

* I   : every weight ``+0.1``;
* II  : every weight ``-0.3``;
* III : ``w[i, j] = 0.5 sin(1 + i + 2 j + 3 m)`` (``m`` = index of the matrix
        in the network's ordered list), a fixed, sign-mixed pattern;
* IV  : uniform on ``[-0.5, 0.5)`` from ``np.random.default_rng(seed)``.
"""

import numpy as np

WEIGHT_SETS = ('I', 'II', 'III', 'IV')


def weight_set(name, shapes, rng=None):
    """Initial weights of one set for the named matrices.

    Parameters
    ----------
    name : {'I', 'II', 'III', 'IV'}
    shapes : dict[str, tuple[int, int]]
        Ordered mapping matrix name -> shape (the network's ``weight_shapes``).
    rng : numpy.random.Generator or int, optional
        Random source of set IV.

    Returns
    -------
    dict[str, numpy.ndarray]
    """
    out = {}
    if name == 'IV':
        rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    for m, (key, shape) in enumerate(shapes.items()):
        if name == 'I':
            out[key] = np.full(shape, 0.1)
        elif name == 'II':
            out[key] = np.full(shape, -0.3)
        elif name == 'III':
            i, j = np.indices(shape)
            out[key] = 0.5 * np.sin(1.0 + i + 2.0 * j + 3.0 * m)
        elif name == 'IV':
            out[key] = rng.uniform(-0.5, 0.5, size=shape)
        else:
            raise ValueError(f'weight set {name!r} is not allowed; expected one of '
                             f'{", ".join(WEIGHT_SETS)}')
    return out


#: Initial weights a node, a scenario or the in-process loop can ask for.
INITIAL_WEIGHTS = ('random', 'zero') + WEIGHT_SETS


def initial_weights(kind, n, seed=0, scale=0.1, n_delayed=0):
    """Initial weights of the single-layer SERNN as the ``sernn_ident`` node builds them.

    Parameters
    ----------
    kind : {'random', 'zero', 'I', 'II', 'III', 'IV'}
        ``random``: ``scale * N(0, 1)`` for A, B, C in that order from
        ``default_rng(seed)``; ``zero``: all zero; I-IV: the sets above (IV
        from ``seed``).
    n : int
        P = M (joints).
    n_delayed : int, optional
        Rows of B for the tapped delays d(k) (:mod:`sernn_ident.scaling`),
        ``M (n_u - 1) + P (n_y - 1)``; with ``random`` and ``zero`` they start
        at 0, so the tapped network starts as the order-1 one of the same seed.

    Returns
    -------
    dict, str or numpy.random.Generator
        What :func:`sernn_ident.network.build_network` takes as ``initial_weights``.
    """
    if kind == 'random':
        rng = np.random.default_rng(seed)
        out = {name: scale * rng.standard_normal((n, n)) for name in ('A', 'B', 'C')}
    elif kind == 'zero':
        out = {name: np.zeros((n, n)) for name in ('A', 'B', 'C')}
    else:
        out = None
    if out is not None:
        if n_delayed:
            out['B'] = np.vstack([out['B'], np.zeros((int(n_delayed), n))])
        return out
    if kind == 'IV':
        return np.random.default_rng(seed)
    if kind in WEIGHT_SETS:
        return kind
    raise ValueError(f'initial weights {kind!r} is not allowed; expected one of '
                     f'{", ".join(INITIAL_WEIGHTS)}')
