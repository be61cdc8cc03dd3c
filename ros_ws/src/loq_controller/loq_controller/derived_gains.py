"""Safe-law gains, dither and start-up torque bound from the limits and the identified model.

Nothing here is tuned per robot: the numbers a user gives are dimensionless
(fractions per sample) or angles and angular rates, and the robot enters
through its torque limits and the identifier's own current model (eq. 7.2).

Identified input gain.  The identifier predicts (eq. 7.3, in its scaled
signals ``ydot_s = (ydot - o_y) / s_y``, ``u_s = (u - o_u) / s_u``)
``ydot_s(k+1) = g(A^T ydot_s(k) + B^T u_s(k) + C^T E_o(k))``, so the change of
the next velocity per unit torque is::

    G = d ydot(k+1) / d U(k) = diag(s_y g'(v)) B^T diag(1 / s_u)       (P x M)

with ``g'(v) = a (b^2 - ydot_s^2) / (2 b)`` the slope of
``g(v) = b tanh(a v / 2)`` at the current velocity.  For a rigid arm
``G ~= Ts D(q)^-1`` (D the inertia matrix), so ``m_j = Ts / |G_jj|`` is the
effective inertia of joint j seen with the other joints free
(``1 / (D^-1)_jj``).

Trusted inertia.  ``m_j`` of an untrained model is meaningless; the value
the laws use, :class:`TrustedInertia`, may drop at once but grow at most by
the factor ``inertia_growth`` per sample (an overestimated inertia gives too
high gains: the dangerous side in discrete time), and is frozen while the
identifier's running prediction error is above the start-up threshold
outside the start-up phase (a fallback keeps the last trusted model).

Safe law (start-up and fallback): a decoupled PID per joint::

    kd_j = kappa_d,j m_j / Ts,   kp_j = kappa_p,j kd_j / Ts,   ki_j = kappa_i,j kp_j / Ts

``kappa_d`` is the fraction of a velocity error the law removes in one sample
(dead-beat = 1, discrete-time stable below 2), ``kappa_p`` the fraction of a
position error turned into a velocity correction per sample, ``kappa_i`` the
fraction of the proportional torque integrated per sample (it holds gravity
whatever the joint's inertia; its torque at most ``safe_integral_fraction``
of the limit).

Dither: standard deviation ``sigma_j = dither_velocity_j m_j / Ts`` [N m],
i.e. a velocity change of ``dither_velocity_j`` [rad/s] per sample whatever
the joint's inertia, at most ``dither_torque_fraction`` of the torque limit.
"""

from collections import deque

import numpy as np


def input_gain(B, activation, ydot, scales=None):
    """``G = d ydot(k+1) / d U(k)`` of the identified model (P x M), in the user's units.

    Parameters
    ----------
    B : numpy.ndarray, shape (M, P)
        Input weights of the identifier (column j: output j).
    activation : sernn_ident.activation.Activation
        The identifier's g (uses ``a``, ``b``).
    ydot : numpy.ndarray, shape (P,)
        Current measured velocity [rad/s] (where the slope of g is taken).
    scales : sernn_ident.scaling.SignalScaling, optional
        The snapshot's signal map; None: identity.

    Returns
    -------
    numpy.ndarray, shape (P, M)
    """
    B = np.asarray(B, dtype=float)
    y = np.asarray(ydot, dtype=float).reshape(-1)
    s_y, s_u = np.ones(B.shape[1]), np.ones(B.shape[0])
    if scales is not None:
        s_y, s_u = np.asarray(scales.y_scale, float), np.asarray(scales.u_scale, float)
        y = (y - np.asarray(scales.y_offset, float)) / s_y
    a, b = float(activation.a), float(activation.b)
    # g'(v) = a (b^2 - y^2) / (2 b), kept >= 1 % of its value at 0
    slope = np.maximum(a * (b * b - y * y) / (2.0 * b), 0.01 * a * b / 2.0)
    # G = diag(s_y g'(v)) B^T diag(1 / s_u)
    return (s_y * slope)[:, None] * B.T / s_u[None, :]


def effective_inertia(G, Ts):
    """``m_j = Ts / |G_jj|`` [kg m^2] (inf where G_jj = 0 or not finite).

    Parameters
    ----------
    G : numpy.ndarray, shape (P, P)
    Ts : float

    Returns
    -------
    numpy.ndarray, shape (P,)
    """
    g = np.abs(np.diag(np.asarray(G, dtype=float)))
    with np.errstate(divide='ignore', invalid='ignore'):
        m = Ts / g
    return np.where(np.isfinite(m), m, np.inf)


class TrustedInertia:
    """The effective inertia the safe law and the dither use, guarded against an untrained model.

    ``m_f(k) = min(m(k), growth * m_f(k-1))`` while trusted (start-up, or the
    running prediction error at most the start-up threshold); unchanged
    otherwise.  ``m_f(0) = m(0)`` clipped to finite.

    Parameters
    ----------
    n : int
    growth : float
        Largest factor by which m_f may grow in one sample (> 1).
    """

    def __init__(self, n, growth):
        self.growth = float(growth)
        self.value = None
        self.n = int(n)

    def update(self, m, trusted=True):
        """Feed the model's ``m(k)`` (shape (n,)); return the trusted m_f(k)."""
        m = np.asarray(m, dtype=float).reshape(-1)
        if self.value is None:
            if not np.all(np.isfinite(m)):
                return None
            self.value = m.copy()
        elif trusted:
            # m_f(k) = min(m(k), growth m_f(k-1))
            self.value = np.minimum(np.where(np.isfinite(m), m, np.inf),
                                    self.growth * self.value)
        return self.value.copy()


def safe_gains(m, Ts, kappa_d, kappa_p, kappa_i=0.0):
    """The safe law's PID gains from the inertia.

    ``kd = kappa_d m / Ts``, ``kp = kappa_p kd / Ts``, ``ki = kappa_i kp / Ts``.

    Parameters
    ----------
    m : numpy.ndarray, shape (P,)
        Effective inertia per joint [kg m^2].
    Ts : float
    kappa_d, kappa_p, kappa_i : array_like, shape (P,) or scalar
        Dimensionless per-sample fractions.

    Returns
    -------
    kp, kd, ki : numpy.ndarray, shape (P,)
        [N m/rad], [N m s/rad], [N m/(rad s)].
    """
    kd = np.asarray(kappa_d, dtype=float) * np.asarray(m, dtype=float) / Ts
    kp = np.asarray(kappa_p, dtype=float) * kd / Ts
    ki = np.asarray(kappa_i, dtype=float) * kp / Ts
    return kp, kd, ki


def dither_sigma(m, Ts, dither_velocity, torque_limit, torque_fraction):
    """Dither standard deviation ``min(dither_velocity m / Ts, torque_fraction torque_limit)``.

    Returns
    -------
    numpy.ndarray, shape (P,)
        [N m].
    """
    sigma = np.asarray(dither_velocity, dtype=float) * np.asarray(m, dtype=float) / Ts
    return np.minimum(sigma, float(torque_fraction) * np.asarray(torque_limit, dtype=float))


class IntegratedTorqueResponse:
    """Inverse inertia from the velocity's response to the integrated torque.

    Over a short window a slowly moving rigid arm obeys (eq. 2.44 with the
    gravity and Coriolis torques nearly constant)::

        ydot(k) = c + b t_k + W T(k),   T(k) = Ts sum_{i<k} U(i),   W ~= D(q)^-1

    ``U`` is the *whole* torque applied (feedback, probe, dither): all of it is
    known to the controller, so nothing of it is noise.  Exponentially weighted
    least squares over the shared regressor ``phi(k) = [1, t_k, T(k) / s]``
    (``s`` the torque limits, for conditioning), one column of parameters per
    joint, gives ``W`` and the standard error of its diagonal.  The regressor
    ``T(k)`` integrates the probe, so its spread grows with the window, while
    the one-step correlation of :class:`StartupProbe` (``estimator:
    one_step``) compares each probe with one noisy velocity difference; the
    measurement noise of ``ydot(k)`` is independent of ``T(k)``, which uses
    only the torques of earlier samples.

    Parameters
    ----------
    n : int
    Ts : float
    torque_scale : array_like, shape (n,)
        Positive scale of each torque (the limits).
    forgetting : float
        Weight of the past per sample (0.995: about 200 samples).
    """

    def __init__(self, n, Ts, torque_scale, forgetting=0.995):
        self.n, self.Ts, self.lam = int(n), float(Ts), float(forgetting)
        self.scale = np.asarray(torque_scale, dtype=float).reshape(-1)
        self.T = np.zeros(self.n)               # T(k) / s
        self.k = 0
        self.S_pp = np.zeros((self.n + 2, self.n + 2))     # sum lam^(k-i) phi phi^T
        self.S_py = np.zeros((self.n + 2, self.n))         # sum lam^(k-i) phi ydot^T
        self.S_yy = np.zeros(self.n)                        # sum lam^(k-i) ydot^2
        self.count = 0.0
        self.W = np.zeros((self.n, self.n))
        self.W_se = np.full(self.n, np.inf)

    def update(self, ydot, u_applied):
        """Feed ydot(k) and U(k-1), the torque applied over k-1 -> k (None at k = 0)."""
        if u_applied is not None and self.k > 0:
            self.T = self.T + self.Ts * np.asarray(u_applied, dtype=float) / self.scale
        self.k += 1
        y = np.asarray(ydot, dtype=float).reshape(-1)
        if not (np.all(np.isfinite(y)) and np.all(np.isfinite(self.T))):
            return
        phi = np.concatenate(([1.0, self.k * self.Ts], self.T))
        lam = self.lam
        self.S_pp = lam * self.S_pp + np.outer(phi, phi)
        self.S_py = lam * self.S_py + np.outer(phi, y)
        self.S_yy = lam * self.S_yy + y * y
        self.count = lam * self.count + 1.0
        dof = self.count - (self.n + 2)
        if dof < 2.0:
            return
        try:
            S_inv = np.linalg.inv(self.S_pp)
        except np.linalg.LinAlgError:
            return
        theta = S_inv @ self.S_py                       # (n + 2, n)
        rss = np.maximum(self.S_yy - np.einsum('ij,ij->j', self.S_py, theta), 0.0)
        # W_ji = d ydot_j / d T_i; se of W_jj from the residual variance of joint j
        self.W = theta[2:, :].T / self.scale[None, :]
        self.W_se = np.sqrt(rss / dof * np.maximum(np.diag(S_inv)[2:], 0.0)) / self.scale

    @property
    def gain(self):
        """``G_jj = Ts W_jj`` (the one-step gain of :class:`StartupProbe`)."""
        return self.Ts * np.diag(self.W)

    @property
    def standard_error(self):
        """Standard error of ``G_jj`` (inf until there are more samples than parameters)."""
        return self.Ts * self.W_se


class StartupProbe:
    """Start-up excitation sized from the torque limits, and the input gains it measures.

    Per joint a probe ``d_j(k) = p_j(k) eps_j(k)`` (``eps`` independent random
    signs) is added to the torque.  ``p_j`` starts at ``floor *
    torque_limit_j`` and grows by ``ramp_rate`` per sample until the joint's
    response is significant, then it is the torque that changes the velocity
    by ``probe_velocity`` per sample; at most ``torque_fraction *
    torque_limit_j``.  The probe is independent of everything else, so its
    correlation with the next velocity change estimates the joint's input gain
    (gravity, feedback and coupling add variance, not bias)::

        G_j = S_yd / S_dd,   se_j = sqrt(sum lam^(k-i) (dydot_j - G_j d_j)^2 / (N - 1) / S_dd)
        S_yd = sum lam^(k-i) dydot_j(i+1) d_j(i),  S_dd = sum lam^(k-i) d_j(i)^2

    The inertia the safe law uses is ``m_j = Ts / (|G_j| + t se_j)``: with the
    upper confidence bound of the gain, a safe law ``kd = kappa_d m / Ts`` has
    a velocity-loop ratio ``kd G < kappa_d`` even while the response is still
    buried in the noise; its gain rises as the probe grows, so every joint is
    held and excited from a torque far below any limit.

    ``estimator: integrated`` takes per joint the tighter of this estimate and
    that of :class:`IntegratedTorqueResponse` (the velocity against the
    integrated applied torque): the one-step one from the third sample, the
    integrated one once it has more samples than its ``n + 2`` parameters and
    from then on about a third of the one-step standard error; it needs the
    applied torque in :meth:`update`.
    The start-up's measurement is done when every joint is :attr:`precise`:
    ``t se_j <= precision |G_j|`` (``precision`` 1: as soon as the response is
    significant, the original rule).

    Parameters
    ----------
    n : int
    Ts : float
    torque_limit : array_like, shape (n,)
    floor, ramp_rate, torque_fraction : float
    probe_velocity : array_like, shape (n,) or scalar
        [rad/s].
    t : float
        Significance of a response, and the confidence factor of m.
    forgetting : float
    seed : int
    estimator : str
        ``one_step`` or ``integrated``.
    precision : float
        Relative confidence half-width at which a joint's gain is measured.
    integrated_forgetting : float
        ``forgetting`` of :class:`IntegratedTorqueResponse`.
    delay : int
        Samples between a command and the period it acts over (0: the thesis's
        loop; 1: the realtime loop, ``delay_compensation: predict``): the probe
        d(k) is paired with the velocity change it causes, ydot(k+1+delay) -
        ydot(k+delay).
    """

    def __init__(self, n, Ts, torque_limit, floor, ramp_rate, torque_fraction, probe_velocity,
                 t=3.0, forgetting=0.98, seed=0, estimator='one_step', precision=1.0,
                 integrated_forgetting=0.995, delay=0):
        self.Ts = float(Ts)
        self.cap = float(torque_fraction) * np.asarray(torque_limit, dtype=float)
        self.amplitude = np.minimum(float(floor) * np.asarray(torque_limit, dtype=float),
                                    self.cap)
        self.ramp_rate = float(ramp_rate)
        self.probe_velocity = np.broadcast_to(np.asarray(probe_velocity, float), (n,))
        self.t = float(t)
        self.lam = float(forgetting)
        self.S_yd, self.S_dd, self.S_yy, self.count = (np.zeros(n) for _ in range(4))
        self._rng = np.random.default_rng(seed)
        self._y_prev = None
        # d(k-1-delay) .. d(k-1): the oldest is the probe acting over k-1 -> k
        self._probes = deque([np.zeros(n)] * (int(delay) + 1), maxlen=int(delay) + 1)
        self.n = int(n)
        if estimator not in ('one_step', 'integrated'):
            raise ValueError(f'estimator={estimator!r} is not allowed; expected one_step or '
                             'integrated')
        self.response = IntegratedTorqueResponse(
            n, Ts, np.asarray(torque_limit, dtype=float), integrated_forgetting) \
            if estimator == 'integrated' else None
        self.precision = float(precision)

    def _one_step(self):
        """G_j and se_j of the one-step correlation (0 and inf before any probe)."""
        with np.errstate(divide='ignore', invalid='ignore'):
            G = np.where(self.S_dd > 0, self.S_yd / self.S_dd, 0.0)
            rss = np.maximum(self.S_yy - self.S_yd * G, 0.0)
            se = np.sqrt(rss / (self.count - 1.0)) / np.sqrt(self.S_dd)
        # one degree of freedom goes to G: at least 3 samples
        return G, np.where((self.S_dd > 0) & (self.count > 2.0), se, np.inf)

    def _estimate(self):
        G, se = self._one_step()
        if self.response is not None:
            # per joint the tighter of the two: the one-step one from sample 3, the
            # integrated one once there are more samples than its n + 2 parameters
            G_i, se_i = self.response.gain, self.response.standard_error
            tighter = se_i <= se
            G, se = np.where(tighter, G_i, G), np.where(tighter, se_i, se)
        return G, se

    @property
    def gain(self):
        """G_j (0 before any probe)."""
        return self._estimate()[0]

    @property
    def standard_error(self):
        """se_j (inf before any probe)."""
        return self._estimate()[1]

    @property
    def known(self):
        """Joints whose response is significant: |G_j| > t se_j."""
        return np.abs(self.gain) > self.t * self.standard_error

    @property
    def precise(self):
        """Joints whose gain is measured: t se_j <= precision |G_j| (and significant)."""
        return self.known & (self.t * self.standard_error <= self.precision * np.abs(self.gain))

    @property
    def inertia(self):
        """m_j = Ts / (|G_j| + t se_j) [kg m^2] (0 before any probe)."""
        with np.errstate(divide='ignore', invalid='ignore'):
            m = self.Ts / (np.abs(self.gain) + self.t * self.standard_error)
        return np.where(np.isfinite(m), m, 0.0)

    def update(self, ydot, u_applied=None):
        """Feed ydot(k) (the response to the probe d(k-1-delay)); ``u_applied``: the
        whole torque applied over k-1 -> k (used by ``estimator: integrated``)."""
        y = np.asarray(ydot, dtype=float).reshape(-1)
        if self.response is not None:
            self.response.update(y, u_applied)
        if self._y_prev is not None and np.all(np.isfinite(y)):
            dy, d, lam = y - self._y_prev, self._probes[0], self.lam
            self.S_yd = lam * self.S_yd + dy * d
            self.S_dd = lam * self.S_dd + d * d
            self.S_yy = lam * self.S_yy + dy * dy
            self.count = lam * self.count + 1.0
        self._y_prev = y.copy()

    def probe(self, known=None):
        """The probe d(k) to add to U(k) [N m]; advances the amplitude.

        ``known``: the joints to treat as known (default :attr:`known`).
        """
        known = self.known if known is None else np.asarray(known, dtype=bool)
        G = self.gain
        with np.errstate(divide='ignore', invalid='ignore'):
            sized = np.where(known, self.probe_velocity / np.abs(G), self.amplitude)
        p = np.minimum(sized, self.cap)
        # p(k+1) = min(r p(k), cap) while unknown
        self.amplitude = np.where(known, p, np.minimum(self.amplitude * self.ramp_rate, self.cap))
        self._probes.append(p * self._rng.choice((-1.0, 1.0), self.n))
        return self._probes[-1].copy()

    def stop(self):
        """No probe from now on (the estimate keeps its last value)."""
        self._probes.append(np.zeros(self.n))
