"""Metrics of one closed-loop run (plain numpy on the logged arrays).

Definitions (all errors in rad, per sample the max or RMS over the joints as
named; "after 0.5 s" means samples with t >= ``settle_time``):

``diverged``
    any non-finite value, or the true position error exceeding
    ``divergence_error`` (1 rad) on any joint at any time.
``saturated_long``
    the command was at (or beyond) a torque limit on some joint for more than
    ``saturation_time`` (0.5 s) in a row; ``saturation_fraction`` the share
    of samples with any joint at its limit; ``longest_saturation`` [s].
``rms_true_position``, ``rms_estimated_position``, ``rms_true_velocity``
    after 0.5 s, RMS over joints and samples of q - q_d, Y - q_d (the
    controller's own integrated position, eq. 2.48) and qd - qd_d [rad/s].
``dead_reckoning_floor``
    after 0.5 s, RMS of Y - q (integration drift of the measurement noise;
    the true-position error of a controller that tracks its own estimate
    perfectly).
``time_to_reach``
    first time the max-joint true position error is <= ``reach_error``
    (0.05 rad) *and stays* there for ``reach_hold`` (0.2 s); ``inf`` if never.
``torque_rms``
    RMS over joints and samples of the command [N m], whole run.
``du_rms``, ``torque_rate_rms``, ``power_above``, ``limit_fraction``
    smoothness of the command (:mod:`sernn_experiment.smoothness`: per-sample
    change RMS [N m], rate RMS [N m/s], share of power above ``power_cutoff``
    (10 Hz), share of samples at a limit); per joint as ``<name>_j1`` ...
``payload_compensation_time``
    the controller's own tracking error |Y - q_d| (max joint, 0.2 s trailing
    moving RMS, "level") is compared with ``threshold = max(1.5 x its highest
    level in the second before the pick-up, 0.005 rad)``: the time from the
    pick-up until the level, once above the threshold, is back below it and
    stays there for 0.3 s, searched over the 2 s after the pick-up; 0 if the
    pick-up never pushes it above; ``inf`` if not back within 2 s; ``nan``
    without a pick-up.  ``payload_pre_level`` (that highest level) and
    ``payload_peak_level`` (highest level in the second after) go with it.
"""

import numpy as np

from .smoothness import DEFAULT_CUTOFF, smoothness_metrics

DEFAULTS = {
    'settle_time': 0.5,
    'divergence_error': 1.0,
    'saturation_time': 0.5,
    'reach_error': 0.05,
    'reach_hold': 0.2,
    'payload_window': 0.2,
    'payload_factor': 1.5,
    'payload_search': 2.0,
    'payload_floor': 0.005,
    'payload_hold': 0.3,
    'power_cutoff': DEFAULT_CUTOFF,
}


def _rms(x):
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x))) if x.size else float('nan')


def _longest_run(mask):
    """Length of the longest run of True in a 1-D boolean array."""
    best = run = 0
    for m in mask:
        run = run + 1 if m else 0
        best = max(best, run)
    return best


def _moving_rms(x, n):
    """Trailing moving RMS over n samples of a 1-D array."""
    c = np.concatenate([[0.0], np.cumsum(np.asarray(x, dtype=float) ** 2)])
    idx = np.arange(1, len(x) + 1)
    lo = np.maximum(idx - n, 0)
    return np.sqrt((c[idx] - c[lo]) / (idx - lo))


def _stays_below(signal, threshold, start, hold):
    """First index >= start from which signal <= threshold for hold samples; None."""
    below = signal <= threshold
    run = 0
    for i in range(start, len(signal)):
        run = run + 1 if below[i] else 0
        if run >= hold:
            return i - hold + 1
    return None


def compute_metrics(log, Ts, torque_limit, pickup_time=None, **options):
    """Metrics of one run.

    Parameters
    ----------
    log : dict of numpy.ndarray
        ``t`` (K,), ``q``, ``qd``, ``Y``, ``q_d``, ``qd_d``, ``u`` (K, P).
    Ts : float
        Sampling period [s].
    torque_limit : array_like, shape (P,)
        Actuator limits [N m].
    pickup_time : float or None
        Payload pick-up time [s] (None or < 0: none).
    **options
        Override :data:`DEFAULTS`.

    Returns
    -------
    dict
        name -> float / bool (see module docstring).
    """
    opt = dict(DEFAULTS, **options)
    t, q, qd, Y = log['t'], log['q'], log['qd'], log['Y']
    q_d, qd_d, u = log['q_d'], log['qd_d'], log['u']
    limit = np.asarray(torque_limit, dtype=float)
    finite = all(np.all(np.isfinite(log[k])) for k in ('q', 'qd', 'Y', 'u'))
    e_true = q - q_d
    e_est = Y - q_d
    after = t >= opt['settle_time'] - 1e-9
    sat = np.any(np.abs(u) >= limit * (1.0 - 1e-9), axis=1)
    longest = _longest_run(sat) * Ts
    err_max = np.max(np.abs(e_true), axis=1) if finite else np.full(len(t), np.inf)
    diverged = (not finite) or bool(np.any(err_max > opt['divergence_error']))
    hold = max(1, int(round(opt['reach_hold'] / Ts)))
    i_reach = _stays_below(err_max, opt['reach_error'], 0, hold) if finite else None
    out = {
        'diverged': diverged,
        'saturated_long': bool(longest > opt['saturation_time']),
        'longest_saturation': float(longest),
        'saturation_fraction': float(np.mean(sat)),
        'rms_true_position': _rms(e_true[after]) if finite else float('inf'),
        'rms_estimated_position': _rms(e_est[after]) if finite else float('inf'),
        'rms_true_velocity': _rms((qd - qd_d)[after]) if finite else float('inf'),
        'dead_reckoning_floor': _rms((Y - q)[after]) if finite else float('inf'),
        'max_true_position_error': (float(np.max(err_max[after])) if np.any(after)
                                    else float('nan')) if finite else float('inf'),
        'time_to_reach': float(t[i_reach]) if i_reach is not None else float('inf'),
        'torque_rms': _rms(u) if finite else float('inf'),
        'payload_compensation_time': float('nan'),
    }
    for j in range(q.shape[1]):
        out[f'rms_true_position_j{j + 1}'] = _rms(e_true[after, j]) if finite else float('inf')
    smooth = smoothness_metrics(t, u, Ts, limit, opt['settle_time'], opt['power_cutoff'])
    for name in ('du_rms', 'torque_rate_rms', 'power_above', 'limit_fraction'):
        out[name] = smooth[name]
        for j, value in enumerate(smooth[f'{name}_per_joint']):
            out[f'{name}_j{j + 1}'] = value
    out['power_cutoff'] = smooth['power_cutoff']
    if pickup_time is not None and pickup_time >= 0 and finite and t[-1] > pickup_time:
        k_p = int(round(pickup_time / Ts))
        window = max(1, int(round(opt['payload_window'] / Ts)))
        level = _moving_rms(np.max(np.abs(e_est), axis=1), window)
        before = level[max(0, k_p - int(round(1.0 / Ts))):k_p]
        pre = float(np.max(before)) if before.size else 0.0
        threshold = max(opt['payload_factor'] * pre, opt['payload_floor'])
        after_1s = level[k_p:k_p + int(round(1.0 / Ts))]
        level = level[:k_p + int(round(opt['payload_search'] / Ts))]
        out['payload_pre_level'] = pre
        out['payload_peak_level'] = float(np.max(after_1s)) if after_1s.size else float('nan')
        out['payload_threshold'] = threshold
        if not np.any(level[k_p:] > threshold):
            out['payload_compensation_time'] = 0.0
        else:
            first_above = k_p + int(np.argmax(level[k_p:] > threshold))
            i = _stays_below(level, threshold, first_above,
                             max(1, int(round(opt['payload_hold'] / Ts))))
            out['payload_compensation_time'] = (float(t[i] - t[k_p]) if i is not None
                                                else float('inf'))
    return out
