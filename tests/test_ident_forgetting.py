"""Every branch of the EW-VFF rule (figures and pseudo-code readings) and eq. 7.6."""

import numpy as np
import pytest

from sernn_ident.forgetting import averaged_variable, cauchy_forgetting, cauchy_variable

# (y(k), y(k-1), x figures, x pseudocode)
TABLE = [
    (2.0, 1.0, 2.0, 2.0),      # (I) both positive, growing: y/yp
    (1.0, 2.0, 2.0, 2.0),      # (I) both positive, shrinking: yp/y
    (-2.0, -1.0, 2.0, 0.5),    # (I) both negative, |y| larger: figures y/yp; code yp/y
    (-1.0, -2.0, 2.0, 0.5),    # (I) both negative, |y| smaller: figures yp/y; code y/yp
    (2.0, -1.0, -2.0, -2.0),   # (II) opposite signs, |y| larger: y/yp
    (-1.0, 2.0, -2.0, -2.0),   # (II) opposite signs, |yp| larger: yp/y
    (1.0, -1.0, -1.0, -1.0),   # (II) same magnitude
    (0.0, 2.0, 3.0, 3.0),      # (III k) y = 0: 1.5 yp
    (2.0, 0.0, 3.0, 3.0),      # (III l) yp = 0: 1.5 y
    (0.0, -2.0, -3.0, -3.0),   # (III k) negative
    (0.0, 0.0, 1.0, 1.0),      # (III m) both zero
]


@pytest.mark.parametrize('rule, col', [('figures', 2), ('pseudocode', 3)])
def test_cauchy_variable_table(rule, col):
    y = np.array([r[0] for r in TABLE])
    yp = np.array([r[1] for r in TABLE])
    np.testing.assert_allclose(cauchy_variable(y, yp, rule), [r[col] for r in TABLE])


def test_figures_reading_has_magnitude_at_least_one():
    rng = np.random.default_rng(0)
    y, yp = rng.normal(size=200), rng.normal(size=200)
    assert np.all(np.abs(cauchy_variable(y, yp, 'figures')) >= 1.0 - 1e-12)


def test_cauchy_forgetting_profile_and_floor():
    x = np.array([0.0, 0.5, 1.0, 2.0, np.inf])
    # c / (c + x^2) with c = 5, floored at 0.7
    np.testing.assert_allclose(cauchy_forgetting(x, 5.0, 0.7),
                               [1.0, 5 / 5.25, 5 / 6, 0.7, 0.7])


def test_averaged_variable_eq_7_6():
    s, sp, u, up = np.array([3.0]), np.array([1.5]), np.array([2.0]), np.array([1.0])
    # x = (s(k) u(k-1) + eps) / (s(k-1) u(k) + eps)
    np.testing.assert_allclose(averaged_variable(s, sp, u, up, eps=0.0), [1.0])
    np.testing.assert_allclose(averaged_variable(s, sp, u, up, eps=1.0), [4.0 / 4.0])
    assert np.isfinite(averaged_variable(np.array([1.0]), np.array([0.0]), np.array([0.0]),
                                         np.array([0.0]), eps=0.0)).all()


def test_change_reading_extension_gives_one_for_constant_output():
    y = np.array([2.0, 1.0, 1.0, 2.0, 0.0])
    yp = np.array([1.0, 1.0, 2.0, -1.0, 0.0])
    # figures ratio minus one: 2-1, 1-1, 2-1, -2-1; both zero stays 1
    np.testing.assert_allclose(cauchy_variable(y, yp, 'change'), [1.0, 0.0, 1.0, -3.0, 1.0])
    assert cauchy_forgetting(cauchy_variable(np.array([0.5]), np.array([0.5]), 'change'))[0] == 1.0
