"""Forgetting factors: EW-CFF and the measurement-based EW-VFF (thesis 5.4.6, eq. 7.6).

All functions are vectorised over the neurons of a layer: inputs of shape
``(L,)`` give outputs of shape ``(L,)``.
"""

import numpy as np


def cauchy_variable(y, y_prev, rule='figures'):
    """Cauchy-function variable ``x_j(k)`` from two measurements (figs. 35-40, pseudo-code).

    Parameters
    ----------
    y, y_prev : numpy.ndarray, shape (L,)
        ``y_j(k)`` and ``y_j(k-1)``.
    rule : {'figures', 'pseudocode', 'change'}
        ``figures``: same or opposite sign, the larger magnitude over the
        smaller, so ``|x| >= 1`` (figs. 35-39). ``pseudocode``: in the same-sign
        case the printed code compares *signed* values (``IF y(k) > y(k-1)``),
        which for two negative values gives ``|x| <= 1``. ``change``
        (*extension*): the figures' ratio minus one, 0 for a constant output.

    Returns
    -------
    numpy.ndarray, shape (L,)
    """
    y = np.asarray(y, dtype=float)
    yp = np.asarray(y_prev, dtype=float)
    prod = y * yp
    # Case (I)/(II) (figs. 35-39): ratio of the larger magnitude to the smaller
    larger_now = np.abs(y) > np.abs(yp)
    if rule == 'pseudocode':
        # printed code, Case (I): IF y(k) > y(k-1) (signed); Case (II): magnitudes
        larger_now = np.where(prod > 0, y > yp, larger_now)
    elif rule not in ('figures', 'change'):
        raise ValueError(f'vff_rule={rule!r} is not allowed; expected figures, pseudocode '
                         'or change')
    num = np.where(larger_now, y, yp)
    den = np.where(larger_now, yp, y)
    with np.errstate(divide='ignore', invalid='ignore'):
        ratio = num / np.where(prod != 0, den, 1.0)
    # Case (III) (fig. 40): (k) 1.5 y(k-1) if y(k) = 0; (l) 1.5 y(k) if y(k-1) = 0; (m) 1
    one_zero = np.where(y == 0, 1.5 * yp, 1.5 * y)
    both_zero = (y == 0) & (yp == 0)
    x = np.where(prod != 0, ratio, np.where(both_zero, 1.0, one_zero))
    if rule == 'change':
        # extension: deviation of the ratio from 1 (constant output -> gamma = 1)
        x = np.where(prod != 0, x - 1.0, x)
    return x


def averaged_variable(s, s_prev, u, u_prev, eps=1e-6):
    """Noise-robust Cauchy variable of eq. 7.6 (second, approximate line).

    .. math:: x_j(k) = \\frac{s_j(k) u_j(k-1) + \\epsilon}{s_j(k-1) u_j(k) + \\epsilon},
              \\quad s = y^{act} + y^{nn} + y^{d}

    Parameters
    ----------
    s, s_prev : numpy.ndarray, shape (L,)
        ``y_act + y_nn + y_des`` at ``k`` and ``k-1``.
    u, u_prev : numpy.ndarray, shape (L,)
        Input of neuron j's channel at ``k`` and ``k-1``.
    eps : float
        Small number against division by zero.

    Returns
    -------
    numpy.ndarray, shape (L,)
    """
    num = np.asarray(s, float) * np.asarray(u_prev, float) + eps
    den = np.asarray(s_prev, float) * np.asarray(u, float) + eps
    # guard the exact zero that eps cannot (den = 0 when s_prev u = -eps)
    den = np.where(den == 0.0, eps if eps > 0 else 1e-300, den)
    return num / den


def cauchy_forgetting(x, c=5.0, gamma_min=0.7):
    """EW-VFF of eq. 5.31: ``gamma = max(gamma_min, c / (c + x^2))``.

    Parameters
    ----------
    x : numpy.ndarray, shape (L,)
    c : float
        Cauchy constant (thesis 4-8, used 5).
    gamma_min : float
        Floor (thesis 0.7).

    Returns
    -------
    numpy.ndarray, shape (L,), in ``[gamma_min, 1]``
    """
    # |x| capped at 1e154 so that x^2 cannot overflow: beyond it gamma < 1e-300 < gamma_min
    # either way, and below it |x| |x| = x x exactly (no np.errstate needed per step)
    x = np.minimum(np.abs(np.asarray(x, dtype=float)), 1e154)
    # gamma_j(k) = c / (c + x_j(k)^2), forced to gamma_min below it
    gamma = c / (c + x * x)
    # gamma is in [0, 1] or NaN (x NaN); fmax takes gamma_min for NaN
    return np.fmax(gamma_min, gamma)
