"""Reference joint trajectories q_d(t), qd_d(t) from YAML dictionaries.

The thesis does not print its references (docs/arm_model.md 4); these are smooth
profiles with peak joint speeds up to about 2 rad/s, one per joint, all given
as offsets from the arm's known initial position q0.  YAML form::

    reference:
      name: sines_fast
      joints:                       # one entry per joint, in joint order
        - {profile: sinusoid, amplitude: 0.4, frequency: 0.8, onset: 0.3}
        - {profile: sum_of_sines, components: [[0.3, 0.5, 0.0], [0.1, 1.3, 1.0]]}
        - {profile: min_jerk, points: [[0.0, 0.0], [1.5, 0.8], [3.0, 0.8], [4.5, 0.0]]}
        - {profile: smoothed_steps, levels: [[1.0, 0.5], [4.0, -0.3]], transition: 0.6}
        - {profile: hold}

Profiles (angles in rad, times in s, frequencies in Hz):

* ``hold``: q_d = q0.
* ``sinusoid``: ``q0 + s(t) amplitude sin(2 pi frequency t + phase)``.
* ``raised_cosine``: ``q0 + amplitude (1 - cos(2 pi frequency t))`` (starts at rest).
* ``sum_of_sines``: ``q0 + s(t) sum_i a_i sin(2 pi f_i t + phi_i)``.
* ``min_jerk``: minimum-jerk segments between via points ``[t_i, q_i]``
  (q_i offsets; the first point's time is the start, held before and after).
* ``smoothed_steps``: level changes ``[t_i, level_i]`` each done as a
  minimum-jerk transition of ``transition`` seconds starting at t_i.

Relative to the joint limits (``relative_to: joint_limits``, one file for
several arms): every angle (``amplitude``, the components' amplitudes, the
via points' and levels' offsets) is a fraction of the joint's half range
``(upper - lower) / 2`` (pi for a joint without limits, a URDF ``continuous``
one), and the ``joints`` list is cycled over the arm's
joints (joint j takes entry ``j mod len(joints)``); :func:`resolve_limits`
turns it into radians for an arm's limits.

``s(t)`` is an optional onset envelope rising from 0 to 1 as a minimum-jerk
polynomial over ``onset`` seconds (0: no envelope, the reference starts with
its full velocity and the arm at rest must catch up).
"""

import numpy as np

PROFILES = ('hold', 'sinusoid', 'raised_cosine', 'sum_of_sines', 'min_jerk', 'smoothed_steps')


def _bad(key, value, allowed):
    return ValueError(f'reference: {key}={value!r} is not allowed; expected {allowed}')


def min_jerk_blend(tau):
    """Minimum-jerk blend 0 -> 1 and its derivative in tau (tau clipped to [0, 1]).

    Returns
    -------
    s, ds_dtau : numpy.ndarray (float for a float ``tau``: the same numbers, without
        numpy's per-call cost; tests/test_loq_references.py compares the two)
    """
    if isinstance(tau, float):
        tau = min(max(float(tau), 0.0), 1.0)
        return (tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau ** 2),
                30.0 * tau ** 2 * (1.0 - tau) ** 2)
    tau = np.clip(np.asarray(tau, dtype=float), 0.0, 1.0)
    # s = 10 tau^3 - 15 tau^4 + 6 tau^5 ;  s' = 30 tau^2 (1 - tau)^2
    s = tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau ** 2)
    ds = 30.0 * tau ** 2 * (1.0 - tau) ** 2
    return s, ds


def resolve_limits(spec, lower, upper):
    """The reference mapping ``spec`` in radians for joint limits ``lower``, ``upper``.

    A mapping without ``relative_to`` is returned as it is; with
    ``relative_to: joint_limits`` its angles are scaled by each joint's half
    range and its joints cycled to ``len(lower)`` (see the module docstring).

    Raises
    ------
    ValueError
        unknown ``relative_to``, or limits not ordered lower < upper.
    """
    if not isinstance(spec, dict) or 'relative_to' not in spec:
        return spec
    if spec['relative_to'] != 'joint_limits':
        raise _bad('relative_to', spec['relative_to'], "'joint_limits' (or no key: radians)")
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    if np.any(np.isnan(lower)) or np.any(np.isnan(upper)) or np.any(upper <= lower):
        raise _bad('relative_to', 'joint_limits',
                   f'an arm with position limits lower < upper (lower {lower.tolist()}, '
                   f'upper {upper.tolist()}): give them in its URDF')
    joints = spec.get('joints')
    if not isinstance(joints, list) or not joints:
        raise _bad('joints', joints, 'a non-empty list of joint profiles')
    resolved = []
    # a joint without position limits (URDF continuous) counts one turn, +-pi
    halves = np.where(np.isfinite(upper - lower), (upper - lower) / 2.0, np.pi)
    for j, half in enumerate(halves.tolist()):
        entry = dict(joints[j % len(joints)])
        if 'amplitude' in entry:
            entry['amplitude'] = half * float(entry['amplitude'])
        if 'components' in entry:
            entry['components'] = [[half * float(c[0]), *c[1:]] for c in entry['components']]
        for key in ('points', 'levels'):
            if key in entry:
                entry[key] = [[p[0], half * float(p[1])] for p in entry[key]]
        resolved.append(entry)
    out = {k: v for k, v in spec.items() if k != 'relative_to'}
    out['joints'] = resolved
    return out


class _Onset:
    """Envelope s(t) of duration ``onset`` (0: s = 1)."""

    def __init__(self, onset):
        if not (isinstance(onset, (int, float)) and onset >= 0):
            raise _bad('onset', onset, 'a number >= 0 [s]')
        self.onset = float(onset)

    def __call__(self, t):
        if self.onset == 0.0:
            return 1.0, 0.0
        s, ds = min_jerk_blend(t / self.onset)
        return float(s), float(ds) / self.onset


class JointProfile:
    """One joint's offset trajectory x(t), xd(t) (add q0 for the reference)."""

    def __init__(self, spec):
        if not isinstance(spec, dict):
            raise _bad('joint', spec, 'a mapping with key profile')
        self.profile = spec.get('profile', 'hold')
        if self.profile not in PROFILES:
            raise _bad('profile', self.profile, f'one of {PROFILES}')
        known = {'profile', 'amplitude', 'frequency', 'phase', 'onset', 'components',
                 'points', 'levels', 'transition'}
        unknown = set(spec) - known
        if unknown:
            raise _bad('keys', sorted(unknown), f'a subset of {sorted(known)}')
        self._onset = _Onset(spec.get('onset', 0.0))
        self.components = []
        if self.profile in ('sinusoid', 'raised_cosine'):
            amp = float(spec.get('amplitude', 0.0))
            freq = float(spec.get('frequency', 0.0))
            if freq < 0:
                raise _bad('frequency', freq, 'a number >= 0 [Hz]')
            self.components = [(amp, freq, float(spec.get('phase', 0.0)))]
        elif self.profile == 'sum_of_sines':
            comps = spec.get('components', [])
            if not comps or any(len(c) != 3 for c in comps):
                raise _bad('components', comps,
                           'a non-empty list of [amplitude, frequency, phase]')
            self.components = [tuple(float(v) for v in c) for c in comps]
        elif self.profile == 'min_jerk':
            pts = spec.get('points', [])
            if len(pts) < 2 or any(len(p) != 2 for p in pts):
                raise _bad('points', pts, 'at least two [time, offset] pairs')
            times = [float(p[0]) for p in pts]
            if any(b <= a for a, b in zip(times, times[1:])):
                raise _bad('points', pts, 'strictly increasing times')
            self.points = [(float(t), float(q)) for t, q in pts]
        elif self.profile == 'smoothed_steps':
            levels = spec.get('levels', [])
            if not levels or any(len(p) != 2 for p in levels):
                raise _bad('levels', levels, 'a non-empty list of [time, level]')
            trans = float(spec.get('transition', 0.5))
            if not trans > 0:
                raise _bad('transition', trans, 'a number > 0 [s]')
            times = [float(p[0]) for p in levels]
            if any(b < a + trans for a, b in zip(times, times[1:])):
                raise _bad('levels', levels, f'times at least transition={trans} s apart')
            self.transition = trans
            self.levels = [(float(t), float(v)) for t, v in levels]

    def _base(self, t):
        """x(t), xd(t) before the onset envelope."""
        if self.profile == 'hold':
            return 0.0, 0.0
        if self.profile == 'raised_cosine':
            amp, freq, _ = self.components[0]
            w = 2.0 * np.pi * freq
            # x = A (1 - cos(w t)) ;  xd = A w sin(w t)
            return amp * (1.0 - np.cos(w * t)), amp * w * np.sin(w * t)
        if self.profile in ('sinusoid', 'sum_of_sines'):
            x = xd = 0.0
            for amp, freq, phase in self.components:
                w = 2.0 * np.pi * freq
                # x = sum A sin(w t + phi) ;  xd = sum A w cos(w t + phi)
                x += amp * np.sin(w * t + phase)
                xd += amp * w * np.cos(w * t + phase)
            return x, xd
        if self.profile == 'min_jerk':
            pts = self.points
            if t <= pts[0][0]:
                return pts[0][1], 0.0
            for (t0, q0), (t1, q1) in zip(pts, pts[1:]):
                if t < t1:
                    s, ds = min_jerk_blend((t - t0) / (t1 - t0))
                    # x = q0 + (q1 - q0) s(tau) ;  xd = (q1 - q0) s'(tau) / T
                    return q0 + (q1 - q0) * float(s), (q1 - q0) * float(ds) / (t1 - t0)
            return pts[-1][1], 0.0
        # smoothed_steps
        x = xd = 0.0
        previous = 0.0
        for t_i, level in self.levels:
            s, ds = min_jerk_blend((t - t_i) / self.transition)
            x += (level - previous) * float(s)
            xd += (level - previous) * float(ds) / self.transition
            previous = level
        return x, xd

    def __call__(self, t):
        x, xd = self._base(t)
        if self.profile in ('sinusoid', 'sum_of_sines'):
            s, ds = self._onset(t)
            # with envelope: x_s = s x ;  xd_s = s' x + s xd
            return s * x, ds * x + s * xd
        return x, xd


class Reference:
    """Desired joint trajectory: ``q_d(t) = q0 + x(t)``, ``qd_d(t) = xd(t)``.

    Parameters
    ----------
    joints : list of JointProfile
        One per joint.
    q0 : array_like, shape (P,)
        Initial position the offsets are added to [rad].
    name : str
    """

    def __init__(self, joints, q0, name='reference'):
        self.joints = list(joints)
        self.q0 = np.array(q0, dtype=float)
        if self.q0.shape != (len(self.joints),):
            raise ValueError(
                f'reference {name!r}: q0 has shape {self.q0.shape}, '
                f'expected ({len(self.joints)},) (one per joint)')
        self.name = name
        self._cache = {}      # t -> (q_d, qd_d) of the last few calls

    @classmethod
    def from_dict(cls, spec, q0):
        """Build from the ``reference`` mapping of a scenario (see module doc)."""
        if not isinstance(spec, dict) or 'joints' not in spec:
            raise _bad('reference', spec, "a mapping with key 'joints'")
        if 'relative_to' in spec:
            raise _bad('relative_to', spec['relative_to'],
                       'a reference in radians: resolve it for the arm (resolve_limits)')
        joints = spec['joints']
        if len(joints) != len(q0):
            raise _bad('joints', f'{len(joints)} entries', f'{len(q0)} (one per joint)')
        return cls([JointProfile(j) for j in joints], q0, spec.get('name', 'reference'))

    def __call__(self, t):
        """Desired position and velocity at time t [s].

        Returns
        -------
        q_d : numpy.ndarray, shape (P,) [rad]
        qd_d : numpy.ndarray, shape (P,) [rad/s]
        """
        cached = self._cache.get(t)
        if cached is None:
            values = [j(t) for j in self.joints]
            cached = (self.q0 + np.array([v[0] for v in values]),
                      np.array([v[1] for v in values]))
            # a sample asks for t and t + Ts, the next one for t + Ts again
            if len(self._cache) >= 4:
                self._cache.clear()
            self._cache[t] = cached
        return cached[0].copy(), cached[1].copy()

    def sample(self, times):
        """q_d, qd_d at each of ``times``; arrays of shape (len(times), P)."""
        pairs = [self(t) for t in times]
        return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])

    def peak_speed(self, duration, dt=0.001):
        """Per-joint max |qd_d| over [0, duration] (sampled every dt), shape (P,)."""
        _, qd = self.sample(np.arange(0.0, duration + dt, dt))
        return np.max(np.abs(qd), axis=0)
