"""Per-sample cost of the controller step and of the loq_controller node's callbacks.

Usage (after ``source scripts/ros_env.sh``)::

    python scripts/bench_controller_step.py loop [--save U.npy | --compare U.npy]
    python scripts/bench_controller_step.py node [--samples 1000]

``loop``: ``closed_loop.run('thesis_7_4_2')`` with a timer around each
``LoqController.compute``: samples/s of the run, median wall and CPU
(``time.process_time``) microseconds per ``compute``, ``rms_true_position``;
``--save`` writes the torque log, ``--compare`` says whether it is
``np.array_equal`` to a saved one (bit identity across a change).

``node``: the loq_controller node in this process, its callbacks fed
``--samples`` snapshot + state pairs directly (no DDS peers; its three
publications per sample included): median CPU microseconds of ``on_weights``
and ``on_joint_states``.

A baseline in the same command: run it twice, once with an older checkout's
package folders first on ``PYTHONPATH`` (docs/performance.md).
"""

import argparse
import os
import time

import numpy as np


def bench_loop(args):
    from loq_controller.controller import LoqController
    from sernn_experiment.closed_loop import run
    from sernn_experiment.scenario import load_scenario

    original = LoqController.compute
    wall, cpu = [], []

    def timed(self, *a, **kw):
        c0, t0 = time.process_time(), time.perf_counter()
        u = original(self, *a, **kw)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        return u

    LoqController.compute = timed
    t0 = time.perf_counter()
    result = run(load_scenario('thesis_7_4_2'))
    elapsed = time.perf_counter() - t0
    u = result.log['u']
    print(f'loop: {len(u) / elapsed:.0f} samples/s (timer on), compute median '
          f'{1e6 * np.median(wall):.1f} us wall, {1e6 * np.median(cpu):.1f} us CPU, '
          f"rms_true_position {result.metrics['rms_true_position']!r}")
    if args.save:
        np.save(args.save, u)
    if args.compare:
        print('torque log bit-identical:', np.array_equal(np.load(args.compare), u,
                                                          equal_nan=True))


def bench_node(args):
    import rclpy
    from sensor_msgs.msg import JointState

    from loq_controller.node import LoqControllerNode
    from sernn_node_common.stamps import ns_to_stamp
    from sernn_node_common.weight_snapshot import encode_snapshot

    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 80))   # no one else's
    rclpy.init()
    node = LoqControllerNode()
    rng = np.random.default_rng(0)
    ts_ns = round(node.config.Ts * 1e9)
    A, B, C = 0.9 * np.eye(3), np.diag([0.01, 0.005, 0.05]), 0.1 * np.eye(3)
    pairs = []
    for k in range(args.samples):
        weights = encode_snapshot(k, k * ts_ns, {
            'A': A + 1e-3 * rng.standard_normal((3, 3)), 'B': B, 'C': C,
            'E_o': 1e-3 * rng.standard_normal(3)})
        state = JointState(name=node.joint_names, velocity=list(0.01 * rng.standard_normal(3)),
                           effort=[0.0, 0.0, 0.0])
        state.header.stamp = ns_to_stamp(k * ts_ns)
        pairs.append((weights, state))
    on_weights, on_states = [], []
    for weights, state in pairs:
        c0 = time.process_time()
        node.on_weights(weights)
        c1 = time.process_time()
        node.on_joint_states(state)
        on_weights.append(c1 - c0)
        on_states.append(time.process_time() - c1)
    assert node.sample == args.samples, node.sample
    print(f'node: {args.samples} samples, on_weights median {1e6 * np.median(on_weights):.1f} '
          f'us CPU, on_joint_states median {1e6 * np.median(on_states):.1f} us CPU')
    node.destroy_node()
    rclpy.shutdown()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    sub = parser.add_subparsers(dest='what', required=True)
    lp = sub.add_parser('loop')
    lp.add_argument('--save')
    lp.add_argument('--compare')
    np_ = sub.add_parser('node')
    np_.add_argument('--samples', type=int, default=1000)
    args = parser.parse_args()
    (bench_loop if args.what == 'loop' else bench_node)(args)


if __name__ == '__main__':
    main()
