"""The sweep's engine (sernn_experiment.sweep_engine): Dask equals serial; bad addresses refused.

A small sweep on a local Dask cluster of 2 worker processes, or through the
address of a running scheduler, gives exactly the records of the same sweep
run serially in this process (wall time aside);
results come back in task order, from worker processes at the niceness asked
for; a scheduler address that cannot be reached (option or environment
variable) is one line naming it, exit 2, before any output is written.
"""

import json
import os
import socket
from types import SimpleNamespace

import pytest

SMALL = ['--seeds', '2', '--duration', '0.6', '--conditions', '7.4.2',
         '--references', 'thesis_7_4_2', '--controllers', 'loq_default', 'pd']


def _records(folder):
    runs = json.loads((folder / 'sweep.json').read_text())['runs']
    for r in runs:
        r.pop('wall_s')
    return runs


def test_local_cluster_sweep_equals_serial_sweep(tmp_path):
    from sernn_experiment import sweep
    assert sweep.main(SMALL + ['--serial', '--out', str(tmp_path / 'serial')]) == 0
    assert sweep.main(SMALL + ['--workers', '2', '--out', str(tmp_path / 'dask')]) == 0
    serial, dask = _records(tmp_path / 'serial'), _records(tmp_path / 'dask')
    assert len(serial) == 4 and not any(r['error'] for r in serial)
    assert dask == serial        # every metric, bit for bit (JSON floats round-trip)
    # the two runs of one controller differ (seeds 1, 2): the comparison has teeth
    assert serial[0]['metrics'] != serial[1]['metrics']


def test_sweep_through_a_scheduler_address_equals_serial_sweep(tmp_path):
    from distributed import LocalCluster
    from sernn_experiment import sweep
    small = SMALL[:-1]                         # one controller: loq_default
    assert sweep.main(small + ['--serial', '--out', str(tmp_path / 'serial')]) == 0
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        assert sweep.main(small + ['--scheduler', cluster.scheduler_address,
                                   '--out', str(tmp_path / 'remote')]) == 0
    assert _records(tmp_path / 'remote') == _records(tmp_path / 'serial')


def test_map_tasks_keeps_task_order_in_niced_worker_processes():
    from sernn_experiment.sweep_engine import map_tasks

    def where(task):           # defined here: sent to the workers by value
        return task, os.getpid(), os.getpriority(os.PRIO_PROCESS, 0)

    nice = min(19, os.getpriority(os.PRIO_PROCESS, 0) + 3)     # above this test's own
    args = SimpleNamespace(workers=2, serial=False, scheduler=None, connect_timeout=10.0,
                           nice=nice)
    tasks = list(range(24))
    lines = []
    results = map_tasks(where, tasks, args, say=lines.append, what='tasks')
    assert [r[0] for r in results] == tasks
    assert all(pid != os.getpid() for _, pid, _ in results)
    assert all(n >= nice for _, _, n in results)
    assert lines[-1].startswith('[sweep] 24/24 tasks')
    serial = map_tasks(where, tasks, SimpleNamespace(**dict(vars(args), workers=0)), say=id)
    assert [r[0] for r in serial] == tasks
    assert {pid for _, pid, _ in serial} == {os.getpid()}


@pytest.fixture
def unreachable():
    """``tcp://127.0.0.1:PORT`` with PORT bound by this test but not listening (refused)."""
    sock = socket.socket()
    sock.bind(('127.0.0.1', 0))
    yield f'tcp://127.0.0.1:{sock.getsockname()[1]}'
    sock.close()


@pytest.mark.parametrize('how', ['option', 'environment'])
def test_unreachable_scheduler_is_one_line_naming_it(tmp_path, capsys, monkeypatch, unreachable,
                                                     how):
    from sernn_experiment import cli
    from sernn_experiment.sweep_engine import SCHEDULER_ENV
    out = tmp_path / 'sweep_out'
    argv = ['sernn-experiment', 'sweep', '--quick', '--connect-timeout', '1', '--out', str(out)]
    if how == 'option':
        argv += ['--scheduler', unreachable]
    else:
        monkeypatch.setenv(SCHEDULER_ENV, unreachable)
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith('sernn-experiment sweep: error: --scheduler ' + unreachable)
    assert 'Dask scheduler' in err[0]
    assert not out.exists()
