"""Plant 5: the swing leg of thesis 6.6, reconstructed (figures 64-65 are missing).

A planar two-segment compound pendulum hanging from a hip fixed in an
inertial frame: thigh, and shank with the foot fused at a right angle. Linear
damping and nonlinear (exponential) elastic moments at extreme angles act at
both joints. Inputs: hip motor torque and quadriceps stimulation (0..1) that
produces a knee extension torque through first-order activation dynamics and a
torque-angle factor. Outputs: hip and knee angle [rad].

Coordinates (SI units): ``q1`` thigh angle from the downward vertical,
positive = hip flexion (thigh forward); ``q2`` knee angle relative to the
thigh, 0 = straight, negative = flexion (shank behind the thigh's line).
Gravity ``9.81 m/s^2``.

Every constant and its source
-----------------------------

===================  ==========================  ===========================================
quantity             value                       source
===================  ==========================  ===========================================
body mass M          65 kg                       thesis 6.6.1
body height H        1.70 m                      thesis 6.6.1
thigh mass           0.100 M                     Winter, Biomechanics and Motor Control of
                                                 Human Movement, table 4.1 (Dempster data)
thigh length         0.245 H                     Winter fig. 4.1 (0.530 H - 0.285 H)
thigh COM            0.433 of length from hip    Winter table 4.1
thigh r_gyr (COM)    0.323 of length             Winter table 4.1
shank mass           0.0465 M                    Winter table 4.1 ("leg")
shank length         0.246 H                     Winter fig. 4.1 (0.285 H - 0.039 H)
shank COM            0.433 of length from knee   Winter table 4.1
shank r_gyr (COM)    0.302 of length             Winter table 4.1
foot mass            0.0145 M                    Winter table 4.1
foot length          0.152 H                     Winter fig. 4.1
ankle height         0.039 H                     Winter fig. 4.1
foot r_gyr (COM)     0.475 of foot length        Winter table 4.1
foot COM position    along shank axis: shank     assumption (foot fused at right angle:
                     length + ankle height / 2;  COM half-way down the ankle height, a
                     forward: 0.25 foot length   quarter foot length ahead of the ankle)
hip damping          1.0 N m s/rad               assumption (order of magnitude of passive
                                                 joint damping; not from a table)
knee damping         0.3 N m s/rad               assumption (same)
elastic moments      M_el(q) = k exp(-s (q -     assumption (the double-exponential form of
                     q_lo)) - k exp(-s (q_hi -   passive moments is usual in the literature;
                     q)), k = 3 N m, s = 10 /rad these constants are chosen, not fitted)
hip range            q_lo = -0.35, q_hi = 2.0    assumption (about -20 to 115 degrees)
knee range           q_lo = -2.2, q_hi = 0.0     assumption (about 125 degrees flexion to 0)
quadriceps max       40 N m                      assumption (order of electrically
  torque                                         stimulated quadriceps; not from a table)
activation dynamics  first order, tau = 0.1 s    assumption
torque-angle factor  exp(-((q2 + 1.0) / 0.9)^2)  assumption (peak near 57 deg flexion)
integration          RK4, 4 substeps per sample  numerical choice
sampling period Ts   0.01 s                      assumption (as plants 1-2 and the PUMA)
===================  ==========================  ===========================================

The benchmark excitation (:func:`swing_leg_inputs`) and the network-input
scaling (hip torque divided by 10 N m) are also choices of this project.
"""

import numpy as np

G = 9.81


class SwingLeg:
    """Swing-leg model; ``step(u)`` advances one sample ``Ts`` and returns the angles.

    Parameters
    ----------
    body_mass : float
        kg.
    body_height : float
        m.
    ts : float
        Sampling period, s.
    """

    def __init__(self, body_mass=65.0, body_height=1.70, ts=0.01):
        M, H = body_mass, body_height
        self.ts = ts
        # thigh (Winter table 4.1)
        self.m1 = 0.100 * M
        self.l1 = 0.245 * H
        self.c1 = 0.433 * self.l1
        self.I1 = self.m1 * (0.323 * self.l1) ** 2
        # shank + fused foot
        ms, ls = 0.0465 * M, 0.246 * H
        mf, lf, ha = 0.0145 * M, 0.152 * H, 0.039 * H
        cs = 0.433 * ls
        Is = ms * (0.302 * ls) ** 2
        If = mf * (0.475 * lf) ** 2
        foot_axial, foot_fwd = ls + 0.5 * ha, 0.25 * lf
        self.m2 = ms + mf
        ax = (ms * cs + mf * foot_axial) / self.m2          # COM along the shank axis
        fw = (mf * foot_fwd) / self.m2                      # COM forward of the axis
        self.r2 = np.hypot(ax, fw)
        self.beta = np.arctan2(fw, ax)                      # COM direction offset
        # inertia of shank+foot about their common COM (parallel axis)
        self.I2 = Is + ms * ((cs - ax) ** 2 + fw ** 2) \
            + If + mf * ((foot_axial - ax) ** 2 + (foot_fwd - fw) ** 2)
        self.b_hip, self.b_knee = 1.0, 0.3
        self.k_el, self.s_el = 3.0, 10.0
        self.hip_range, self.knee_range = (-0.35, 2.0), (-2.2, 0.0)
        self.T_quad, self.tau_act = 40.0, 0.1
        self.substeps = 4
        self.reset()

    def reset(self):
        """Rest state: the hanging static equilibrium (gravity = passive elastic moments)."""
        q = np.zeros(2)
        for _ in range(50):
            # Newton on the static joint-moment balance, numeric Jacobian
            f = self._static_moment(q)
            J = np.empty((2, 2))
            for i in range(2):
                dq = np.zeros(2)
                dq[i] = 1e-7
                J[:, i] = (self._static_moment(q + dq) - f) / 1e-7
            step = np.linalg.solve(J, f)
            q = q - step
            if np.max(np.abs(step)) < 1e-13:
                break
        self.x = np.array([q[0], q[1], 0.0, 0.0, 0.0])
        return self.angles()

    def _static_moment(self, q):
        """Joint accelerations at rest (zero velocity, input, activation), shape (2,)."""
        return self.derivatives(np.array([q[0], q[1], 0.0, 0.0, 0.0]), np.zeros(2))[2:4]

    def angles(self):
        """Hip and knee angle [rad], shape (2,)."""
        return self.x[:2].copy()

    def _elastic(self, q, lo, hi):
        # M_el = k exp(-s (q - lo)) - k exp(-s (hi - q))
        return self.k_el * (np.exp(-self.s_el * (q - lo)) - np.exp(-self.s_el * (hi - q)))

    def derivatives(self, x, u):
        """State derivative; ``x = [q1, q2, dq1, dq2, act]``, ``u = [hip N m, stim 0..1]``."""
        q1, q2, w1, w2, act = x
        m1, m2, l1, c1, r2, I1, I2, b = (self.m1, self.m2, self.l1, self.c1, self.r2,
                                         self.I1, self.I2, self.beta)
        cq, sq = np.cos(q2 + b), np.sin(q2 + b)
        # mass matrix of the double pendulum with link-2 COM at angle beta
        M11 = I1 + m1 * c1 ** 2 + I2 + m2 * (l1 ** 2 + r2 ** 2 + 2 * l1 * r2 * cq)
        M12 = I2 + m2 * (r2 ** 2 + l1 * r2 * cq)
        M22 = I2 + m2 * r2 ** 2
        h = m2 * l1 * r2 * sq
        # Coriolis/centrifugal and gravity
        c_1 = -h * (2 * w1 * w2 + w2 ** 2)
        c_2 = h * w1 ** 2
        g_2 = m2 * r2 * G * np.sin(q1 + q2 + b)
        g_1 = (m1 * c1 + m2 * l1) * G * np.sin(q1) + g_2
        # quadriceps: activation dynamics and knee extension torque (toward q2 = 0)
        stim = float(np.clip(u[1], 0.0, 1.0))
        dact = (stim - act) / self.tau_act
        t_quad = self.T_quad * act * np.exp(-((q2 + 1.0) / 0.9) ** 2)
        tau1 = u[0] - self.b_hip * w1 + self._elastic(q1, *self.hip_range)
        tau2 = t_quad - self.b_knee * w2 + self._elastic(q2, *self.knee_range)
        rhs = np.array([tau1 - c_1 - g_1, tau2 - c_2 - g_2])
        det = M11 * M22 - M12 * M12
        dw1 = (M22 * rhs[0] - M12 * rhs[1]) / det
        dw2 = (-M12 * rhs[0] + M11 * rhs[1]) / det
        return np.array([w1, w2, dw1, dw2, dact])

    def energy(self, x=None):
        """Kinetic plus gravitational potential energy [J] of state ``x`` (default: current)."""
        x = self.x if x is None else x
        q1, q2, w1, w2 = x[:4]
        m1, m2, l1, c1, r2, I1, I2, b = (self.m1, self.m2, self.l1, self.c1, self.r2,
                                         self.I1, self.I2, self.beta)
        cq = np.cos(q2 + b)
        M11 = I1 + m1 * c1 ** 2 + I2 + m2 * (l1 ** 2 + r2 ** 2 + 2 * l1 * r2 * cq)
        M12 = I2 + m2 * (r2 ** 2 + l1 * r2 * cq)
        M22 = I2 + m2 * r2 ** 2
        # T = 1/2 qdot^T M qdot ; V = -(m1 c1 + m2 l1) g cos q1 - m2 r2 g cos(q1 + q2 + beta)
        T = 0.5 * (M11 * w1 ** 2 + 2 * M12 * w1 * w2 + M22 * w2 ** 2)
        V = -(m1 * c1 + m2 * l1) * G * np.cos(q1) - m2 * r2 * G * np.cos(q1 + q2 + b)
        return T + V

    def _rk4(self, x, u, dt):
        h = dt / self.substeps
        for _ in range(self.substeps):
            k1 = self.derivatives(x, u)
            k2 = self.derivatives(x + 0.5 * h * k1, u)
            k3 = self.derivatives(x + 0.5 * h * k2, u)
            k4 = self.derivatives(x + h * k3, u)
            x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        return x

    def step(self, u):
        """Apply ``u = [hip torque N m, stimulation]`` for one sample; return the angles."""
        self.x = self._rk4(self.x, np.asarray(u, dtype=float), self.ts)
        return self.angles()


def swing_leg_inputs(n_samples, ts=0.01):
    """Benchmark excitation of plant 5 (a choice of this project).

    Returns
    -------
    numpy.ndarray, shape (n_samples, 2)
        Hip torque [N m] (sum of sines, amplitude up to 12 N m) and quadriceps
        stimulation in [0, 1] (raised-sine bursts).
    """
    t = np.arange(n_samples) * ts
    hip = 8.0 * np.sin(2 * np.pi * 0.4 * t) + 4.0 * np.sin(2 * np.pi * 1.1 * t + 0.5)
    stim = np.clip(0.5 * (1 - np.cos(2 * np.pi * 0.25 * t)) * (0.6 + 0.4 * np.sin(
        2 * np.pi * 0.07 * t)), 0.0, 1.0)
    return np.column_stack([hip, stim])


def simulate_swing_leg(n_samples=1000, ts=0.01):
    """Inputs and outputs of plant 5.

    Returns
    -------
    u : numpy.ndarray, shape (n_samples, 2)
        Plant inputs (hip torque N m, stimulation).
    y : numpy.ndarray, shape (n_samples, 2)
        ``y[k]`` = hip and knee angle at sample k, driven by ``u[k-1]``.
    """
    leg = SwingLeg(ts=ts)
    u = swing_leg_inputs(n_samples, ts)
    y = np.zeros((n_samples, 2))
    y[0] = leg.angles()
    for k in range(1, n_samples):
        y[k] = leg.step(u[k - 1])
    return u, y
