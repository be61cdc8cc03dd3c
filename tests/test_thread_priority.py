"""sernn_node_common.thread_priority: SERNN_THREAD_PRIORITY makes a node process SCHED_FIFO.

Every thread of the node (the middleware's, created by ``rclpy.init`` and the
node, included) must run at the priority, or the loop still waits behind a CPU
hog where DDS hands it its messages.
"""

import os
import subprocess
import sys

import pytest

from sernn_node_common.thread_priority import PRIORITY_ENV, requested_priority

#: A node that reports the scheduling policy and priority of each of its threads from
#: its first timer callback (after spin_node built it), then ends with exit code 0.
PROBE = '''
import os, sys
import rclpy.task
from rclpy.node import Node
from sernn_node_common.lifecycle import spin_node

class Probe(Node):
    def __init__(self):
        super().__init__('priority_probe')
        self.done = rclpy.task.Future()
        self.create_timer(0.01, self.report)

    def report(self):
        if not self.done.done():
            threads = [int(t) for t in os.listdir('/proc/self/task')]
            print('THREADS', len(threads), 'POLICIES', sorted(
                {(os.sched_getscheduler(t), os.sched_getparam(t).sched_priority)
                 for t in threads}), flush=True)
            self.done.set_result(0)

sys.exit(spin_node(Probe, 'priority_probe'))
'''


def test_requested_priority_reads_the_environment(monkeypatch):
    monkeypatch.delenv(PRIORITY_ENV, raising=False)
    assert requested_priority() == 0
    for value, expected in (('0', 0), ('', 0), ('50', 50), ('99', 99)):
        monkeypatch.setenv(PRIORITY_ENV, value)
        assert requested_priority() == expected
    for bad in ('100', '-1', 'high', '5.5'):
        monkeypatch.setenv(PRIORITY_ENV, bad)
        with pytest.raises(ValueError, match=PRIORITY_ENV):
            requested_priority()


def _probe(value, ros_domain):
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_DOMAIN_ID=str(ros_domain))
    env[PRIORITY_ENV] = value
    return subprocess.run([sys.executable, '-c', PROBE], env=env, capture_output=True,
                          text=True, timeout=60)


def _fifo_allowed():
    """Whether this machine lets a process of ours take SCHED_FIFO (root, ulimit -r)."""
    trial = subprocess.run([sys.executable, '-c', 'import os; os.sched_setscheduler(0, '
                            'os.SCHED_FIFO, os.sched_param(10))'], capture_output=True)
    return trial.returncode == 0


def test_every_thread_of_a_node_runs_at_the_priority_only_when_asked(ros_domain):
    normal = _probe('0', ros_domain)
    assert normal.returncode == 0, normal.stderr
    assert f'POLICIES [({os.SCHED_OTHER}, 0)]' in normal.stdout, normal.stdout
    fifo = _probe('10', ros_domain)
    assert fifo.returncode == 0, fifo.stderr
    threads = int(fifo.stdout.split('THREADS')[1].split()[0])
    if _fifo_allowed():
        # the middleware's threads too (Fast DDS starts several): one policy for all
        assert threads > 1 and f'POLICIES [({os.SCHED_FIFO}, 10)]' in fifo.stdout, fifo.stdout
    else:
        assert 'running at normal priority' in fifo.stderr
        assert f'POLICIES [({os.SCHED_OTHER}, 0)]' in fifo.stdout


def test_a_bad_value_stops_the_node_with_a_message(ros_domain):
    bad = _probe('high', ros_domain)
    assert bad.returncode == 2
    assert f"{PRIORITY_ENV} = 'high' is not allowed" in bad.stderr
    assert 'Traceback' not in bad.stderr


def test_the_runner_gives_a_realtime_runs_nodes_the_priority_unless_told_otherwise():
    from sernn_experiment.runner import node_environment
    from sernn_experiment.scenario import load_scenario
    realtime, lockstep = load_scenario('thesis_7_4_2_realtime'), load_scenario('thesis_7_4_2')
    assert node_environment(realtime, 42, environ={})[PRIORITY_ENV] == '50'
    assert PRIORITY_ENV not in node_environment(lockstep, 42, environ={})
    assert node_environment(realtime, 42, environ={PRIORITY_ENV: '0'})[PRIORITY_ENV] == '0'


def test_command_revision_auto_is_on_only_at_a_realtime_priority(launch, ros_domain):
    from ros_harness import wait_for
    expected = {'10': 'on' if _fifo_allowed() else 'off', '0': 'off'}
    nodes = {value: launch('loq_controller', 'loq_controller', env={PRIORITY_ENV: value},
                           params={'loop_mode': 'realtime'})
             for value in expected}
    for value, state in expected.items():
        line = f'command revision {state} (command_revision auto)'
        wait_for(lambda: line in nodes[value].output(), 60, interval=0.1,
                 what=f'"{line}" from the controller at priority {value}')
