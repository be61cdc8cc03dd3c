"""One process of the bare three-process rclpy ring (the floor of the lockstep loop).

    python -m sernn_bench.ring_node sim|ident|controller [--rounds N] [--warmup W]

The lockstep chain of the three nodes with nothing computed: the same topics,
message types and QoS (reliable, keep all, depth 100, volatile: the nodes'
``LOCKSTEP_QOS``), the same executor loop (:func:`sernn_node_common.lifecycle.spin_node`)
and messages of the same sizes, made by the same encoders::

    sim:        JointState k (3 joints, stamp k Ts)        -> /joint_states
    ident:      /joint_states k -> snapshot k (encode_snapshot, the
                thesis_7_4_2 identifier's matrices)           -> /sernn/weights
    controller: /joint_states k and /sernn/weights k
                -> command k (encode_command)                 -> /effort_controller/commands
    sim:        command with state k's stamp -> round k done; JointState k+1

Start-up without lost messages: the controller subscribes only once its
command publisher has matched the sim's subscription, the identifier only
once its snapshot publisher has matched the controller's; the sim publishes
state 0 when /joint_states has both readers and the command topic a writer.
After ``--rounds`` rounds the sim publishes a JointState named ``stop``; each
process then prints one JSON line (``role``, counts; the sim also the rate
over the rounds after the first ``--warmup``) and exits 0.
"""

import argparse
import json
import sys
import time
from functools import partial

import numpy as np
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.task import Future
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from sernn_node_common.command import command_header, encode_command
from sernn_node_common.lifecycle import spin_node
from sernn_node_common.stamps import ns_to_stamp, sample_stamp_ns
from sernn_node_common.weight_snapshot import encode_snapshot

#: The lockstep chain's QoS (loq_controller.node.LOCKSTEP_QOS, puma_sim.node.RELIABLE).
QOS = QoSProfile(depth=100, history=HistoryPolicy.KEEP_ALL,
                 reliability=ReliabilityPolicy.RELIABLE)
STATE, WEIGHTS, COMMAND = '/joint_states', '/sernn/weights', '/effort_controller/commands'
JOINTS = ('joint_1', 'joint_2', 'joint_3')
SAMPLE_TIME = 0.01
STOP = 'stop'


def _stamp_ns(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def _report(**fields):
    print(json.dumps(fields), flush=True)


def snapshot_matrices():
    """The matrices the identifier node publishes for ``thesis_7_4_2`` (their sizes)."""
    from sernn_experiment.closed_loop import build_identifier
    from sernn_experiment.scenario import load_scenario
    from sernn_ident.guarded_step import GuardedIdentifier
    scenario = load_scenario('thesis_7_4_2')
    ident = scenario.identifier
    return GuardedIdentifier(build_identifier(scenario), ident['weight_limit'],
                             ident['covariance_trace_limit']).snapshot()


class RingSim(Node):
    """Publishes state k, waits for the command with its stamp, counts the rounds."""

    def __init__(self, rounds, warmup):
        super().__init__('ring_sim')
        self.rounds, self.warmup = rounds, warmup
        self.done = Future()
        self.k = 0
        self.mismatched = 0
        self.t_warm = None
        self.state_pub = self.create_publisher(JointState, STATE, QOS)
        self.command_sub = self.create_subscription(Float64MultiArray, COMMAND,
                                                    self.on_command, QOS)
        self.startup = self.create_timer(0.02, self.on_startup)

    def publish_state(self, name=JOINTS):
        msg = JointState()
        msg.header.stamp = ns_to_stamp(sample_stamp_ns(self.k, SAMPLE_TIME))
        msg.name = list(name)
        msg.position = [0.1 * self.k, 0.0, 0.0] if name == JOINTS else []
        msg.velocity = [0.0, 0.0, 0.0] if name == JOINTS else []
        msg.effort = [0.0, 0.0, 0.0] if name == JOINTS else []
        self.state_pub.publish(msg)

    def on_startup(self):
        if (self.state_pub.get_subscription_count() >= 2
                and self.command_sub.get_publisher_count() >= 1):
            self.startup.cancel()
            if self.warmup == 0:
                self.t_warm = time.perf_counter()
            self.publish_state()

    def on_command(self, msg):
        stamp, _ = command_header(msg)
        if stamp != sample_stamp_ns(self.k, SAMPLE_TIME) or self.done.done():
            self.mismatched += 1
            return
        self.k += 1
        if self.k == self.warmup:
            self.t_warm = time.perf_counter()
        if self.k < self.rounds:
            self.publish_state()
            return
        elapsed = time.perf_counter() - self.t_warm if self.t_warm is not None else float('nan')
        measured = self.rounds - self.warmup
        self.publish_state(name=(STOP,))
        _report(role='sim', rounds=self.k, mismatched=self.mismatched, measured=measured,
                seconds=elapsed, rounds_per_s=measured / elapsed if elapsed > 0 else None)
        self.done.set_result(0)


class RingIdent(Node):
    """Answers each state k with snapshot k (subscribes once its snapshot has a reader)."""

    def __init__(self):
        super().__init__('ring_ident')
        self.done = Future()
        self.answered = 0
        self.matrices = snapshot_matrices()
        self.weights_pub = self.create_publisher(Float64MultiArray, WEIGHTS, QOS)
        self.startup = self.create_timer(0.02, self.on_startup)

    def on_startup(self):
        if self.weights_pub.get_subscription_count() >= 1:
            self.startup.cancel()
            self.create_subscription(JointState, STATE, self.on_state, QOS)

    def on_state(self, msg):
        if list(msg.name) == [STOP]:
            _report(role='ident', answered=self.answered)
            self.done.set_result(0)
            return
        stamp = _stamp_ns(msg)
        self.weights_pub.publish(encode_snapshot(int(round(stamp * 1e-9 / SAMPLE_TIME)), stamp,
                                                 self.matrices))
        self.answered += 1


class RingController(Node):
    """Sends command k once it holds state k and snapshot k (subscribes once matched)."""

    def __init__(self):
        super().__init__('ring_controller')
        self.done = Future()
        self.answered = 0
        self.state_stamp = self.weights_stamp = self.answered_stamp = None
        self.command_pub = self.create_publisher(Float64MultiArray, COMMAND, QOS)
        self.startup = self.create_timer(0.02, self.on_startup)

    def on_startup(self):
        if self.command_pub.get_subscription_count() >= 1:
            self.startup.cancel()
            self.create_subscription(Float64MultiArray, WEIGHTS, self.on_weights, QOS)
            self.create_subscription(JointState, STATE, self.on_state, QOS)

    def on_state(self, msg):
        if list(msg.name) == [STOP]:
            _report(role='controller', answered=self.answered)
            self.done.set_result(0)
            return
        self.state_stamp = _stamp_ns(msg)
        self.answer()

    def on_weights(self, msg):
        sec, nanosec = msg.data[1], msg.data[2]
        self.weights_stamp = int(sec) * 1_000_000_000 + int(nanosec)
        self.answer()

    def answer(self):
        stamp = self.state_stamp
        if stamp is None or stamp != self.weights_stamp or stamp == self.answered_stamp:
            return
        self.answered_stamp = stamp
        self.command_pub.publish(encode_command(np.zeros(len(JOINTS)), stamp,
                                                self.get_fully_qualified_name()))
        self.answered += 1


def main(argv=None):
    """Run one role of the ring; exit status 0 once the sim's ``stop`` came through."""
    parser = argparse.ArgumentParser(prog='python -m sernn_bench.ring_node',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('role', choices=('sim', 'ident', 'controller'))
    parser.add_argument('--rounds', type=int, default=1000)
    parser.add_argument('--warmup', type=int, default=50)
    args, ros_args = parser.parse_known_args(argv)
    node_class = {'sim': partial(RingSim, args.rounds, min(args.warmup, args.rounds - 1)),
                  'ident': RingIdent, 'controller': RingController}[args.role]
    return spin_node(node_class, f'ring_{args.role}', ros_args or None)


if __name__ == '__main__':
    sys.exit(main())
