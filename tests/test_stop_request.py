"""The stop flag that the signal handlers set (sernn_node_common.stop_request).

A second signal can interrupt the first handler at any line of ``set()``, and
its handler runs in the same thread.  The test makes exactly that happen,
deterministically: a trace function calls ``set()`` again at every line of a
running ``set()``.  ``threading.Event`` (what the runner, recorder and player
used) then waits forever for its own lock (a double SIGINT hung
``sernn-experiment run``); :class:`StopRequest` must not.  Each case runs in a
subprocess with a timeout, so a hang fails instead of stopping the suite.
"""

import os
import signal
import subprocess
import sys
import time

import pytest

from sernn_node_common.stop_request import StopRequest

#: run in a subprocess: FLAG.set(), with a nested FLAG.set() at each of its lines
NESTED_SET = r'''
import sys, threading
from sernn_node_common.stop_request import StopRequest
flag = {'event': threading.Event, 'stop_request': StopRequest}[sys.argv[1]]()
code = type(flag).set.__code__
nested = []

def local(frame, event, arg):
    if event == 'line' and len(nested) < 10:
        nested.append(frame.f_lineno)
        sys.settrace(None)
        flag.set()                  # the second signal's handler, mid-set
        sys.settrace(tracer)
    return local

def tracer(frame, event, arg):
    return local if frame.f_code is code else None

sys.settrace(tracer)
flag.set()
sys.settrace(None)
print('set', flag.is_set(), 'nested', len(nested), flush=True)
'''


def _nested_set(kind):
    return subprocess.run([sys.executable, '-c', NESTED_SET, kind], capture_output=True,
                          text=True, timeout=20.0)


def test_a_set_interrupted_by_another_set_completes():
    done = _nested_set('stop_request')
    assert done.returncode == 0, done.stderr
    assert done.stdout.split()[:2] == ['set', 'True']
    assert int(done.stdout.split()[3]) >= 1, 'no nested call made: the test did not test'


def test_the_same_nesting_hangs_a_threading_event():
    """The control: the injected nesting is the failure it claims to be."""
    with pytest.raises(subprocess.TimeoutExpired):
        subprocess.run([sys.executable, '-c', NESTED_SET, 'event'], capture_output=True,
                       text=True, timeout=5.0)


def test_installed_signals_set_it_and_do_not_raise():
    stop = StopRequest()
    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        stop.install()
        assert not stop.is_set()
        os.kill(os.getpid(), signal.SIGINT)
        os.kill(os.getpid(), signal.SIGINT)
        os.kill(os.getpid(), signal.SIGTERM)
        deadline = time.monotonic() + 5.0
        while len(stop.signals) < 3 and time.monotonic() < deadline:
            time.sleep(0.01)        # handlers run in the main thread between bytecodes
        assert stop.signals == [signal.SIGINT, signal.SIGINT, signal.SIGTERM]
        stop.clear()
        assert not stop.is_set()
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
