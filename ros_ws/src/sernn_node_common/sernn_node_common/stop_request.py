"""A stop asked for by SIGINT or SIGTERM, safe to set from a signal handler.

Not a ``threading.Event``: ``Event.set`` holds a lock while it runs, and
Python runs a signal's handler in the main thread between two bytecodes, so a
second signal (a double Ctrl-C) that arrives while the first handler is inside
``Event.set`` runs the handler again *in the same thread*, which then waits
for that lock forever.  ``sernn-experiment run`` hung so under a double SIGINT
(once, beside a CPU-bound process, 2026-12-18); the recorder and the player
had the same handler.  :class:`StopRequest` takes no lock: setting
it appends to a list, which a nested call cannot block.
"""

import signal

#: the signals a user stops a process with (Ctrl-C, ``kill``, a launcher's stop)
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopRequest:
    """``set()`` from anywhere, also from a handler interrupting another ``set()``;
    ``is_set()`` anywhere.  ``signals`` lists what set it (signal numbers)."""

    def __init__(self):
        self.signals = []

    def set(self, signum=None, frame=None):
        """Ask for the stop (usable as a signal handler: ``(signum, frame)``)."""
        self.signals.append(signum)

    def is_set(self):
        return bool(self.signals)

    def clear(self):
        self.signals = []

    def install(self, signals=STOP_SIGNALS):
        """Make each of ``signals`` set this request (instead of raising); return self."""
        for signum in signals:
            signal.signal(signum, self.set)
        return self
