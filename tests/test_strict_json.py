"""Strict JSON: non-finite numbers become null, and the text parses strictly."""

import json
import math

import numpy as np

from sernn_ident.strict_json import dumps


def _reject_constant(name):
    raise ValueError(f'non-standard JSON constant {name}')


def test_non_finite_values_become_null_and_the_text_is_strict_json():
    obj = {'a': float('nan'), 'b': [np.inf, -np.inf, 1.5], 'c': np.array([[1.0, np.nan]]),
           'd': np.float32(2.5), 'e': np.int64(3), 'f': np.bool_(True), 'g': (1, 2)}
    text = dumps(obj)
    back = json.loads(text, parse_constant=_reject_constant)
    assert back == {'a': None, 'b': [None, None, 1.5], 'c': [[1.0, None]], 'd': 2.5, 'e': 3,
                    'f': True, 'g': [1, 2]}
    assert not math.isnan(back['d'])
