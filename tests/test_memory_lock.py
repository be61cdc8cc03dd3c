"""sernn_node_common.memory_lock: SERNN_LOCK_MEMORY locks a node process's pages (spin_node)."""

import os
import subprocess
import sys

import pytest

from sernn_node_common.memory_lock import LOCK_ENV, lock_requested

#: A node that reports its locked memory (VmLck of /proc/self/status, kB) from its
#: first timer callback, i.e. after spin_node built it, then ends with exit code 0.
PROBE = '''
import sys
import rclpy.task
from rclpy.node import Node
from sernn_node_common.lifecycle import spin_node

class Probe(Node):
    def __init__(self):
        super().__init__('lock_probe')
        self.done = rclpy.task.Future()
        self.create_timer(0.01, self.report)

    def report(self):
        if not self.done.done():
            status = open('/proc/self/status').read()
            print('VmLck', status.split('VmLck:')[1].split()[0], flush=True)
            self.done.set_result(0)

sys.exit(spin_node(Probe, 'lock_probe'))
'''


def test_lock_requested_reads_the_environment(monkeypatch):
    monkeypatch.delenv(LOCK_ENV, raising=False)
    assert lock_requested() is False
    for value, expected in (('0', False), ('1', True), ('', False)):
        monkeypatch.setenv(LOCK_ENV, value)
        assert lock_requested() is expected
    monkeypatch.setenv(LOCK_ENV, 'yes')
    with pytest.raises(ValueError, match='SERNN_LOCK_MEMORY'):
        lock_requested()


def _probe(value, ros_domain):
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_DOMAIN_ID=str(ros_domain))
    env[LOCK_ENV] = value
    return subprocess.run([sys.executable, '-c', PROBE], env=env, capture_output=True,
                          text=True, timeout=60)


def test_a_node_locks_its_memory_only_when_asked(ros_domain):
    unlocked = _probe('0', ros_domain)
    assert unlocked.returncode == 0, unlocked.stderr
    assert 'VmLck 0' in unlocked.stdout
    locked = _probe('1', ros_domain)
    assert locked.returncode == 0, locked.stderr
    kilobytes = int(locked.stdout.split('VmLck')[1].split()[0])
    if kilobytes == 0:
        # no CAP_IPC_LOCK and a small ulimit -l: said once, and the node runs
        assert 'running unlocked' in locked.stderr
    else:
        assert kilobytes > 10_000        # rclpy, numpy and the RMW are resident


def test_a_bad_value_stops_the_node_with_a_message(ros_domain):
    bad = _probe('yes', ros_domain)
    assert bad.returncode == 2
    assert "SERNN_LOCK_MEMORY = 'yes' is not allowed" in bad.stderr
    assert 'Traceback' not in bad.stderr


def test_the_runner_locks_a_realtime_runs_processes_unless_told_otherwise():
    from sernn_experiment.runner import node_environment
    from sernn_experiment.scenario import load_scenario
    realtime, lockstep = load_scenario('thesis_7_4_2_realtime'), load_scenario('thesis_7_4_2')
    env = node_environment(realtime, 42, environ={})
    assert (env[LOCK_ENV], env['ROS_DOMAIN_ID'], env['ROS_AUTOMATIC_DISCOVERY_RANGE']) == \
        ('1', '42', 'LOCALHOST')
    assert LOCK_ENV not in node_environment(lockstep, 42, environ={})
    assert node_environment(realtime, 42, environ={LOCK_ENV: '0'})[LOCK_ENV] == '0'
