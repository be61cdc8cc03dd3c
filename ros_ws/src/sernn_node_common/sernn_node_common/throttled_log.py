"""Warnings about a recurring input problem, at most one per period, at a cheap price.

rclpy's ``logger.warn(..., throttle_duration_sec=T)`` identifies its caller on
every call (``inspect.getframeinfo`` and ``os.path.realpath`` of the caller's
file), also when it then drops the message: about 1 ms a call here
(``docs/performance.md``, "Logging a flood"), so a node fed bad messages at
1 kHz would spend its time in the logger.  :class:`ThrottledLog` reads a
monotonic clock first and calls the logger only when a message is due; a
logged message says how many of its kind were dropped since the last one.

    log = ThrottledLog(node.get_logger())
    log.warn('states', f'/joint_states rejected ({problem})')
"""

import time

__all__ = ['ThrottledLog']


class ThrottledLog:
    """At most one message per ``key`` every ``period`` seconds (steady clock).

    Parameters
    ----------
    logger : rclpy.impl.rcutils_logger.RcutilsLogger
        Anything with ``warn(str)`` and ``info(str)``.
    period : float
        Least time between two messages of one key [s].
    clock : callable
        Seconds, monotonic (default ``time.monotonic``).
    """

    def __init__(self, logger, period=1.0, clock=time.monotonic):
        self.logger = logger
        self.period = float(period)
        self.clock = clock
        self._last = {}          # key -> time of the last message logged
        self._dropped = {}       # key -> messages dropped since

    def due(self, key):
        """True (and the period restarts) if a message of ``key`` may be logged now."""
        now = self.clock()
        last = self._last.get(key)
        if last is not None and now - last < self.period:
            self._dropped[key] = self._dropped.get(key, 0) + 1
            return False
        self._last[key] = now
        return True

    def _text(self, key, message):
        dropped = self._dropped.pop(key, 0)
        return f'{message} [{dropped} more like it since the last]' if dropped else message

    def warn(self, key, message):
        """Log ``message`` as a warning unless one of ``key`` was logged within the period."""
        if self.due(key):
            self.logger.warn(self._text(key, message))

    def info(self, key, message):
        """As :meth:`warn`, at info level."""
        if self.due(key):
            self.logger.info(self._text(key, message))
