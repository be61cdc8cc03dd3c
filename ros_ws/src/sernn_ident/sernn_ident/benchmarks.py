"""Data of the five identification benchmarks of chapter 6, as network input/output.

Plants 1-3: the network input at sample k is ``u(k)`` and ``y(k+1)``
depends on it. Plant 4 is static (``y(k) = f(u(k))``): the one-step-ahead
predictor is given ``u(k+1)`` at sample k (the input that drives the output it
predicts). Plant 5: inputs hip torque / 10 N m and stimulation.
"""

import numpy as np

from sernn_ident.plants import simulate
from sernn_ident.swing_leg import simulate_swing_leg

PLANTS = (1, 2, 3, 4, 5)
N_SAMPLES = 1000
HIP_TORQUE_SCALE = 10.0      # N m per network input unit (plant 5)


def benchmark_data(plant, n_samples=N_SAMPLES):
    """Network input and measured output sequences of plant 1-5.

    Returns
    -------
    u : numpy.ndarray, shape (n, M)
    y : numpy.ndarray, shape (n, P)
    """
    if plant == 5:
        u, y = simulate_swing_leg(n_samples)
        return u / np.array([HIP_TORQUE_SCALE, 1.0]), y
    u, y = simulate(plant, n_samples + (1 if plant == 4 else 0))
    if plant == 4:
        return u[1:, None], y[:-1, None]
    return u[:, None], y[:, None]
