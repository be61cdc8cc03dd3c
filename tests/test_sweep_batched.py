"""``sernn-experiment sweep --batched``: the serial sweep's records, from batched runs.

With the single simulators as the arms (``--batched``, i.e. ``pinocchio``)
every record's metrics equal the serial sweep's exactly; with the closed-form
arms (``--batched closed_form``) they agree to rounding for PD (1e-9) and the LOQ
controller with the PUMA 3's start-up (1e-6; the batched loop has no probed
start-up), and within 1e-2 for the thesis law, whose dead-beat
action on the learning identifier amplifies rounding (docs/performance.md,
"Batched runs"); computed torque, which run_batch refuses, runs one by one
and is exact.
"""

import json
import math

from sernn_experiment import sweep

SMALL = ['--conditions', '7.4.2', '--references', 'thesis_7_4_2', '--seeds', '2',
         '--duration', '0.7', '--controllers', 'loq_puma3', 'loq_thesis', 'pd',
         'computed_torque', '--serial']
TOLERANCE = {'pd': 1e-9, 'loq_puma3': 1e-6, 'loq_thesis': 1e-2, 'computed_torque': 0.0}


def records(tmp_path, name, extra):
    assert sweep.main(SMALL + extra + ['--out', str(tmp_path / name)]) == 0
    return json.loads((tmp_path / name / 'sweep.json').read_text())['runs']


def differences(serial, batched):
    """Per controller, the largest relative difference of a finite metric; inf if any
    other value (bool, non-finite) differs."""
    worst = {}
    for a, b in zip(serial, batched):
        assert [a[k] for k in ('condition', 'reference', 'controller', 'seed')] == \
            [b[k] for k in ('condition', 'reference', 'controller', 'seed')]
        assert a['error'] == b['error'] == ''
        assert a['metrics'].keys() == b['metrics'].keys()
        for key, value in a['metrics'].items():
            other = b['metrics'][key]
            if isinstance(value, float) and math.isfinite(value):
                d = abs(value - other) / max(abs(value), 1e-300)
            else:
                d = 0.0 if value == other or (value != value and other != other) else math.inf
            worst[a['controller']] = max(worst.get(a['controller'], 0.0), d)
    return worst


def test_batched_sweep_equals_serial_sweep(tmp_path, capsys):
    serial = records(tmp_path, 'serial', [])
    exact = records(tmp_path, 'pinocchio', ['--batched'])
    assert set(differences(serial, exact).values()) == {0.0}
    err = capsys.readouterr().err
    assert "7.4.2/computed_torque: run one by one (batched controller: " \
        "controller.mode='computed_torque' is not supported" in err
    assert '6 runs in 3 batches (pinocchio arms), 2 one by one' in err
    fast = differences(serial, records(tmp_path, 'closed_form', ['--batched', 'closed_form']))
    for controller, tolerance in TOLERANCE.items():
        assert fast[controller] <= tolerance, (controller, fast[controller])
    assert fast['loq_puma3'] > 0.0         # another arm core: not the same numbers
