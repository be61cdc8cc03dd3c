"""The recorder, the player and ``sernn-experiment run`` stop on SIGINT, a double SIGINT
and SIGTERM: exit 0, no traceback, and what they started is stopped too.

(``tests/test_node_signals.py`` does the same for the three nodes.)  Before:
``sernn_replay`` ended a SIGINT or SIGTERM with an RCLError traceback (rclpy's
handler shut the context down under its publishing loop), and a SIGTERM
killed ``sernn-experiment run`` alone, leaving its four processes running.
``SERNN_TEST_REPEAT`` repeats.
"""

import os
import signal
import subprocess
from pathlib import Path

import pytest
from sensor_msgs.msg import JointState

from ros_harness import REPO_ROOT, executable, ros_environment, wait_for
from test_bag_replay import make_bag

REPEAT = int(os.environ.get('SERNN_TEST_REPEAT', '1'))
SIGNALS = {'SIGINT': (signal.SIGINT,), 'double SIGINT': (signal.SIGINT, signal.SIGINT),
           'SIGTERM': (signal.SIGTERM,)}


def children(pid):
    """Pids of the live processes whose parent is ``pid`` (from /proc)."""
    found = []
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / 'stat').read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(')') + 2:].split()
        if int(fields[1]) == pid and fields[0] != 'Z':
            found.append(int(entry.name))
    return found


def alive(pid):
    try:
        stat = Path(f'/proc/{pid}/stat').read_text()
    except OSError:
        return False
    return stat[stat.rindex(')') + 2:].split()[0] != 'Z'


def stop_with(process, how):
    for sig in SIGNALS[how]:
        process.process.send_signal(sig)
    code = process.wait(timeout=60.0)
    output = process.output()
    assert code == 0, output
    assert 'Traceback' not in output and 'RCLError' not in output, output
    return output


@pytest.mark.parametrize('repeat', range(REPEAT))
@pytest.mark.parametrize('how', list(SIGNALS))
def test_recorder_stops_and_closes_its_bag(launch, test_node, tmp_path, how, repeat):
    publisher = test_node.publisher('/joint_states', JointState)
    recorder = launch('sernn_experiment', 'sernn_recorder',
                      args=['-o', tmp_path / 'bag', '--type',
                            '/joint_states=sensor_msgs/msg/JointState', '/joint_states'])
    test_node.wait_for_publisher_match(publisher, timeout=60.0)
    for k in range(5):
        publisher.publish(JointState(name=['a'], velocity=[float(k)]))
    output = stop_with(recorder, how)
    assert 'sernn_recorder: stopped' in output
    assert (tmp_path / 'bag' / 'metadata.yaml').exists()


@pytest.mark.parametrize('repeat', range(REPEAT))
@pytest.mark.parametrize('how', list(SIGNALS))
def test_player_stops_between_messages(launch, test_node, tmp_path, how, repeat):
    bag = tmp_path / 'bag'
    make_bag(bag, count=200, period_ns=10_000_000)      # 2 s of recorded time
    states = test_node.collect('/joint_states', JointState, depth=1000)
    player = launch('sernn_experiment', 'sernn_replay',
                    args=[bag, '--rate', '0.05', '--topics', '/joint_states',
                          '--wait-for-subscribers', '60'])
    states.wait_for_count(2, timeout=60.0, what='replayed states')
    output = stop_with(player, how)
    assert 'sernn_replay: stopped after' in output
    assert len(states) < 200, 'stopped before the end of the bag (40 s at rate 0.05)'


@pytest.mark.parametrize('repeat', range(REPEAT))
@pytest.mark.parametrize('how', list(SIGNALS))
def test_experiment_run_stops_every_process_it_started(ros_domain, tmp_path, how, repeat):
    log_path = tmp_path / 'runner.log'
    with open(log_path, 'wb') as log:
        runner = subprocess.Popen(
            [str(executable('sernn_experiment', 'sernn-experiment')), 'run', 'thesis_7_4_2',
             '--duration', '120', '--out', str(tmp_path / 'run')],
            stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            env=ros_environment(ros_domain), cwd=REPO_ROOT)
    started = []
    try:
        def output():
            return log_path.read_text(errors='replace')
        wait_for(lambda: '[experiment] nodes started' in output() or runner.poll() is not None,
                 timeout=120.0, what='the experiment to start its nodes')
        assert runner.poll() is None, output()
        started = children(runner.pid)
        assert len(started) == 4, (started, output())     # recorder, 2 nodes, sim
        for sig in SIGNALS[how]:
            runner.send_signal(sig)
        code = runner.wait(timeout=120.0)
        assert code == 0, output()
        assert 'Traceback' not in output() and 'RCLError' not in output(), output()
        assert '[experiment] interrupted' in output()
        assert not [p for p in started if alive(p)], 'processes of the run still running'
        assert not (tmp_path / 'run' / 'summary.json').exists()
        assert (tmp_path / 'run' / 'bag' / 'metadata.yaml').exists()
    finally:
        for pid in [runner.pid] + started:
            if alive(pid):
                os.kill(pid, signal.SIGKILL)
        runner.wait(timeout=10.0)
