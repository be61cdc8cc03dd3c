"""The executor every node of this project spins in, and subscriptions with message info.

rclpy's default ``SingleThreadedExecutor`` rebuilds a wait set in Python on
every wake-up: measured here (rclpy 7.1.6, Fast DDS, idle 2-core machine) it
costs about 720-860 us of CPU per received message, against 125-260 us with
the C++ ``rclpy.experimental.EventsExecutor`` of the same rclpy (see
``docs/performance.md``, "Executor"). A closed loop at 100 Hz has some 14
receptions a sample between its processes, so the executor alone decided
whether the loop fits on two cores.

``executor: events`` (default) or ``single_threaded`` (the environment
variable ``SERNN_EXECUTOR``; one choice for every process of a run).

One difference matters to the nodes: for a subscription callback that
wants the message info, rclpy 7.1.6's ``EventsExecutor`` calls
``callback((msg, info))`` (one tuple) where ``SingleThreadedExecutor`` calls
``callback(msg, info)``. :func:`create_subscription_with_info` hands the
node's callback ``(msg, info)`` under both.
"""

import os

from rclpy.executors import SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.subscription import Subscription

#: The executors a node can spin in (``SERNN_EXECUTOR``).
EXECUTORS = ('events', 'single_threaded')


def executor_name():
    """``SERNN_EXECUTOR`` if set (checked), else ``'events'``."""
    name = os.environ.get('SERNN_EXECUTOR', '') or 'events'
    if name not in EXECUTORS:
        raise ValueError(f"SERNN_EXECUTOR = {name!r} is not allowed: one of {list(EXECUTORS)}")
    return name


def make_executor(context=None):
    """A new executor of :func:`executor_name`'s kind."""
    if executor_name() == 'events':
        return EventsExecutor(context=context)
    return SingleThreadedExecutor(context=context)


def create_subscription_with_info(node, msg_type, topic, callback, qos, **options):
    """``node.create_subscription`` whose ``callback(msg, info)`` runs under either executor.

    ``info`` is the dict rclpy takes with the message (``source_timestamp``,
    ``received_timestamp``, ``publication_sequence_number``, ...).
    """
    def deliver(msg, info=None):
        if info is None:            # EventsExecutor: one (msg, info) tuple
            msg, info = msg
        callback(msg, info)

    subscription = node.create_subscription(msg_type, topic, deliver, qos, **options)
    # deliver() also binds one argument, so rclpy took it for a message-only callback
    subscription._callback_type = Subscription.CallbackType.WithMessageInfo
    return subscription
