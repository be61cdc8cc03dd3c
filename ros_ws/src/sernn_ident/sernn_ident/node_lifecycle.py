"""What every node of this project does the same way: spin, stop, count, report.

:func:`spin_node` is the Jazzy ``main()`` of ros2/demos (``rclpy.init``;
spin; ``KeyboardInterrupt``/``ExternalShutdownException`` end it quietly; an
invalid parameter ends it with exit code 2 and a message naming it; finally
``destroy_node`` and ``try_shutdown``).  :class:`PublicationCounter` counts
the messages a node publishes per topic and writes them to its
``statistics_file`` at exit, which the experiment runner compares with what
the recorder received.
"""

import json

import rclpy
from rclpy.executors import ExternalShutdownException

from sernn_ident.node_parameters import ParameterError, exit_on_parameter_error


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


def spin_node(node_class, name, args=None):
    """Create ``node_class()`` and spin it until shutdown (see the module docstring).

    The node may define ``write_statistics()``; it is called before the node
    is destroyed.
    """
    rclpy.init(args=args)
    node = None
    try:
        node = node_class()
        rclpy.spin(node)
    except ParameterError as error:
        exit_on_parameter_error(name, error)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            if hasattr(node, 'write_statistics'):
                node.write_statistics()
            node.destroy_node()
        rclpy.try_shutdown()
