"""Where a sweep's runs execute: this process, a local Dask cluster, or a Dask scheduler.

    --workers N          a local Dask cluster of N worker processes (default: the
                         CPUs this process may use), one thread each
    --workers 0, --serial
                         every run in this process, one after the other
    --scheduler ADDRESS  the Dask scheduler of a real cluster (e.g. tcp://host:8786);
                         or the environment variable ``SERNN_DASK_SCHEDULER``
    --nice N             niceness of the threads that run the tasks (local cluster
                         and scheduler; the serial mode runs at this process's)

:func:`map_tasks` returns the results in the order of the tasks whatever the
order they finish in, so a sweep's numbers do not depend on the engine
(``tests/test_sweep_engine.py``: the local cluster's sweep equals the serial
one). Progress is printed as results arrive.

Why Dask distributed rather than Ray: it is pure pip (no compiled core of its
own to match to the platform), light (a few pure-Python packages beside
numpy), starts a ``LocalCluster`` of processes on one machine in seconds, and
the same ``Client`` API talks to a scheduler of a real cluster
(``dask scheduler`` / ``dask worker``, SSH, Kubernetes, HPC job queues); the
tasks here are independent function calls, which is its plain ``submit``.
The workers of a real cluster need this project's environment
(``source scripts/ros_env.sh``) to import the task functions.
"""

import os
import time

from sernn_experiment.cli_errors import InputError, non_negative_int, positive_float

__all__ = ['SCHEDULER_ENV', 'add_arguments', 'check', 'describe', 'map_tasks']

#: Environment variable naming a Dask scheduler (used when ``--scheduler`` is not given).
SCHEDULER_ENV = 'SERNN_DASK_SCHEDULER'


def _cpus():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:          # not Linux
        return os.cpu_count() or 1


def add_arguments(parser):
    """The engine's options (``--workers``, ``--serial``, ``--scheduler``, ...) on ``parser``."""
    parser.add_argument('--workers', type=non_negative_int, default=_cpus(),
                        help='worker processes of the local Dask cluster (default: the CPUs '
                             'this process may use); 0 = serial, in this process')
    parser.add_argument('--serial', action='store_true',
                        help='every run in this process, one after the other (= --workers 0)')
    parser.add_argument('--scheduler', default=None, metavar='ADDRESS',
                        help='address of a Dask scheduler (e.g. tcp://host:8786) instead of '
                             f'a local cluster; default: ${SCHEDULER_ENV} if set')
    parser.add_argument('--connect-timeout', type=positive_float, default=10.0, metavar='S',
                        help='seconds to wait for the scheduler (default 10)')
    parser.add_argument('--nice', type=int, default=10, help='niceness of the workers')


def _scheduler(args):
    return args.scheduler or os.environ.get(SCHEDULER_ENV) or None


def describe(args):
    """The engine that :func:`map_tasks` uses with ``args``, in words."""
    address = _scheduler(args)
    if address:
        return f'Dask scheduler {address}'
    if args.serial or args.workers == 0:
        return 'serial, in this process'
    return f'local Dask cluster of {args.workers} worker processes'


def _niced_call(function, niceness, task):
    """``function(task)`` in a thread at least ``niceness`` nice (Linux: per thread)."""
    try:
        current = os.getpriority(os.PRIO_PROCESS, 0)
        if current < niceness:
            os.setpriority(os.PRIO_PROCESS, 0, niceness)
    except (AttributeError, OSError):
        pass
    return function(task)


def _connect(address, timeout):
    """A ``distributed.Client`` of the scheduler at ``address``; one-line error if unreachable."""
    from distributed import Client
    try:
        return Client(address, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as error:
        reason = ' '.join(str(error).split()) or type(error).__name__
        raise InputError(f'--scheduler {address}: cannot connect to a Dask scheduler there '
                         f'within {timeout:g} s ({reason}); expected the address of a running '
                         'scheduler, e.g. tcp://HOST:8786') from None


def check(args):
    """Refuse a scheduler address that cannot be reached (:class:`InputError`), before any
    output is written; nothing to check for the local cluster or the serial mode."""
    address = _scheduler(args)
    if address:
        _connect(address, args.connect_timeout).close()


def _local_client(workers):
    import logging
    from distributed import Client, LocalCluster
    logging.getLogger('distributed').setLevel(logging.WARNING)
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.WARNING)
    return Client(cluster), cluster


class _Progress:
    """``[sweep] i/N <what>, X s elapsed, ~Y s left`` every ``every`` results and at the end."""

    def __init__(self, total, what, say, every=20):
        self.total, self.what, self.say, self.every = total, what, say, every
        self.done = 0
        self.t0 = time.time()

    def one(self):
        self.done += 1
        if self.done % self.every == 0 or self.done == self.total:
            elapsed = time.time() - self.t0
            left = elapsed / self.done * (self.total - self.done)
            self.say(f'[sweep] {self.done}/{self.total} {self.what}, {elapsed:.0f} s elapsed, '
                     f'~{left:.0f} s left')


def map_tasks(function, tasks, args, say=print, what='runs'):
    """``[function(task) for task in tasks]`` on the engine of ``args``, in task order.

    ``function`` must be importable by the workers (a module-level function);
    ``say`` gets the progress lines.
    """
    tasks = list(tasks)
    progress = _Progress(len(tasks), what, say)
    address = _scheduler(args)
    if not address and (args.serial or args.workers == 0):
        results = []
        for task in tasks:
            results.append(function(task))
            progress.one()
        return results
    if address:
        client, cluster = _connect(address, args.connect_timeout), None
    else:
        client, cluster = _local_client(args.workers)
    try:
        from distributed import as_completed
        futures = [client.submit(_niced_call, function, args.nice, task, pure=False)
                   for task in tasks]
        index = {future.key: i for i, future in enumerate(futures)}
        results = [None] * len(tasks)
        for future in as_completed(futures):
            results[index[future.key]] = future.result()
            future.release()
            progress.one()
        return results
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
