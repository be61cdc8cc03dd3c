"""Bags of a loop recorded under a namespace: ``report``, ``info`` and ``replay`` read them.

The bags are synthetic (the project's bag writer): one loop's topics with
seeded random samples, written under the root, under ``/arm1``, or two loops
(``/arm1``, ``/arm2``) in one bag.
"""

import json
from pathlib import Path
import sys

import numpy as np
import pytest

PACKAGE_DIR = Path(__file__).resolve().parents[1] / 'ros_ws' / 'src' / 'sernn_experiment'
sys.path.insert(0, str(PACKAGE_DIR))

from sernn_experiment.bag_namespace import (choose_namespace, loop_namespaces,  # noqa: E402
                                            normalize_namespace)
from sernn_experiment.bag_reader import read_messages  # noqa: E402
from sernn_experiment.bag_writer import write_to  # noqa: E402

T0 = 1_765_000_000_000_000_000  # ns
TS = 10_000_000                 # ns, the sample time
K = 120                         # samples


def loop_rows(namespace, seed):
    """The rows of one loop's topics under ``namespace`` ('' for the root)."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from puma_sim.config import arm_of
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    P = len(arm_of({}).effort_limit)
    rng = np.random.default_rng(seed)
    rows = []

    def state(stamp, **fields):
        msg = JointState(**{k: [float(x) for x in v] for k, v in fields.items()})
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, 1_000_000_000)
        return serialize_message(msg)

    for k in range(K):
        stamp = T0 + k * TS
        q, qd, q_d, qd_d, Y = (rng.normal(size=P) for _ in range(5))
        u = rng.uniform(-20, 20, size=P)
        for offset, (relative, data) in enumerate((
                ('puma/ground_truth', state(stamp, position=q, velocity=qd)),
                ('joint_states', state(stamp, position=q, velocity=qd + 0.01, effort=u)),
                ('loq_controller/reference', state(stamp, position=q_d, velocity=qd_d)),
                ('loq_controller/state_estimate', state(stamp, position=Y, effort=u)))):
            rows.append((f'{namespace}/{relative}', 'sensor_msgs/msg/JointState', data,
                         stamp + offset, stamp))
        if k % 20 == 0:                         # absolute in every namespace
            rows.append(('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray',
                         serialize_message(DiagnosticArray(
                             status=[DiagnosticStatus(name=f'{namespace}/sim')])),
                         stamp + 9, stamp))
    return rows


@pytest.fixture(scope='module')
def bags(tmp_path_factory):
    folder = tmp_path_factory.mktemp('namespace_bags')
    paths = {}
    for name, rows in (('root', loop_rows('', 1)), ('root2', loop_rows('', 2)),
                       ('arm1', loop_rows('/arm1', 1)),
                       ('two', sorted(loop_rows('/arm1', 1) + loop_rows('/arm2', 2),
                                      key=lambda r: r[3]))):
        write_to(folder / name, rows)
        paths[name] = folder / name
    return paths


def report(bag, out, namespace=None):
    from sernn_experiment.experiment_report import report_from_bag
    return report_from_bag(bag, out, namespace=namespace)


def same(a, b):
    return json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def test_namespace_names_and_choice():
    assert normalize_namespace('arm1/') == '/arm1'
    assert normalize_namespace('') == normalize_namespace('/') == '/'
    for bad in ('/a//b', '/arm-1', '/1arm'):
        with pytest.raises(ValueError, match='not allowed'):
            normalize_namespace(bad)
    topics = ['/arm1/puma/ground_truth', '/puma/ground_truthx', '/diagnostics',
              '/a/b/puma/ground_truth']
    assert loop_namespaces(topics) == ['/a/b', '/arm1']
    assert choose_namespace(['/puma/ground_truth'], None) == ('/', False)
    assert choose_namespace(['/arm1/puma/ground_truth'], None) == ('/arm1', True)
    with pytest.raises(ValueError, match='expected one of /arm1$'):
        choose_namespace(['/arm1/puma/ground_truth'], '/arm2')


def test_report_of_a_namespaced_bag_has_the_numbers_of_the_root_bag(bags, tmp_path):
    root = report(bags['root'], tmp_path / 'root')
    arm1 = report(bags['arm1'], tmp_path / 'arm1')
    other = report(bags['root2'], tmp_path / 'root2')
    assert arm1['metrics']['samples'] == K
    assert not same(root['metrics'], other['metrics'])     # the seeds give other numbers
    assert same(arm1['metrics'], root['metrics'])
    assert arm1['bag']['namespace'] == '/arm1' and arm1['bag']['namespace_detected']
    assert root['bag']['namespace'] == '/' and not root['bag']['namespace_detected']
    assert arm1['messages']['/arm1/loq_controller/state_estimate']['recorded'] == K
    assert 'namespace `/arm1`' in (tmp_path / 'arm1' / 'report.md').read_text()


def test_two_namespaces_need_the_option_and_it_picks_that_loop(bags, tmp_path, capsys):
    from sernn_experiment.cli import main
    status = main(['sernn-experiment', 'report', str(bags['two']), '--out',
                   str(tmp_path / 'none')])
    err = capsys.readouterr().err
    assert status == 2
    assert err.count('\n') == 1 and '(/arm1, /arm2)' in err and '--namespace' in err
    arm2 = report(bags['two'], tmp_path / 'arm2', namespace='/arm2')
    assert same(arm2['metrics'], report(bags['root2'], tmp_path / 'root2')['metrics'])
    assert not arm2['bag']['namespace_detected']
    status = main(['sernn-experiment', 'report', str(bags['two']), '--namespace', '/arm3',
                   '--out', str(tmp_path / 'arm3')])
    err = capsys.readouterr().err
    assert status == 2 and err.count('\n') == 1 and 'expected one of /arm1, /arm2' in err


def test_report_command_says_which_namespace_it_detected(bags, tmp_path, capsys):
    from sernn_experiment.cli import main
    assert main(['sernn-experiment', 'report', str(bags['arm1']), '--out',
                 str(tmp_path)]) == 0
    assert 'the loop of namespace /arm1' in capsys.readouterr().out
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert summary['bag']['namespace'] == '/arm1'


def test_info_lists_the_loops_and_filters_by_namespace(bags, capsys):
    import yaml
    from sernn_experiment.cli import main
    assert main(['sernn-experiment', 'info', str(bags['two'])]) == 0
    info = yaml.safe_load(capsys.readouterr().out)
    assert info['loop_namespaces'] == ['/arm1', '/arm2']
    assert len(info['topics']) == 9
    assert main(['sernn-experiment', 'info', str(bags['two']), '--namespace', 'arm2']) == 0
    topics = yaml.safe_load(capsys.readouterr().out)['topics']
    assert sorted(topics) == ['/arm2/joint_states', '/arm2/loq_controller/reference',
                              '/arm2/loq_controller/state_estimate',
                              '/arm2/puma/ground_truth', '/diagnostics']


def test_replay_of_one_loop_under_another_namespace(launch, test_node, bags):
    from sensor_msgs.msg import JointState
    from rosgraph_msgs.msg import Clock
    expected = [m.data for m in read_messages(bags['two'], topics=['/arm2/joint_states'],
                                              decode=False, log_time_order=True)]
    assert expected != [m.data for m in read_messages(
        bags['two'], topics=['/arm1/joint_states'], decode=False, log_time_order=True)]
    states = test_node.collect('/arm3/joint_states', JointState, depth=10_000, raw=True)
    clock = test_node.collect('/arm3/clock', Clock, depth=10_000)
    player = launch('sernn_experiment', 'sernn_replay',
                    args=[bags['two'], '--lockstep', '--namespace', '/arm2',
                          '--to-namespace', '/arm3', '--topics', '/arm2/joint_states',
                          '--wait-for-subscribers', '20'])
    states.wait_for_count(K, timeout=30, what='/arm3/joint_states messages')
    clock.wait_for_count(K, timeout=30, what='/arm3/clock messages')
    assert player.wait(timeout=20) == 0
    assert states.messages == expected
    assert len(clock.messages) == K         # one synthesized /arm3/clock per message
