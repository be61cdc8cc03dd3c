"""sernn-identify on bad input: exit 2, one stderr line naming the culprit, nothing written.

And the documented policy for unusable rows (NaN, inf, 1e300): skipped, counted, said.
"""

import json

import numpy as np
import pytest

from sernn_ident.identify_cli import main


def _good_rows(n=60):
    k = np.arange(n)
    return [f'{0.3 * np.sin(0.1 * i):.6f},{0.2 * np.cos(0.07 * i):.6f}' for i in k]


CASES = [
    # (name, csv text or None for no file, extra args, expected words on stderr)
    ('missing column', 'u,z\n' + '\n'.join(_good_rows()), [], "column 'y' not found"),
    ('text cell', 'u,y\n1,2\n3,abc\n' + '\n'.join(_good_rows()), [],
     "row 3, column 'y': 'abc' is not a number"),
    ('header only', 'u,y\n', [], 'no data rows'),
    ('empty file', '', [], 'empty file'),
    ('short row', 'u,y\n1,2\n3\n' + '\n'.join(_good_rows()), [], 'row 3: 1 cells'),
    ('one row', 'u,y\n1,2\n', [], '1 usable rows; need at least 20'),
    ('constant output', 'u,y\n' + '\n'.join(f'{0.01 * i},5' for i in range(60)), [],
     "column 'y' is constant"),
    ('constant input', 'u,y\n' + '\n'.join(f'2,{0.01 * i}' for i in range(60)), [],
     "column 'u' is constant"),
    ('weights abc', 'u,y\n' + '\n'.join(_good_rows()), ['--weights', 'abc'],
     "--weights 'abc' is not allowed"),
    ('order bad', 'u,y\n' + '\n'.join(_good_rows()), ['--order', '0'],
     "--order '0' is not allowed"),
    ('config missing', 'u,y\n' + '\n'.join(_good_rows()), ['--config', 'no_such_preset'],
     "--config 'no_such_preset'"),
    ('no such csv', None, [], 'cannot read'),
    ('out is a file', 'u,y\n' + '\n'.join(_good_rows()), ['OUT_IS_FILE'],
     'is an existing file'),
]


def _tree(root):
    return sorted((str(p.relative_to(root)), p.stat().st_size if p.is_file() else -1)
                  for p in root.rglob('*'))


@pytest.mark.parametrize('name, text, extra, words', CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, capsys, name, text, extra,
                                                         words):
    data = tmp_path / 'data.csv'
    if text is not None:
        data.write_text(text)
    (tmp_path / 'sentinel').mkdir()
    (tmp_path / 'sentinel' / 'keep.txt').write_text('user file')
    out = tmp_path / 'out'
    if extra == ['OUT_IS_FILE']:
        out.write_text('not a folder')
        extra = []
    before = _tree(tmp_path)
    code = main(['--csv', str(data), '--inputs', 'u', '--outputs', 'y', '--out', str(out),
                 '--no-plot'] + extra)
    captured = capsys.readouterr()
    assert code == 2
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], captured.err
    assert lines[0].startswith('sernn-identify: ') and 'Traceback' not in captured.err
    assert _tree(tmp_path) == before              # nothing written or deleted


def test_debug_gives_the_traceback(tmp_path):
    data = tmp_path / 'data.csv'
    data.write_text('u,y\n')
    with pytest.raises(ValueError, match='no data rows'):
        main(['--csv', str(data), '--inputs', 'u', '--outputs', 'y', '--out',
              str(tmp_path / 'o'), '--debug'])


def _strict(text):
    def refuse(token):
        raise ValueError(f'non-strict JSON token {token}')
    return json.loads(text, parse_constant=refuse)


def test_unusable_rows_are_skipped_counted_and_reported(tmp_path, capsys):
    rows = _good_rows(200)
    rows[50] = 'nan,0.1'
    rows[90] = '0.1,inf'
    rows[120] = '0.2,1e300'
    rows[121] = '0.2,'
    data = tmp_path / 'data.csv'
    data.write_text('u,y\n' + '\n'.join(rows) + '\n')
    out = tmp_path / 'out'
    assert main(['--csv', str(data), '--inputs', 'u', '--outputs', 'y', '--out', str(out),
                 '--no-plot', '--order', '1']) == 0
    text = capsys.readouterr().out
    assert 'unusable rows skipped         : 4' in text
    summary = _strict((out / 'summary.json').read_text())
    assert summary['skipped_rows']['count'] == 4
    assert summary['skipped_rows']['rows'] == [52, 92, 122, 123]     # CSV line numbers
    assert summary['n_rows'] == 200 and summary['n_samples'] == 196
    assert summary['diverged'] is False and np.isfinite(summary['nrmse_last_30pct'])
    lines = (out / 'predictions.csv').read_text().splitlines()
    assert len(lines) == 201
    assert lines[121].split(',')[2:] == ['', '']     # CSV line 122 (1e300): no prediction
    assert lines[121].split(',')[1] == '1e+300'
