"""Real-time scheduling of a node process (``SCHED_FIFO``): the loop before a CPU hog.

On a loaded machine the Linux fair scheduler gives a CPU-bound process beside
the loop the same share as each node, and a node that is runnable waits its
turn: the realtime loop then misses deadlines and safe-stops
(docs/method.md section 8).  A real-time process asks for a fixed priority
instead, as ``ros2_control``'s controller manager does for its update thread
(``thread_priority``, 50 by default, through ``realtime_tools``): a runnable
``SCHED_FIFO`` thread runs before every ordinary one.

Off by default; the environment variable ``SERNN_THREAD_PRIORITY=N`` (1-99;
0 or unset: off) sets it for every node of a run, before ``rclpy.init``, so
that the middleware's threads (created later) inherit it.  Needs
``CAP_SYS_NICE`` (root) or an ``RLIMIT_RTPRIO`` (``ulimit -r``) of at least N;
when it fails the node says so once and runs as before.  The kernel's
real-time throttling (``/proc/sys/kernel/sched_rt_runtime_us``, 95 % by
default) still leaves the rest of the machine a share if a node spins.
"""

import os

#: The environment variable with the priority (``1``-``99``; ``0`` or unset: off).
PRIORITY_ENV = 'SERNN_THREAD_PRIORITY'

#: ros2_control's default ``thread_priority``; what ``sernn-experiment run`` gives the
#: nodes of a realtime run unless the environment sets one.
DEFAULT_PRIORITY = 50


def requested_priority():
    """``SERNN_THREAD_PRIORITY`` as an int (0: off); ValueError naming it for a bad value."""
    value = os.environ.get(PRIORITY_ENV, '') or '0'
    if not value.isdigit() or not 0 <= int(value) <= 99:
        raise ValueError(f'{PRIORITY_ENV} = {value!r} is not allowed: an integer 0-99 '
                         '(0: off)')
    return int(value)


def set_fifo_priority(priority):
    """``SCHED_FIFO`` at ``priority`` for every thread of this process, those started
    at import (OpenBLAS's pool) included; threads started later inherit it.

    Returns ``''`` or why it failed (then nothing is changed).
    """
    threads = [int(name) for name in os.listdir('/proc/self/task')]
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
        for thread in threads:
            try:
                os.sched_setscheduler(thread, os.SCHED_FIFO, os.sched_param(priority))
            except ProcessLookupError:
                pass                       # it has ended since
    except (OSError, AttributeError) as error:
        for thread in threads:
            try:
                os.sched_setscheduler(thread, os.SCHED_OTHER, os.sched_param(0))
            except OSError:
                pass
        return f'SCHED_FIFO priority {priority} refused: {error} (needs CAP_SYS_NICE or ' \
               'a larger ulimit -r)'
    return ''


def running_at_realtime_priority():
    """Whether this process is scheduled ``SCHED_FIFO`` or ``SCHED_RR``."""
    return os.sched_getscheduler(0) in (os.SCHED_FIFO, os.SCHED_RR)
