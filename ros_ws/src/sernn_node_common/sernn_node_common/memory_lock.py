"""Lock a node's memory in RAM (``mlockall``): no sample waits on a page fault.

A real-time process on Linux locks its pages so that the kernel cannot page
out (or reclaim) its code and data and stall it on the next access; the
ROS 2 real-time guidance and ``ros2/realtime_support`` do the same. Python
nodes load most of their code (numpy, rclpy, the RMW libraries) before the
first sample, so locking after the node is built covers it
(``MCL_CURRENT``), and ``MCL_FUTURE`` locks what is allocated later.

Off by default; the environment variable ``SERNN_LOCK_MEMORY=1`` turns it on
for every node of a run (one choice per process, as ``SERNN_EXECUTOR``).
Locking needs ``CAP_IPC_LOCK`` or a ``RLIMIT_MEMLOCK`` (``ulimit -l``) above
the process's size; when it fails the node says so once and runs unlocked.
"""

import ctypes
import ctypes.util
import os

#: ``<sys/mman.h>``: lock the pages mapped now / mapped from now on.
MCL_CURRENT, MCL_FUTURE = 1, 2

#: The environment variable that turns locking on (``1``; ``0`` or unset: off).
LOCK_ENV = 'SERNN_LOCK_MEMORY'


def lock_requested():
    """``SERNN_LOCK_MEMORY`` is ``1`` (``0`` or unset: False; anything else: ValueError)."""
    value = os.environ.get(LOCK_ENV, '') or '0'
    if value not in ('0', '1'):
        raise ValueError(f'{LOCK_ENV} = {value!r} is not allowed: 0 or 1')
    return value == '1'


def lock_memory():
    """``mlockall(MCL_CURRENT | MCL_FUTURE)``; returns ``''`` or why it failed."""
    libc = ctypes.CDLL(ctypes.util.find_library('c'), use_errno=True)
    if libc.mlockall(MCL_CURRENT | MCL_FUTURE) == 0:
        return ''
    errno = ctypes.get_errno()
    return f'mlockall failed: {os.strerror(errno)} (errno {errno}; needs CAP_IPC_LOCK ' \
           'or a larger ulimit -l)'
