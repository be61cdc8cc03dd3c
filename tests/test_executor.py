"""sernn_node_common.executor: both executors deliver (msg, info) to the nodes' callbacks.

rclpy 7.1.6's EventsExecutor hands a message-info callback one (msg, info)
tuple; the SingleThreadedExecutor two arguments. A wrong adapter gets a
tuple as the message, or no info, under one of them.
"""

import array

import pytest
import rclpy
from rclpy.node import Node
from sensor_msgs.msg import JointState

from sernn_node_common.executor import (create_subscription_with_info, executor_name,
                                        make_executor)


@pytest.mark.parametrize('kind', ['events', 'single_threaded'])
@pytest.mark.parametrize('raw', [False, True])
def test_callback_gets_message_and_info_under_each_executor(kind, raw, ros_domain, monkeypatch):
    monkeypatch.setenv('SERNN_EXECUTOR', kind)
    context = rclpy.context.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    try:
        node = Node('executor_test', context=context, start_parameter_services=False)
        received = []
        create_subscription_with_info(node, JointState, 'states',
                                      lambda msg, info: received.append((msg, info)), 10,
                                      raw=raw)
        publisher = node.create_publisher(JointState, 'states', 10)
        executor = make_executor(context=context)
        executor.add_node(node)
        sent = [JointState(name=['a'], velocity=array.array('d', [float(i)])) for i in range(5)]
        for _ in range(400):
            if len(received) == len(sent):
                break
            if publisher.get_subscription_count() and not received and _ % 20 == 0:
                for msg in sent:
                    publisher.publish(msg)
            executor.spin_once(timeout_sec=0.05)
        assert len(received) >= len(sent)
        for (msg, info), expected in zip(received, sent):
            if raw:
                assert isinstance(msg, bytes)
            else:
                assert isinstance(msg, JointState)
                assert list(msg.velocity) == list(expected.velocity)
            assert isinstance(info, dict) and info['source_timestamp'] > 0
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_executor_name_is_checked(monkeypatch):
    monkeypatch.setenv('SERNN_EXECUTOR', 'multi')
    with pytest.raises(ValueError, match="SERNN_EXECUTOR = 'multi'"):
        executor_name()
    monkeypatch.delenv('SERNN_EXECUTOR')
    assert executor_name() == 'events'
