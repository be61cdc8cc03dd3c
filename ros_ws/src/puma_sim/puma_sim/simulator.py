"""The simulated PUMA arm, stepped one sample at a time (no ROS imports).

Sample k covers ``[k Ts, (k+1) Ts)``.  :meth:`ArmSimulator.step` takes u(k):

1. saturation: ``tau = clip(u, -effort_limit, effort_limit)`` (counted);
   with ``actuator_model`` the joints receive ``tau`` through the actuator
   (:mod:`puma_sim.actuator`: first-order lag and rate limit, integrated
   exactly on each of the ``substeps`` intervals, whose mean torque the
   integrator holds); ``applied_effort`` is then the mean torque the joints
   received over the step, ``commanded_effort`` the saturated command;
2. the events of sample k: payload on for ``k_pickup <= k < k_release``
   (``k = round(t / Ts)``; Appendix A: ``if kt >= time_payload``), the
   disturbance torque for ``start <= k Ts < end``;
3. integration over Ts with tau held (zero-order hold) of
   ``a = D^-1 (tau + tau_dist - b qd - F sign(qd) - C - G)`` (eq. 2.44 plus
   friction), by RK4 with ``substeps`` steps (default) or the thesis's Euler
   (eq. 2.45-2.46); with ``friction_integration: implicit`` (default) the
   friction terms act after each step as an implicit velocity update
   (:mod:`puma_sim.joint_friction`), stable for any damping;
4. ``k += 1`` and the measurement noise of the new sample is drawn once:
   ``qd_m(k) = qd(k) + N(k)``, ``N ~ N(0, sigma^2 I)`` (eq. 2.47).

Determinism: the noise comes from two ``numpy.random.Generator`` streams
spawned from one ``SeedSequence(noise_seed)`` (velocity, position), each drawn
every sample whether or not its variance is zero, so equal configurations and
seeds give bit-identical sequences, and a variance change at run time does
not shift the streams.  ``noise_seed = -1`` seeds from the clock (eq. 2.49).
"""

import datetime

import numpy as np

from .actuator import Actuator, rate_limits
from .arm_model import make_arm
from .config import SimulatorConfig
from .integrators import integrate
from .joint_friction import dissipate

__all__ = ['ArmSimulator', 'SimulatorConfig', 'clock_seed']


def sample_of(time, sample_time):
    """The sample of an event at ``time`` [s]: ``round(time / Ts)``; -1 if ``time < 0`` (never)."""
    return int(round(time / sample_time)) if time >= 0 else -1


def payload_at_sample(config, k):
    """Payload mass [kg] carried at sample k: on for ``k_pickup <= k < k_release``."""
    k_pickup = sample_of(config.payload_pickup_time, config.sample_time)
    k_release = sample_of(config.payload_release_time, config.sample_time)
    loaded = (0 <= k_pickup <= k) and not (0 <= k_release <= k)
    return config.payload_mass if loaded else 0.0


def clock_seed(now=None):
    """Seed from the clock, eq. 2.49: ``hour * 10000 + minute * 100 + second``."""
    now = now or datetime.datetime.now()
    return now.hour * 10000 + now.minute * 100 + now.second


class ArmSimulator:
    """The simulated arm.

    Parameters
    ----------
    config : SimulatorConfig

    Attributes
    ----------
    k : int
        Sample index.
    Ts : float
        Sample period [s].
    arm : puma_sim.urdf_arm.ArmDescription
        Joint names, limits, friction of the arm as described (URDF or built in).
    model : puma_sim.arm_model.ArmModel
        The arm model with the payload of the current sample: ``inertia(q)``
        (n, n), ``nonlinear_effects(q, qd)`` (C + G, (n,)), ``gravity(q)``.
    seed : int
        The noise seed in use (the clock's when ``noise_seed = -1``).
    saturation_count : int
        Steps in which at least one joint torque was saturated.
    saturation_per_joint : numpy.ndarray, shape (n,)
        Saturated steps per joint.
    """

    def __init__(self, config=None):
        self.config = config if config is not None else SimulatorConfig()
        c = self.config
        self.Ts = c.sample_time
        self.arm = c.arm()
        self.model = make_arm(description=self.arm)
        self.n = self.model.nv
        self.joint_names = list(c.joint_names)
        self._q = np.array(c.initial_position, dtype=float)
        self._qd = np.array(c.initial_velocity, dtype=float)
        self._applied = np.zeros(self.n)
        self._commanded = np.zeros(self.n)
        self.actuator = (Actuator(c.actuator_bandwidth,
                                  rate_limits(c.actuator_rate_limit, c.actuator_slew_time,
                                              c.effort_limit))
                         if c.actuator_model else None)
        # without damping and friction both rules are the same integration (bit for bit)
        self._implicit_friction = c.friction_integration == 'implicit' and bool(
            np.any(c.viscous_friction) or np.any(c.coulomb_friction))
        self.k = 0
        self.saturation_count = 0
        self.saturation_per_joint = np.zeros(self.n, dtype=int)
        self.velocity_noise_variance = c.velocity_noise_variance
        self.position_noise_variance = c.position_noise_variance
        self.seed = clock_seed() if c.noise_seed == -1 else c.noise_seed
        rng_v, rng_p = np.random.SeedSequence(self.seed).spawn(2)
        self._rng_velocity = np.random.default_rng(rng_v)
        self._rng_position = np.random.default_rng(rng_p)
        self._update_events()
        self._draw_measurement()

    # --- state ----------------------------------------------------------

    @property
    def t(self):
        """Simulation time k Ts [s]."""
        return self.k * self.Ts

    @property
    def q(self):
        """True joint positions at sample k, shape (n,) [rad] (copy)."""
        return self._q.copy()

    @property
    def qd(self):
        """True joint velocities at sample k, shape (n,) [rad/s] (copy)."""
        return self._qd.copy()

    @property
    def measured_velocity(self):
        """Noisy velocity measurement at sample k, shape (n,) [rad/s] (copy)."""
        return self._qd_measured.copy()

    @property
    def measured_position(self):
        """Noisy position measurement at sample k, shape (n,) [rad]; None if disabled."""
        return self._q_measured.copy() if self.config.publish_position else None

    @property
    def applied_effort(self):
        """Torque applied over the last step (after saturation; with the actuator model
        the mean torque the joints received), shape (n,) [N m]."""
        return self._applied.copy()

    @property
    def commanded_effort(self):
        """The saturated command of the last step, shape (n,) [N m]; with the actuator
        model off equal to :attr:`applied_effort`."""
        return self._commanded.copy()

    @property
    def actuator_torque(self):
        """The actuator's torque at sample k, shape (n,) [N m]; None without the model."""
        return self.actuator.torque if self.actuator is not None else None

    @property
    def payload(self):
        """Payload mass carried during sample k [kg]."""
        return self.model.payload

    @property
    def duration_samples(self):
        """Final sample index K = round(duration / Ts); 0 = run forever."""
        return int(round(self.config.duration / self.Ts))

    @property
    def finished(self):
        """True once the final sample (``duration``) is reached."""
        return self.duration_samples > 0 and self.k >= self.duration_samples

    def energy(self):
        """Total mechanical energy at sample k, kinetic + potential [J]."""
        return self.model.energy(self._q, self._qd)

    # --- stepping -------------------------------------------------------

    def saturate(self, tau):
        """Clip ``tau`` to the effort limits; returns (clipped, per-joint mask)."""
        limit = self.config.effort_limit
        clipped = np.clip(tau, -limit, limit)
        return clipped, clipped != tau

    def disturbance(self, time):
        """External disturbance torque at ``time`` [s], shape (n,) [N m]."""
        c = self.config
        on = time >= c.disturbance_start_time - 1e-12 and (
            c.disturbance_end_time < 0 or time < c.disturbance_end_time - 1e-12)
        return c.disturbance_torque if on else np.zeros(self.n)

    def step(self, tau):
        """Apply u(k) over one sample period and advance to sample k+1.

        Parameters
        ----------
        tau : array_like, shape (n,)
            Commanded joint torques [N m], finite.

        Raises
        ------
        ValueError
            wrong shape or non-finite values (nothing is changed).
        """
        tau = np.asarray(tau, dtype=float)
        if tau.shape != (self.n,) or not np.all(np.isfinite(tau)):
            raise ValueError(f'tau must be {self.n} finite torques, got {tau!r}')
        applied, clipped = self.saturate(tau)
        if clipped.any():
            self.saturation_count += 1
            self.saturation_per_joint += clipped
        c = self.config
        tau_total = applied + self.disturbance(self.t)
        self._commanded = applied
        h = self.Ts / c.substeps
        received = np.zeros(self.n)
        for _ in range(c.substeps):
            if self.actuator is None:
                tau = tau_total
            else:
                # the joints receive the actuator's mean torque over the substep
                _, mean = self.actuator.advance(applied, h)
                received += mean / c.substeps
                tau = mean + (tau_total - applied)
            self._integrate_substep(tau, h)
        if self.actuator is not None:
            applied = received
        self._applied = applied
        self._advance()

    def _integrate_substep(self, tau, h):
        """Advance (q, qd) by ``h`` under ``tau`` with the joints' friction (config's rule)."""
        c = self.config
        b, F = c.viscous_friction, c.coulomb_friction
        if self._implicit_friction:
            def accel(q, qd):
                return self.model.forward_dynamics(q, qd, tau)

            self._q, self._qd = integrate(accel, self._q, self._qd, h, c.integrator, 1)
            self._qd = dissipate(self.model.inertia(self._q), self._qd, h, b, F)
        else:
            def accel(q, qd):
                return self.model.forward_dynamics(q, qd, tau - b * qd - F * np.sign(qd))

            self._q, self._qd = integrate(accel, self._q, self._qd, h, c.integrator, 1)

    def step_braked(self):
        """Advance one sample with the joint brakes engaged: qd = 0, q held, no torque."""
        self._qd = np.zeros(self.n)
        self._applied = np.zeros(self.n)
        self._commanded = np.zeros(self.n)
        if self.actuator is not None:
            self.actuator.reset()          # amplifiers off: no torque
        self._advance()

    def _advance(self):
        self.k += 1
        self._update_events()
        self._draw_measurement()

    def _update_events(self):
        self.model.set_payload(payload_at_sample(self.config, self.k))

    def _draw_measurement(self):
        # eq. 2.47: qd_m(k) = qd(k) + N(k); one draw per sample and stream
        noise_v = self._rng_velocity.standard_normal(self.n)
        noise_p = self._rng_position.standard_normal(self.n)
        self._qd_measured = self._qd + np.sqrt(self.velocity_noise_variance) * noise_v
        self._q_measured = self._q + np.sqrt(self.position_noise_variance) * noise_p

    def set_noise_variance(self, velocity=None, position=None):
        """Change the noise variances from the next sample on [(rad/s)^2, rad^2]."""
        for name, value in (('velocity_noise_variance', velocity),
                            ('position_noise_variance', position)):
            if value is not None:
                if not (np.isfinite(value) and value >= 0.0):
                    raise ValueError(f"parameter '{name}' = {value!r} is invalid: "
                                     'expected a finite value >= 0')
                setattr(self, name, float(value))
