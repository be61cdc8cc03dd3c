"""What every node of this project does the same way: spin, stop, count, report.

:func:`spin_node` is the Jazzy ``main()`` of ros2/demos (``rclpy.init``;
spin; a parameter error ends it with exit 2), with its own signal handling:
rclpy's handlers are off, and SIGINT and SIGTERM (once, twice, any number of
times) only ask the spin loop to stop; the loop then leaves, and the node
is destroyed and the context shut down by this thread, in that order, so
that no callback runs on a shut-down context ("context is not valid") and
the exit status is 0 without a traceback.  ``KeyboardInterrupt`` and
``ExternalShutdownException`` end it quietly too; a
parameter the node cannot start with ends it with exit code 2 and one line
naming parameter, value and what is allowed; finally ``write_statistics``,
``destroy_node`` and ``try_shutdown``).  A node with a ``done`` future (the
simulator: it stops after its last sample) is spun until that future
completes and its result is the exit code.  ``SERNN_THREAD_PRIORITY``
(:mod:`.thread_priority`) and ``SERNN_LOCK_MEMORY`` (:mod:`.memory_lock`) make
the process a real-time one.  :class:`PublicationCounter`
counts the messages a node publishes per topic and writes them to its
``statistics_file`` at exit, which the experiment runner compares with what
the recorder received.
"""

import json
import signal
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.signals import SignalHandlerOptions

from .executor import make_executor
from .memory_lock import LOCK_ENV, lock_memory, lock_requested
from .parameter_table import ParameterError
from .thread_priority import PRIORITY_ENV, requested_priority, set_fifo_priority
from .ros_parameters import NodeParameterError
from .stop_request import STOP_SIGNALS, StopRequest

EXIT_OK, EXIT_PARAMETER = 0, 2


class PublicationCounter:
    """``publish(publisher, msg)`` that counts per topic; ``write(path, **extra)``."""

    def __init__(self, node_name):
        self.node_name = node_name
        self.published = {}

    def publish(self, publisher, msg):
        publisher.publish(msg)
        topic = publisher.topic_name
        self.published[topic] = self.published.get(topic, 0) + 1

    def write(self, path, **extra):
        """Write ``{node, published, **extra}`` as JSON to ``path`` (nothing if empty)."""
        if path:
            with open(path, 'w') as stream:
                json.dump({'node': self.node_name, 'published': self.published, **extra},
                          stream, indent=1)


def _lock_requested(name):
    """``SERNN_LOCK_MEMORY`` (:mod:`.memory_lock`); a bad value ends the node as a bad
    parameter does."""
    try:
        return lock_requested()
    except ValueError as error:
        exit_on_parameter_error(name, str(error))


def _priority_requested(name):
    """``SERNN_THREAD_PRIORITY`` (:mod:`.thread_priority`); a bad value ends the node as a
    bad parameter does."""
    try:
        return requested_priority()
    except ValueError as error:
        exit_on_parameter_error(name, str(error))


def exit_on_parameter_error(logger_name, error):
    """Print ``error`` as one fatal log line and leave with exit code 2."""
    print(f'[FATAL] [{logger_name}]: {error}', file=sys.stderr, flush=True)
    sys.exit(EXIT_PARAMETER)


def spin_node(node_class, name, args=None):
    """Create ``node_class()`` and spin it until shutdown (see the module docstring).

    Returns the exit code (0; or the result of the node's ``done`` future).
    """
    stop = StopRequest().install()
    priority = _priority_requested(name)
    # before rclpy.init: the middleware's threads, created from here on, inherit it
    priority_failure = set_fifo_priority(priority) if priority else ''
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    code = EXIT_OK
    executor = make_executor()
    try:
        node = node_class()
        if priority_failure:
            node.get_logger().warning(f'{PRIORITY_ENV}={priority}: {priority_failure}; '
                                      'running at normal priority')
        if _lock_requested(name):
            failure = lock_memory()     # after the node is built: its code is loaded
            if failure:
                node.get_logger().warning(f'{LOCK_ENV}=1: {failure}; running unlocked')
        executor.add_node(node)
        done = getattr(node, 'done', None)
        while not stop.is_set() and rclpy.ok() and not (done is not None and done.done()):
            executor.spin_once(timeout_sec=0.05)
        if done is not None and done.done():
            code = done.result()
    except NodeParameterError as error:
        exit_on_parameter_error(name, error)
    except ParameterError as error:
        exit_on_parameter_error(name, f'parameter {error}')
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        signal.signal(signal.SIGINT, stop.set)     # a signal while stopping: ignored
        try:
            executor.shutdown()
            if node is not None:
                if hasattr(node, 'write_statistics'):
                    node.write_statistics()
                node.destroy_node()
            rclpy.try_shutdown()
        except KeyboardInterrupt:
            pass
        for sig in STOP_SIGNALS:
            signal.signal(sig, signal.SIG_IGN)    # the process is ending: no traceback
    return code
