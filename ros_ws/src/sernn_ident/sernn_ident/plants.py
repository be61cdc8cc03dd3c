"""SISO benchmark plants 1-4 of thesis chapter 6 (sections 6.2-6.5), as printed.

Each plant is an input sequence ``u(k)`` and an output recursion; ``y``
starts at 0 (``y(k) = 0`` for ``k <= 0``). ``simulate(plant, n)`` returns
``u`` and ``y`` for ``k = 0 .. n-1``.
"""

import numpy as np

TWO_PI = 2.0 * np.pi


def plant1_input(k):
    """Input of plant 1 (6.2.1): Ts = 0.01 s, f1 = 90 Hz, f2 = 100 Hz."""
    ts, f1, f2 = 0.01, 90.0, 100.0
    t = k * ts
    if k <= 100:
        return 0.5 * np.cos(TWO_PI * f1 * t / 5.0) - 0.8 * np.sin(TWO_PI * f1 * t / 30.0) + 0.05
    if k <= 250:
        return 0.2 * t - 1.2
    if k <= 460:
        return -0.05 * t + 0.4
    return 0.6 * np.sin(TWO_PI * t / 120.0) + 0.3 * np.cos(TWO_PI * f2 * t / 45.0)


def plant1_output(y1, y2, u1):
    """Plant 1 (6.2.1): ``y(k)`` from ``y(k-1), y(k-2), u(k-1)``."""
    s = y1 + y2
    # y(k) = 0.25 y1^2 + 0.2 y1 + 0.2 y2 + 0.45 sin(0.5 s) cos(0.4 s) + 0.3 u1 - 0.01
    return 0.25 * y1 ** 2 + 0.2 * y1 + 0.2 * y2 + 0.45 * np.sin(0.5 * s) * np.cos(0.4 * s) \
        + 0.3 * u1 - 0.01


def plant2_input(k):
    """Input of plant 2 (6.3.1): Ts = 0.01 s, f1 = 70 Hz, f2 = 10 Hz."""
    ts, f1, f2 = 0.01, 70.0, 10.0
    t = k * ts
    if k <= 250:
        return 0.5 * np.cos(TWO_PI * f1 * t / 50.0) - 0.8 * np.sin(TWO_PI * f1 * t / 30.0) + 0.075
    if k <= 380:
        return 0.2 * t - 1.2
    if k <= 560:
        return -0.05 * t + 0.4
    return 0.3 * np.sin(TWO_PI * f1 * t / 120.0) + 0.3 * np.cos(TWO_PI * f2 * t / 45.0)


def plant2_output(y1, y2, u1):
    """Plant 2 (6.3.1): ``y(k)`` from ``y(k-1), u(k-1)`` (``y2`` unused)."""
    # y(k) = 0.25 y1^2 - 0.2 y1 + 0.45 sin(0.5 y1) cos(0.4 y1) + 0.3 u1 - 0.02
    return 0.25 * y1 ** 2 - 0.2 * y1 + 0.45 * np.sin(0.5 * y1) * np.cos(0.4 * y1) \
        + 0.3 * u1 - 0.02


def plant3_input(k):
    """Input of plant 3 (6.4.1): Ts = 1 s, f1 = f2 = 1 Hz."""
    ts, f1, f2 = 1.0, 1.0, 1.0
    t = k * ts
    if k <= 100:
        return 0.3 * np.cos(TWO_PI * f1 * t / 25.0) - 0.5 * np.sin(TWO_PI * f1 * t / 70.0)
    if k <= 200:
        return 0.005 * t - 0.3
    if k <= 300:
        return -0.005 * t + 1.72
    return 0.4 * np.sin(TWO_PI * f1 * t / 120.0) + 0.3 * np.cos(TWO_PI * f2 * t / 45.0)


def plant3_output(y1, y2, u1):
    """Plant 3 (6.4.1, the full second printed line)."""
    s = y1 + y2
    # y(k) = 0.2 y1^2 - 0.2 y1 + 0.25 y2 + 0.45 sin(0.5 s) cos(0.5 s) + 0.25 u1
    return 0.2 * y1 ** 2 - 0.2 * y1 + 0.25 * y2 + 0.45 * np.sin(0.5 * s) * np.cos(0.5 * s) \
        + 0.25 * u1


def plant4_input(k):
    """Input of plant 4 (6.5.1)."""
    # u(k) = 1.5 (0.3 cos(2 pi k / 300) - 0.05 sin(2 pi k / 120))
    return 1.5 * (0.3 * np.cos(TWO_PI * k / 300.0) - 0.05 * np.sin(TWO_PI * k / 120.0))


def plant4_output(u):
    """Plant 4 (6.5.1): static, ``y(k)`` from ``u(k)``."""
    # y(k) = 1.5 (0.2 exp(u + sin(10 u)) + 0.9 sin(u + 20 exp(0.5 u)))
    return 1.5 * (0.2 * np.exp(u + np.sin(10.0 * u)) + 0.9 * np.sin(u + 20.0 * np.exp(0.5 * u)))


SISO_PLANTS = {
    1: (plant1_input, plant1_output, 0.01),
    2: (plant2_input, plant2_output, 0.01),
    3: (plant3_input, plant3_output, 1.0),
}


def simulate(plant, n_samples=1000):
    """Input and output sequences of plant 1-4 for ``k = 0 .. n_samples-1``.

    Parameters
    ----------
    plant : int
        1, 2, 3 or 4.
    n_samples : int

    Returns
    -------
    u, y : numpy.ndarray, shape (n_samples,)
        ``u[k] = u(k)``, ``y[k] = y(k)``; ``y(0) = y(-1) = 0`` and the
        recursion gives ``y(k)`` for ``k >= 1``.
    """
    if plant == 4:
        u = np.array([plant4_input(k) for k in range(n_samples)])
        return u, plant4_output(u)
    if plant not in SISO_PLANTS:
        raise ValueError(f'plant={plant!r} is not allowed; expected 1, 2, 3 or 4')
    fin, fout, _ = SISO_PLANTS[plant]
    u = np.array([fin(k) for k in range(n_samples)])
    y = np.zeros(n_samples)
    for k in range(1, n_samples):
        y2 = y[k - 2] if k >= 2 else 0.0
        y[k] = fout(y[k - 1], y2, u[k - 1])
    return u, y
