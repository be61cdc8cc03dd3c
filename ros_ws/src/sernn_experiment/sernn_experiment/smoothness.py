"""Smoothness of a torque log: what an actuator has to follow (plain numpy).

Definitions, per joint j on the samples with ``t >= settle_time`` (0.5 s),
``dU(k) = U(k) - U(k-1)`` for consecutive samples both in that window:

``du_rms``
    RMS of dU [N m per sample].
``torque_rate_rms``
    RMS of dU / Ts [N m/s].
``power_above``
    share of the torque's variance above ``cutoff`` (10 Hz): the mean is
    removed, ``X = rfft(U - mean U)``, and the share is
    ``sum_{f > cutoff} |X(f)|^2 / sum_{f > 0} |X(f)|^2`` (0 for a constant
    torque).
``limit_fraction``
    share of all samples (whole run) with ``|U_j| >= limit_j``.

Summaries over the joints: ``du_rms`` and ``torque_rate_rms`` the RMS over
joints and samples, ``power_above`` the worst (largest) joint,
``limit_fraction`` the share of samples with *any* joint at its limit.
"""

import numpy as np

#: frequency [Hz] above which torque power counts as chatter
DEFAULT_CUTOFF = 10.0


def _rms(x, axis=None):
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return np.nan if axis is None else np.full(x.shape[1], np.nan)
    return np.sqrt(np.mean(x * x, axis=axis))


def power_above(x, Ts, cutoff=DEFAULT_CUTOFF):
    """Share of the variance of the columns of ``x`` (K, P) above ``cutoff`` [Hz]; (P,)."""
    x = np.asarray(x, dtype=float)
    if x.shape[0] < 2:
        return np.full(x.shape[1], np.nan)
    X = np.fft.rfft(x - x.mean(axis=0), axis=0)
    f = np.fft.rfftfreq(x.shape[0], Ts)
    power = np.abs(X) ** 2
    if x.shape[0] % 2 == 0:
        power[1:-1] *= 2.0          # one-sided: every bin but DC and Nyquist counts twice
    else:
        power[1:] *= 2.0
    total = power[f > 0].sum(axis=0)
    high = power[f > cutoff].sum(axis=0)
    with np.errstate(invalid='ignore', divide='ignore'):
        return np.where(total > 0, high / np.where(total > 0, total, 1.0), 0.0)


def smoothness_metrics(t, u, Ts, torque_limit, settle_time=0.5, cutoff=DEFAULT_CUTOFF):
    """Smoothness of the torque log ``u`` (K, P) sampled at ``t`` (K,); see module docstring.

    Returns
    -------
    dict
        ``du_rms``, ``torque_rate_rms``, ``power_above``, ``limit_fraction``
        (floats, the summaries) and the same names with ``_per_joint`` (lists
        of P floats); ``power_cutoff`` [Hz].  Non-finite torque gives ``inf``.
    """
    u = np.asarray(u, dtype=float)
    P = u.shape[1]
    limit = np.broadcast_to(np.asarray(torque_limit, dtype=float), (P,))
    if not np.all(np.isfinite(u)):
        inf = [float('inf')] * P
        return {'du_rms': float('inf'), 'torque_rate_rms': float('inf'),
                'power_above': float('inf'), 'limit_fraction': float('nan'),
                'du_rms_per_joint': inf, 'torque_rate_rms_per_joint': inf,
                'power_above_per_joint': inf, 'limit_fraction_per_joint': [float('nan')] * P,
                'power_cutoff': float(cutoff)}
    after = np.asarray(t) >= settle_time - 1e-9
    window = u[after]
    du = np.diff(window, axis=0)
    at_limit = np.abs(u) >= limit * (1.0 - 1e-9)
    power = power_above(window, Ts, cutoff)
    du_j = _rms(du, axis=0)
    return {
        'du_rms': float(_rms(du)),
        'torque_rate_rms': float(_rms(du) / Ts),
        'power_above': float(np.max(power)) if np.all(np.isfinite(power)) else float('nan'),
        'limit_fraction': float(np.mean(np.any(at_limit, axis=1))) if len(u) else float('nan'),
        'du_rms_per_joint': [float(v) for v in du_j],
        'torque_rate_rms_per_joint': [float(v / Ts) for v in du_j],
        'power_above_per_joint': [float(v) for v in power],
        'limit_fraction_per_joint': [float(v) for v in np.mean(at_limit, axis=0)],
        'power_cutoff': float(cutoff),
    }
