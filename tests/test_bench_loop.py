"""sernn-bench loop: the bare ring counts its rounds right; the rates are what they say.

The ring (three real processes over DDS, in a ROS domain of its own) runs
exactly the rounds asked for, every command answering the state of its
round, every state answered by the identifier and the controller; the
recorded loop's rate is (n - 1) / (last - first receive time) of a bag's
/joint_states (a bag written here with known log times); the printed ratio
is the medians' ratio.
"""

import numpy as np
import pytest

from sernn_bench.loop_bench import receive_rate, ring, table


def test_ring_counts_rounds_right(tmp_path):
    reports = ring(rounds=30, warmup=5, log_dir=tmp_path)
    sim = reports['sim']
    assert sim['rounds'] == 30 and sim['mismatched'] == 0 and sim['measured'] == 25
    assert sim['rounds_per_s'] == pytest.approx(25 / sim['seconds'])
    assert reports['ident']['answered'] == 30       # every state answered once
    assert reports['controller']['answered'] == 30  # every (state, snapshot) pair once


def test_receive_rate_of_a_bag_with_known_log_times(tmp_path):
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState
    from sernn_experiment.bag_writer import BagWriter
    data = serialize_message(JointState())
    with BagWriter(tmp_path / 'bag') as bag:
        bag.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
        bag.add_topic('/clock', 'sensor_msgs/msg/JointState')
        for k in range(11):         # 11 messages over 0.4 s: 25 per second
            bag.write('/joint_states', data, 10**9 + k * 40_000_000)
            bag.write('/clock', data, 10**9 + k * 1_000_000)
    n, rate = receive_rate(tmp_path / 'bag')
    assert n == 11 and rate == pytest.approx(25.0)


def test_table_ratio_is_the_medians_ratio():
    rows = [{'ring_rounds_per_s': r, 'lockstep_samples_per_s': s,
             'in_process_samples_per_s': 1000.0} for r, s in ((400, 100), (500, 300), (800, 200))]
    last = table(rows).splitlines()[-1]
    assert last.startswith(f'recorded lockstep / bare ring: {200 / 500:.3f}')
    assert f'{np.float64(300 / 500):.3f}' in last


def test_one_table_per_executor_each_with_its_own_medians():
    rows = [{'executor': e, 'ring_rounds_per_s': r, 'lockstep_samples_per_s': s,
             'in_process_samples_per_s': 1000.0}
            for e, r, s in (('events', 900, 450), ('single_threaded', 300, 60),
                            ('events', 1000, 600), ('single_threaded', 400, 100))]
    text = table(rows)
    ratios = [line for line in text.splitlines() if line.startswith('recorded lockstep /')]
    assert 'loop, executor events' in text and 'loop, executor single_threaded' in text
    # events: medians 950 and 525; single_threaded: 350 and 80
    assert ratios[0].startswith(f'recorded lockstep / bare ring: {525 / 950:.3f}')
    assert ratios[1].startswith(f'recorded lockstep / bare ring: {80 / 350:.3f}')
