"""S simulated PUMA 3 arms stepped at once: arrays with a leading run axis (no ROS).

:class:`BatchedArms` does for S runs what :class:`puma_sim.simulator.ArmSimulator`
does for one, with the closed-form dynamics of thesis Appendix A
(:mod:`puma_sim.closed_form`, eq. 2.43-2.44) vectorised over the runs in
place of Pinocchio's ABA:

1. saturation ``tau = clip(u, -effort_limit, effort_limit)`` (counted per run);
2. the events of sample k: payload on for ``k_pickup <= k < k_release``, the
   disturbance torque for ``start <= k Ts < end`` (per run);
3. integration over Ts with tau held of
   ``a = D^-1 (tau + tau_dist - b qd - F sign(qd) - C - G)`` (eq. 2.44 plus
   friction) by the simulator's integrator (RK4 with ``substeps``, or the
   thesis's Euler, eq. 2.45-2.46), the same arithmetic as
   :mod:`puma_sim.integrators`;
4. ``k += 1`` and ``qd_m(k) = qd(k) + N(k)`` (eq. 2.47), N from the run's own
   velocity stream of ``SeedSequence(noise_seed).spawn(2)[0]``, drawn in
   blocks (the same numbers as the single simulator's one draw per sample).

The noise and the events are therefore those of the single simulator; the
dynamics differ from Pinocchio's by rounding only (``D``, ``C``, ``G`` of the
closed form and a 3x3 solve instead of ABA: relative 1e-15 per evaluation,
tests/test_batched_loop.py).  ``kernel='numba'`` runs step 3 in compiled
loops over the runs (:mod:`puma_sim.batched_kernel`).  Only the ``puma3``
arm without the actuator model: :func:`check_supported` refuses anything
else by name.
"""

import numpy as np

from .arm_parameters import APPENDIX_A
from .integrators import _STEPS, rk4_step
from .simulator import sample_of

__all__ = ['BatchedArms', 'check_supported']

#: Simulator options the batched arms implement only with these values.
REQUIRED = {'arm_model': ('puma3',), 'actuator_model': (False,)}

_BLOCK = 256            # noise samples drawn per stream at a time


def check_supported(config):
    """Raise ValueError naming the first option of ``config`` (SimulatorConfig) not supported."""
    for key, allowed in REQUIRED.items():
        value = getattr(config, key)
        if value not in allowed:
            raise ValueError(f'batched simulator: sim.{key}={value!r} is not supported; '
                             f'supported: {", ".join(map(repr, allowed))}')
    # the batched arms integrate friction inside the acceleration only
    if config.friction_integration == 'implicit' and (
            np.any(config.viscous_friction) or np.any(config.coulomb_friction)):
        raise ValueError("batched simulator: sim.friction_integration='implicit' with "
                         "friction is not supported; supported: 'explicit' (or no friction)")


def grouped_constants(payload, params=APPENDIX_A):
    """The grouped constants of D(q) and G(q) (:func:`puma_sim.closed_form._constants`)
    for payload masses ``payload`` (S,) [kg]; dict of arrays (S,)."""
    p = params
    m3 = p.m3 + np.asarray(payload, dtype=float)
    J1xx, _, J1zz = p.pseudo_inertia(1)
    J2xx, J2yy, J2zz = p.pseudo_inertia(2)
    J3xx, J3yy, J3zz = p.pseudo_inertia(3)
    M2x, M3x = p.M2x, p.M3x
    c = {}
    # D11 = c0 + alpha c23^2 + beta s23^2 + gamma c2 c23 + delta c2^2 + eps s2^2
    c['c0'] = (J3zz + p.d3 ** 2 * m3 + 2 * p.d2 * p.d3 * m3 + p.d2 ** 2 * m3 + J2zz
               + p.d2 ** 2 * p.m2 + J1xx + J1zz)
    c['alpha'] = J3xx + 2 * M3x * p.a3 + p.a3 ** 2 * m3
    c['beta'] = np.full_like(m3, J3yy)
    c['gamma'] = 2 * p.a2 * (M3x + p.a3 * m3)
    c['delta'] = J2xx + 2 * M2x * p.a2 + p.a2 ** 2 * p.m2 + p.a2 ** 2 * m3
    c['eps'] = np.full_like(m3, J2yy)
    # D12 = P s23 + R s2, D13 = P s23
    c['P'] = (M3x + p.a3 * m3) * (p.d2 + p.d3)
    c['R'] = p.a2 * m3 * (p.d2 + p.d3) + (M2x + p.a2 * p.m2) * p.d2
    # D22 = d22 + gamma c3, D23 = d33 + gamma/2 c3, D33 = d33
    c['d33'] = J3xx + J3yy + 2 * M3x * p.a3 + p.a3 ** 2 * m3
    c['d22'] = c['d33'] + p.a2 ** 2 * m3 + J2xx + J2yy + 2 * M2x * p.a2 + p.a2 ** 2 * p.m2
    # G2 = -GR (g3 c23 + g2 c2), G3 = -GR g3 c23
    c['g3'] = p.a3 * m3 + M3x
    c['g2'] = p.a2 * (p.m2 + m3) + M2x
    return c


def forward_dynamics(q, v, tau, c, gravity=APPENDIX_A.gravity):
    """``a = D(q)^-1 (tau - C(q, v) - G(q))`` (eq. 2.44) for S arms.

    Arrays are joint-major, shape (3, S) (row j: joint j+1 of every run), so
    that each row is contiguous.  ``C`` is the Christoffel form of D,
    ``C = Ddot v - 1/2 d/dq (v^T D v)`` with ``Ddot = dD/dq2 v2 + dD/dq3 v3``
    (D does not depend on q1); the symmetric 3x3 system is solved by its
    adjugate (Cramer), elementwise over the runs.

    Returns
    -------
    numpy.ndarray, shape (3, S) [rad/s^2]
    """
    cs, sn = np.cos(q[1:]), np.sin(q[1:])
    c2, c3, s2, s3 = cs[0], cs[1], sn[0], sn[1]
    c23 = c2 * c3 - s2 * s3
    s23 = s2 * c3 + c2 * s3
    v1, v2, v3 = v
    ab, de, gam, P = c['alpha'] - c['beta'], c['delta'] - c['eps'], c['gamma'], c['P']
    # D(q), eq. 2.43 (grouped constants, as puma_sim.closed_form.inertia_partials)
    d00 = (c['c0'] + c['alpha'] * c23 * c23 + c['beta'] * s23 * s23 + gam * c2 * c23
           + c['delta'] * c2 * c2 + c['eps'] * s2 * s2)
    d02 = P * s23
    d01 = d02 + c['R'] * s2
    d11 = c['d22'] + gam * c3
    d12 = c['d33'] + 0.5 * gam * c3
    d22 = c['d33']
    # partials: dD/dq2 = [[a, b, p], [b, 0, 0], [p, 0, 0]],
    #           dD/dq3 = [[e, p, p], [p, f, h], [p, h, 0]]
    s2p23 = 2.0 * s23 * c23                       # sin 2(q2 + q3)
    e = -ab * s2p23 - gam * c2 * s23
    a = e - de * (2.0 * s2 * c2) - gam * (s2 * c23)    # sin(2 q2 + q3) = s2 c23 + c2 s23
    p = P * c23
    b = p + c['R'] * c2
    f = -gam * s3
    h = 0.5 * f
    # C = Ddot v - 1/2 [0, v^T dD/dq2 v, v^T dD/dq3 v]
    pv = p * (v2 + v3)
    w = b * v2 + p * v3
    C1 = (a * v2 + e * v3) * v1 + w * v2 + pv * v3
    C2 = w * v1 + f * v3 * v2 + h * v3 * v3 - (0.5 * a * v1 + b * v2 + p * v3) * v1
    C3 = pv * v1 + h * v3 * v2 - (0.5 * e * v1 + p * v2 + p * v3) * v1 \
        - (0.5 * f * v2 + h * v3) * v2
    # G(q): G2 = -GR (g3 c23 + g2 c2), G3 = -GR g3 c23
    G3 = -gravity * c['g3'] * c23
    G2 = G3 - gravity * c['g2'] * c2
    r0, r1, r2 = tau[0] - C1, tau[1] - C2 - G2, tau[2] - C3 - G3
    # adjugate of the symmetric D
    m00 = d11 * d22 - d12 * d12
    m01 = d02 * d12 - d01 * d22
    m02 = d01 * d12 - d02 * d11
    m11 = d00 * d22 - d02 * d02
    m12 = d01 * d02 - d00 * d12
    m22 = d00 * d11 - d01 * d01
    inv_det = 1.0 / (d00 * m00 + d01 * m01 + d02 * m02)
    out = np.empty_like(v)
    out[0] = (m00 * r0 + m01 * r1 + m02 * r2) * inv_det
    out[1] = (m01 * r0 + m11 * r1 + m12 * r2) * inv_det
    out[2] = (m02 * r0 + m12 * r1 + m22 * r2) * inv_det
    return out


class BatchedArms:
    """S PUMA 3 arms of equal shape (same Ts, integrator, substeps, joints).

    Parameters
    ----------
    configs : sequence of SimulatorConfig
        One per run; noise seed, payload, disturbance, friction, limits,
        initial state and noise variance may differ.
    kernel : {'numpy', 'numba'}
        The integration: numpy on the run axis (default) or compiled loops
        over the runs (:mod:`puma_sim.batched_kernel`; needs numba).

    Attributes
    ----------
    q, qd, measured_velocity, applied_effort : numpy.ndarray, shape (S, 3)
        As the single simulator's properties (views, not copies; the state is
        kept joint-major, (3, S)).
    saturation_count : numpy.ndarray, shape (S,)
    """

    def __init__(self, configs, kernel='numpy'):
        if kernel not in ('numpy', 'numba'):
            raise ValueError(f"batched simulator: kernel={kernel!r} is not supported; "
                             "supported: 'numpy', 'numba'")
        if kernel == 'numba':
            from . import batched_kernel
            if not batched_kernel.available():
                raise ValueError("batched simulator: kernel='numba' needs the numba package "
                                 "(pip install -r requirements/kernel.txt); kernel='numpy' "
                                 'needs nothing more')
            self._kernel = batched_kernel
        else:
            self._kernel = None
        configs = list(configs)
        first = configs[0]
        for c in configs:
            check_supported(c)
            for key in ('sample_time', 'integrator', 'substeps'):
                if getattr(c, key) != getattr(first, key):
                    raise ValueError(f'batched simulator: sim.{key} differs between runs '
                                     f'({getattr(first, key)!r}, {getattr(c, key)!r}); '
                                     'a batch needs runs of equal shape')
        self.configs = configs
        self.S, self.n = len(configs), 3
        self.Ts = first.sample_time
        self._step = _STEPS[first.integrator]     # the single simulator's, on (n, S) arrays
        self.substeps = first.substeps

        def stack(name):
            # joint-major (3, S), like the state
            # (SimulatorConfig's per-joint arrays are validated to shape (n,))
            return np.array([getattr(c, name) for c in configs], dtype=float).T.copy()

        self.effort_limit = stack('effort_limit')
        self.viscous, self.coulomb = stack('viscous_friction'), stack('coulomb_friction')
        self.dist_torque = stack('disturbance_torque')
        self.dist_start = np.array([c.disturbance_start_time for c in configs])
        self.dist_end = np.array([c.disturbance_end_time for c in configs])
        self.payload_mass = np.array([c.payload_mass for c in configs])
        self.k_pickup = np.array([sample_of(c.payload_pickup_time, self.Ts) for c in configs])
        self.k_release = np.array([sample_of(c.payload_release_time, self.Ts)
                                   for c in configs])
        self.noise_std = np.sqrt([c.velocity_noise_variance for c in configs])
        self.position_noise_std = np.sqrt([c.position_noise_variance for c in configs])
        self._q = stack('initial_position')
        self._qd = stack('initial_velocity')
        self._applied = np.zeros((3, self.S))
        self.saturation_count = np.zeros(self.S, dtype=int)
        self.k = 0
        streams = [np.random.SeedSequence(c.noise_seed).spawn(2) for c in configs]
        self._rngs = [np.random.default_rng(v) for v, _ in streams]
        self._rngs_position = [np.random.default_rng(p) for _, p in streams]
        self._noise = self._noise_position = None
        self._payload = None
        self._constants = None
        self._update_events()
        self._draw_measurement()

    @property
    def q(self):
        """True joint positions at sample k, shape (S, 3) [rad] (a view)."""
        return self._q.T

    @property
    def qd(self):
        """True joint velocities at sample k, shape (S, 3) [rad/s] (a view)."""
        return self._qd.T

    @property
    def applied_effort(self):
        """Torque applied over the last step (after saturation), shape (S, 3) [N m]."""
        return self._applied.T

    @property
    def commanded_effort(self):
        """The saturated command of the last step, (S, 3) [N m]: without the actuator
        model equal to :attr:`applied_effort`."""
        return self._applied.T

    def _update_events(self):
        k = self.k
        loaded = (0 <= self.k_pickup) & (self.k_pickup <= k) & \
            ~((0 <= self.k_release) & (self.k_release <= k))
        payload = np.where(loaded, self.payload_mass, 0.0)
        if self._payload is None or not np.array_equal(payload, self._payload):
            self._payload = payload
            self._constants = grouped_constants(payload)
            if self._kernel is not None:
                self._table = self._kernel.constants_table(self._constants)

    def _draw_measurement(self):
        # eq. 2.47: qd_m(k) = qd(k) + N(k); N of sample k is row k of each run's stream
        # (the position stream, eq. 2.47's for the encoders, is drawn the same way)
        i = self.k % _BLOCK
        if i == 0:
            self._noise = np.stack([rng.standard_normal((_BLOCK, 3)) for rng in self._rngs])
            self._noise_position = np.stack([rng.standard_normal((_BLOCK, 3))
                                             for rng in self._rngs_position])
        #: noisy velocity measurement at sample k, shape (S, 3) [rad/s]
        self.measured_velocity = self._qd.T + self.noise_std[:, None] * self._noise[:, i]
        #: noisy position measurement at sample k (the encoders), shape (S, 3) [rad]
        self.measured_position = self._q.T + self.position_noise_std[:, None] \
            * self._noise_position[:, i]

    def disturbance(self):
        """The disturbance torque of sample k, shape (3, S) [N m]."""
        t = self.k * self.Ts
        on = (t >= self.dist_start - 1e-12) & ((self.dist_end < 0) | (t < self.dist_end - 1e-12))
        return np.where(on, self.dist_torque, 0.0)

    def step(self, tau):
        """Apply u(k) (S, 3) over one sample period and advance every run to sample k+1."""
        tau = np.asarray(tau, dtype=float).T
        applied = np.clip(tau, -self.effort_limit, self.effort_limit)
        self.saturation_count += (applied != tau).any(axis=0)
        tau_total = applied + self.disturbance()
        b, F, c = self.viscous, self.coulomb, self._constants
        dt = self.Ts / self.substeps
        if self._kernel is not None:
            self._q, self._qd = self._kernel.integrate(
                self._q, self._qd, tau_total, b, F, self._table, dt, self.substeps,
                self._step is rk4_step, APPENDIX_A.gravity)
        else:
            def accel(q, qd):
                return forward_dynamics(q, qd, tau_total - b * qd - F * np.sign(qd), c)

            q, qd = self._q, self._qd
            for _ in range(self.substeps):
                q, qd = self._step(accel, q, qd, dt)
            self._q, self._qd = q, qd
        self._applied = applied
        self.k += 1
        self._update_events()
        self._draw_measurement()
