"""Run an identifier online, sample by sample, and score it (chapter 6 criteria).

``run_online`` drives any network of :mod:`sernn_ident.network` through a
recorded input/output sequence with the one step API and records the
prediction, the error and the health signals that the thesis plots (forgetting
factors, covariance traces, Q sums of both layers). ``score`` turns a run into
the table entries of tables 6.1-6.10.
"""

import time

import numpy as np

# Thresholds of the chapter 6 table entries (the thesis gives only "< 0.1").
SS_FRACTION = 0.3            # steady state = last 30 % of the samples
SS_ERROR_MARGIN = 0.1        # "error margin of steady state (< 0.1)"
LOST_ERROR = 0.5             # steady-state max error above this: the model is lost
TRACE_WINDUP = 1e8           # covariance trace above this: wind-up
ALERT_BAND = (1e-3, 1e4)     # steady-state trace inside this band: "alert"
INITIAL_FRACTION = 0.1       # initial tracking = first 10 % of the samples


def run_online(net, u, y):
    """Identify online: ``yhat[k+1] = net.step(y[k], u[k])``.

    Parameters
    ----------
    net : network of :mod:`sernn_ident.network`
    u : numpy.ndarray, shape (n, M)
        Network input at each sample.
    y : numpy.ndarray, shape (n, P)
        Measured output at each sample.

    Returns
    -------
    dict
        ``yhat`` (n, P) one-step-ahead predictions (row 0 NaN), ``error`` (n, P),
        ``forgetting``, ``trace``, ``q_sum``: dict layer -> (n, L),
        ``diverged_at`` (sample index or None), ``step_time`` (n,) seconds.
    """
    u = np.asarray(u, dtype=float).reshape(len(u), -1)
    y = np.asarray(y, dtype=float).reshape(len(y), -1)
    n, P = y.shape
    yhat = np.full((n, P), np.nan)
    rec = {key: {ln: np.full((n, getattr(net, '_' + ln).L), np.nan) for ln in net.layer_names}
           for key in ('forgetting', 'trace', 'q_sum')}
    step_time = np.full(n, np.nan)
    diverged_at = None
    with np.errstate(all='ignore'):
        for k in range(n):
            t0 = time.perf_counter()
            try:
                pred = net.step(y[k], u[k])
            except (ValueError, np.linalg.LinAlgError):
                diverged_at = k
                break
            step_time[k] = time.perf_counter() - t0
            for ln in net.layer_names:
                est = getattr(net, '_' + ln).est
                rec['forgetting'][ln][k] = est.gamma
                rec['trace'][ln][k] = np.trace(est.P, axis1=1, axis2=2)
                rec['q_sum'][ln][k] = est.Q.sum(axis=1)
            if not (net.is_finite() and np.all(np.isfinite(pred))):
                diverged_at = k
                break
            if k + 1 < n:
                yhat[k + 1] = pred
    out = dict(rec)
    out.update(yhat=yhat, error=y - yhat, diverged_at=diverged_at, step_time=step_time,
               y=y, u=u, clip_count=net.clip_count)
    return out


def score(run):
    """Table entries of one run (tables 6.1-6.10), as numbers and labels.

    Returns
    -------
    dict
        ``rmse``, ``ss_error_max``, ``initial_rmse``, ``identifiable`` (no
        non-finite state, no covariance wind-up, model not lost),
        ``success`` (identifiable and ``ss_error_max < 0.1``), per layer
        ``trace_min``/``trace_max`` over the steady state and ``alert``,
        ``q_sum_final``, ``time_per_sample_s`` (median).
    """
    err = run['error']
    n = err.shape[0]
    ss0 = int(np.floor(n * (1 - SS_FRACTION)))
    n0 = max(2, int(np.ceil(n * INITIAL_FRACTION)))
    finite = run['diverged_at'] is None and np.all(np.isfinite(err[1:]))
    absn = np.abs(err)
    rmse = float(np.sqrt(np.mean(err[1:] ** 2))) if finite else float('inf')
    ss_max = float(np.max(absn[ss0:])) if finite else float('inf')
    init = float(np.sqrt(np.nanmean(err[1:n0] ** 2))) if np.any(np.isfinite(err[1:n0])) \
        else float('inf')
    layers = {}
    windup = False
    for ln, tr in run['trace'].items():
        t_ss = tr[ss0:]
        tmax = float(np.nanmax(tr)) if np.any(np.isfinite(tr)) else float('inf')
        windup |= (not np.isfinite(tmax)) or tmax > TRACE_WINDUP
        lo = float(np.nanmin(t_ss)) if np.any(np.isfinite(t_ss)) else float('nan')
        hi = float(np.nanmax(t_ss)) if np.any(np.isfinite(t_ss)) else float('nan')
        q = run['q_sum'][ln]
        q_last = q[np.isfinite(q).all(axis=1)]
        layers[ln] = dict(trace_min=lo, trace_max=hi, trace_peak=tmax,
                          alert=bool(np.isfinite(lo) and lo >= ALERT_BAND[0]
                                     and hi <= ALERT_BAND[1]),
                          q_sum_final=(q_last[-1].tolist() if len(q_last) else None),
                          forgetting_min=float(np.nanmin(run['forgetting'][ln]))
                          if np.any(np.isfinite(run['forgetting'][ln])) else float('nan'))
    identifiable = bool(finite and not windup and ss_max < LOST_ERROR)
    return dict(rmse=rmse, ss_error_max=ss_max, initial_rmse=init, identifiable=identifiable,
                success=bool(identifiable and ss_max < SS_ERROR_MARGIN),
                diverged_at=run['diverged_at'], covariance_windup=bool(windup), layers=layers,
                clip_count=int(run['clip_count']),
                time_per_sample_s=float(np.nanmedian(run['step_time'])))


def nrmse(run, fraction=SS_FRACTION):
    """One-step NRMSE over the last ``fraction`` of the samples, in the user's units.

    ``sqrt(mean_k,j e_j(k)^2) / sqrt(mean_j var_k y_j)`` over those samples
    (RMS error over the outputs' RMS deviation; 1 = predicting the window's
    mean); rows with a NaN error (none predicted) are left out; ``inf`` if
    the run diverged or nothing was predicted.
    """
    err, y = run['error'], run['y']
    n = err.shape[0]
    k0 = int(np.floor(n * (1 - fraction)))
    if run['diverged_at'] is not None:
        return float('inf')
    e, yy = err[k0:], y[k0:]
    ok = np.all(np.isfinite(e), axis=1)
    if not np.any(ok):
        return float('inf')
    spread = np.sqrt(np.mean(np.var(yy[ok], axis=0)))
    rms = np.sqrt(np.mean(e[ok] ** 2))
    return float(rms / spread) if spread > 0 else float('inf')
