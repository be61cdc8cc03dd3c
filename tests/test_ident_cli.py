"""sernn-identify end to end on a small CSV, and the chapter-6 scoring."""

import json

import numpy as np

from sernn_ident.benchmarks import benchmark_data
from sernn_ident.config import load_preset
from sernn_ident.identify_cli import main
from sernn_ident.network import build_network
from sernn_ident.online import run_online, score


def test_identify_cli_writes_predictions_summary_and_plot(tmp_path, capsys):
    u, y = benchmark_data(2, 300)
    path = tmp_path / 'run.csv'
    np.savetxt(path, np.c_[u, y], delimiter=',', header='u1,y1', comments='')
    out = tmp_path / 'out'
    assert main(['--csv', str(path), '--inputs', 'u1', '--outputs', 'y1', '--config',
                 'recommended', '--out', str(out)]) == 0
    text = capsys.readouterr().out
    assert 'one-step-ahead RMS error' in text and 'time per sample' in text
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['n_samples'] == 300 and summary['diverged'] is False
    assert summary['rmse'] < 0.1
    assert (out / 'identification.png').stat().st_size > 0
    rows = (out / 'predictions.csv').read_text().splitlines()
    assert rows[0] == 'sample,y1,y1_pred,y1_err' and len(rows) == 301


def test_identify_cli_reports_missing_column(tmp_path, capsys):
    path = tmp_path / 'run.csv'
    path.write_text('a,b\n1,2\n')
    assert main(['--csv', str(path), '--inputs', 'u1', '--outputs', 'b', '--out',
                 str(tmp_path / 'o')]) == 2
    assert "column 'u1' not found" in capsys.readouterr().err


def test_score_flags_divergence_and_success():
    u, y = benchmark_data(1, 400)
    good = score(run_online(build_network(1, 1, load_preset('recommended'), 'I'), u, y))
    assert good['identifiable'] and good['success'] and good['ss_error_max'] < 0.1
    bad_y = y.copy()
    bad_y[200:] = np.nan                                 # measurement stream breaks
    bad = score(run_online(build_network(1, 1, load_preset('recommended'), 'I'), u, bad_y))
    assert bad['diverged_at'] == 200 and not bad['identifiable'] and not bad['success']


def test_identify_cli_reports_baselines_scored_like_the_sernn(tmp_path, capsys):
    """Persistence NRMSE against numpy on the same window; the verdict follows the numbers."""
    u, y = benchmark_data(2, 300)
    y = 1e3 * y + 40.0                                   # in its own units, far outside +-3
    path = tmp_path / 'run.csv'
    np.savetxt(path, np.c_[u, y], delimiter=',', header='u1,y1', comments='')
    out = tmp_path / 'out'
    assert main(['--csv', str(path), '--inputs', 'u1', '--outputs', 'y1', '--out', str(out),
                 '--no-plot', '--order', '1']) == 0
    text = capsys.readouterr().out
    summary = json.loads((out / 'summary.json').read_text())
    k0 = int(np.floor(300 * 0.7))
    e = y[k0:, 0] - y[k0 - 1:-1, 0]                       # yhat(k) = y(k-1)
    expected = np.sqrt(np.mean(e ** 2)) / np.std(y[k0:, 0])
    persistence = summary['baselines']['persistence']['nrmse_last_30pct']
    assert abs(persistence - expected) < 1e-12 * expected
    arx = summary['baselines']['arx_rls']['nrmse_last_30pct']
    mine = summary['nrmse_last_30pct']
    assert summary['beats_baselines'] == (mine < min(arx, expected))
    assert ('beats both baselines' in text) == summary['beats_baselines']
    assert summary['scaling']['mode'] == load_preset('recommended').scaling
