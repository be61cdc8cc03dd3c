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
