"""The identification suite: named systems, each ``generator(seed, n) -> (u, y)``.

``SYSTEMS[name](seed, n)`` returns the network input ``u`` (n, M) and the
measured output ``y`` (n, P) in the system's own units. Plants 1-5 are the
chapter-6 benchmarks (:func:`sernn_ident.benchmarks.benchmark_data`,
deterministic: the seed is not used). The others are physically motivated
nonlinear systems with a random excitation and measurement noise drawn from
``seed``; docs/identification_suite.md describes each (equations, units,
sampling time, excitation).
"""

import numpy as np

from sernn_ident.benchmarks import benchmark_data


def _plant(number):
    def generate(seed, n):
        return benchmark_data(number, n)
    generate.__doc__ = f'Chapter-6 plant {number} (deterministic).'
    return generate


def _steps(rng, n, hold, lo, hi, m=1):
    """Random steps held ``hold`` samples, uniform in [lo, hi], shape (n, m)."""
    levels = rng.uniform(lo, hi, size=(n // hold + 1, m))
    return np.repeat(levels, hold, axis=0)[:n]


def _rk4(f, x, u, dt, substeps):
    h = dt / substeps
    for _ in range(substeps):
        k1 = f(x, u)
        k2 = f(x + 0.5 * h * k1, u)
        k3 = f(x + 0.5 * h * k2, u)
        k4 = f(x + h * k3, u)
        x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def cascaded_tanks(seed, n):
    """Two tanks in cascade with overflow of the upper one (levels in V, Ts = 4 s).

    ``dx1/dt = -k1 sqrt(x1) + k4 u``; x1 is held at the rim ``x_max`` (the
    excess overflows, a fraction ``k5`` into the lower tank);
    ``dx2/dt = k2 sqrt(x1) - k3 sqrt(x2) + k5 overflow``; y = x2 + noise.
    Pump voltage u: random steps in [2, 8] V held 10 samples.
    """
    rng = np.random.default_rng(seed)
    k1, k2, k3, k4, k5, x_max, ts = 0.05, 0.05, 0.04, 0.05, 0.3, 10.0, 4.0
    u = _steps(rng, n, 10, 2.0, 8.0)
    x1, x2 = 4.0, 4.0
    y = np.empty((n, 1))
    for k in range(n):
        y[k, 0] = x2
        over = 0.0
        for _ in range(8):
            h = ts / 8
            x1 = x1 + h * (-k1 * np.sqrt(max(x1, 0.0)) + k4 * u[k, 0])
            if x1 > x_max:
                over, x1 = (x1 - x_max) / h, x_max
            x2 = max(x2 + h * (k2 * np.sqrt(max(x1, 0.0)) - k3 * np.sqrt(max(x2, 0.0))
                               + k5 * over), 0.0)
            over = 0.0
    return u, y + 0.02 * rng.standard_normal((n, 1))


def pendulum(seed, n):
    """Damped pendulum driven by a torque; output the angle [rad] (Ts = 0.05 s).

    ``m l^2 theta'' = tau - d theta' - m g l sin(theta)`` with m = 1 kg,
    l = 0.5 m, d = 0.5 N m s; tau [N m]: random steps in [-3.5, 3.5] held 20
    samples (m g l = 4.9 N m: swings up to about 90 degrees, where sin is
    strongly nonlinear), plus noise N(0, 0.3^2); angle noise 0.005 rad.
    """
    rng = np.random.default_rng(seed)
    m, length, d, g, ts = 1.0, 0.5, 0.5, 9.81, 0.05
    tau = _steps(rng, n, 20, -3.5, 3.5) + 0.3 * rng.standard_normal((n, 1))

    def f(x, u):
        return np.array([x[1], (u - d * x[1] - m * g * length * np.sin(x[0]))
                         / (m * length ** 2)])
    x = np.zeros(2)
    y = np.empty((n, 1))
    for k in range(n):
        y[k, 0] = x[0]
        x = _rk4(f, x, tau[k, 0], ts, 4)
    return tau, y + 0.005 * rng.standard_normal((n, 1))


def wiener_hammerstein(seed, n):
    """Linear filter, static saturating nonlinearity, linear filter (a circuit, volts).

    ``v = G1(q) u`` (second-order resonance), ``w = tanh(1.5 v) + 0.2 v^3``
    (diode-like saturation with a cubic), ``y = G2(q) w`` (first-order low
    pass); u: filtered Gaussian noise, std 1 V; output noise 0.01 V.
    """
    rng = np.random.default_rng(seed)
    e = rng.standard_normal(n)
    u = np.zeros(n)
    for k in range(1, n):
        u[k] = 0.7 * u[k - 1] + np.sqrt(1 - 0.49) * e[k]
    v = np.zeros(n)
    w = np.zeros(n)
    y = np.zeros(n)
    for k in range(n):
        # G1: v(k) = 1.5 v(k-1) - 0.7 v(k-2) + 0.2 u(k-1)
        v[k] = (1.5 * v[k - 1] - 0.7 * v[k - 2] if k >= 2 else 0.0) \
            + (0.2 * u[k - 1] if k >= 1 else 0.0)
        w[k] = np.tanh(1.5 * v[k]) + 0.2 * v[k] ** 3
        # G2: y(k) = 0.8 y(k-1) + 0.2 w(k-1)
        y[k] = (0.8 * y[k - 1] + 0.2 * w[k - 1]) if k >= 1 else 0.0
    return u[:, None], (y + 0.01 * rng.standard_normal(n))[:, None]


def quadruple_tank(seed, n):
    """MIMO: Johansson's quadruple tank, two pumps -> two lower levels [cm] (Ts = 2 s).

    Tanks 1, 2 (lower) drain into the sink, 3, 4 (upper) into 1, 2;
    pump i splits its flow gamma_i to its lower tank, 1 - gamma_i to the
    opposite upper tank (Torricelli outflows a_i sqrt(2 g h_i)). Pump
    voltages: random steps in [1, 5] V held 25 samples; level noise 0.05 cm.
    """
    rng = np.random.default_rng(seed)
    A = np.array([28.0, 32.0, 28.0, 32.0])
    a = np.array([0.071, 0.057, 0.071, 0.057])
    k1, k2, g1, g2, grav, ts = 3.33, 3.35, 0.7, 0.6, 981.0, 2.0
    u = _steps(rng, n, 25, 1.0, 5.0, m=2)

    def f(h, v):
        q = a * np.sqrt(2 * grav * np.maximum(h, 0.0))
        return np.array([-q[0] + q[2] + g1 * k1 * v[0], -q[1] + q[3] + g2 * k2 * v[1],
                         -q[2] + (1 - g2) * k2 * v[1], -q[3] + (1 - g1) * k1 * v[0]]) / A
    h = np.array([12.0, 12.0, 2.0, 2.0])
    y = np.empty((n, 2))
    for k in range(n):
        y[k] = h[:2]
        h = np.maximum(_rk4(f, h, u[k], ts, 4), 0.0)
    return u, y + 0.05 * rng.standard_normal((n, 2))


SYSTEMS = {f'plant{p}': _plant(p) for p in (1, 2, 3, 4, 5)}
SYSTEMS.update(cascaded_tanks=cascaded_tanks, pendulum=pendulum,
               wiener_hammerstein=wiener_hammerstein, quadruple_tank=quadruple_tank)
