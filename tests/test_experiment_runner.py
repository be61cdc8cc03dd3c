"""The experiment runner end to end: bag contents, determinism, replay, report.

Two recorded runs of the same scenario and seed (3 node processes + the
recorder over DDS, lockstep) must carry identical payloads on the data
topics; replaying a run's /joint_states (and reference) into a fresh
``sernn_ident`` must reproduce the recorded weight snapshots exactly; and
``report`` must recompute the run's metrics from the bag alone, equal to the
metrics' definitions evaluated here on the messages decoded by ``mcap_ros2``.
"""

import json
import os

import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from std_msgs.msg import Float64MultiArray

from ros_harness import wait_for
from sernn_experiment.bag_reader import read_messages
from sernn_experiment.experiment_report import report_from_bag
from sernn_experiment.runner import run_experiment
from sernn_experiment.scenario import load_scenario
from sernn_node_common.command import command_header
from sernn_node_common.weight_snapshot import decode_snapshot

REPEAT = int(os.environ.get('SERNN_TEST_REPEAT', '1'))
DETERMINISTIC_TOPICS = ('/joint_states', '/sernn/weights', '/effort_controller/commands')


@pytest.fixture(scope='module')
def two_runs(tmp_path_factory):
    """The 7.4.2 scenario, 1.5 s, seed 11, run twice by the runner."""
    scenario = load_scenario('thesis_7_4_2').with_changes(duration=1.5, seed=11)
    base = tmp_path_factory.mktemp('runs')
    summaries = [run_experiment(scenario, base / name) for name in ('first', 'second')]
    return scenario, [base / 'first', base / 'second'], summaries


def sample_stamp(topic, msg):
    """The sample a message belongs to: its header stamp, or for a command the stamp it
    answers, for a snapshot the stamp it was taken at."""
    if topic == '/effort_controller/commands':
        return command_header(msg)[0]
    if topic == '/sernn/weights':
        return decode_snapshot(msg).stamp_ns
    return msg.header.stamp.sec * 10 ** 9 + msg.header.stamp.nanosec


def first_per_sample(bag, topic):
    """``[(stamp, message)]``: the first message of ``topic`` for each sample, in order.

    (Under load the sim resends a state whose command is late, the controller
    resends that command and the identifier its snapshot: a protocol repeat, not a
    new sample.  Every repeat is recorded; equal runs need not repeat alike.)
    """
    seen, first = set(), []
    for record in read_messages(bag, topics=[topic]):
        stamp = sample_stamp(topic, record.message)
        if stamp not in seen:
            seen.add(stamp)
            first.append((stamp, record))
    return first


def payloads(bag, topic):
    """The raw payloads of the first message per sample."""
    return [(stamp, record.data) for stamp, record in first_per_sample(bag, topic)]


def test_every_published_message_is_recorded(two_runs):
    _, paths, summaries = two_runs
    for summary in summaries:
        messages = summary['messages']
        assert set(messages) >= set(DETERMINISTIC_TOPICS) | {'/puma/ground_truth', '/clock'}
        for topic, row in messages.items():
            assert row.get('published') == row['recorded'], (topic, row)
    # 150 samples: states 0..150, one command per state (and any resends beside)
    for path in paths:
        for topic in ('/joint_states', '/effort_controller/commands', '/sernn/weights'):
            stamps = [stamp for stamp, _ in first_per_sample(path / 'bag', topic)]
            assert stamps == [i * 10_000_000 for i in range(151)], topic


def test_a_short_closed_loop_run_tracks_the_reference(two_runs):
    """Three processes over DDS, 1.5 s of 7.4.2 (noise 0.01): within 0.03 rad after 0.5 s."""
    _, _, summaries = two_runs
    metrics = summaries[0]['metrics']
    assert not metrics['diverged']
    assert metrics['rms_true_position'] < 0.03
    assert metrics['rms_estimated_position'] < 0.03
    assert max(metrics['per_joint']['max_true_position_error']) < 0.15


@pytest.mark.parametrize('topic', DETERMINISTIC_TOPICS)
def test_same_scenario_and_seed_give_identical_payloads(two_runs, topic):
    _, (first, second), _ = two_runs
    a, b = payloads(first / 'bag', topic), payloads(second / 'bag', topic)
    assert len(a) > 100
    assert a == b


def decoded(bag, topic):
    """``topic``'s messages in the bag, decoded by ``mcap_ros2`` (not this repository's reader)."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    (path,) = bag.glob('*.mcap')
    with open(path, 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        return [m for _, _, _, m in reader.iter_decoded_messages(topics=[topic])]


def independent_metrics(bag, settle_time=0.5):
    """Metrics of the module docstring of ``sernn_experiment.metrics``, by hand from the bag.

    Samples are joined on the header stamps of /puma/ground_truth (q),
    /loq_controller/reference (q_d) and /loq_controller/state_estimate (Y);
    the torque of sample n is the first /effort_controller/commands message that
    answers stamp n (a resend repeats it).
    """
    def by_stamp(topic):
        return {m.header.stamp.sec * 10 ** 9 + m.header.stamp.nanosec: m
                for m in decoded(bag, topic)}

    truth, reference = by_stamp('/puma/ground_truth'), by_stamp('/loq_controller/reference')
    estimate = by_stamp('/loq_controller/state_estimate')
    t0 = min(truth)
    stamps = sorted(set(truth) & set(reference) & set(estimate))
    q = np.array([truth[s].position for s in stamps])
    q_d = np.array([reference[s].position for s in stamps])
    Y = np.array([estimate[s].position for s in stamps])
    commands = {}
    for m in decoded(bag, '/effort_controller/commands'):
        commands.setdefault(command_header(m)[0], m)
    u = np.array([commands[s].data for s in stamps])
    after = (np.array(stamps) - t0) / 1e9 >= settle_time

    def rms(x):
        return float(np.sqrt(np.mean(np.square(x))))

    return {
        'samples': len(stamps),
        'rms_true_position': rms((q - q_d)[after]),
        'rms_estimated_position': rms((Y - q_d)[after]),
        'dead_reckoning_floor': rms((Y - q)[after]),
        'torque_rms': rms(u),
        'max_true_position_error': float(np.abs(q - q_d)[after].max()),
        'per_joint_rms_true_position': np.sqrt(np.mean((q - q_d)[after] ** 2, axis=0)),
        'per_joint_max_true_position_error': np.abs(q - q_d).max(axis=0),
        # smoothness (sernn_experiment.smoothness): per-sample change after settle_time
        'per_joint_du_rms': np.sqrt(np.mean(np.diff(u[after], axis=0) ** 2, axis=0)),
    }


def test_report_from_the_bag_alone_recomputes_the_metrics(two_runs, tmp_path):
    _, (first, _), summaries = two_runs
    again = report_from_bag(first / 'bag', tmp_path)
    # (as JSON text: NaN, e.g. no payload event in 1.5 s, equals itself there)
    assert json.dumps(again['metrics']) == json.dumps(summaries[0]['metrics'])
    # and the numbers are the metrics' definitions, computed here from the decoded messages
    metrics, expected = again['metrics'], independent_metrics(first / 'bag')
    assert metrics['samples'] == expected['samples'] == 151
    for name in ('rms_true_position', 'rms_estimated_position', 'dead_reckoning_floor',
                 'torque_rms', 'max_true_position_error'):
        assert metrics[name] == pytest.approx(expected[name], rel=1e-12, abs=1e-15), name
    per_joint = metrics['per_joint']
    np.testing.assert_allclose(per_joint['rms_true_position'],
                               expected['per_joint_rms_true_position'], rtol=1e-12)
    np.testing.assert_allclose(per_joint['max_true_position_error'],
                               expected['per_joint_max_true_position_error'], rtol=1e-12)
    np.testing.assert_allclose(per_joint['du_rms'], expected['per_joint_du_rms'], rtol=1e-12)
    assert (tmp_path / 'report.md').exists()
    assert {p.name for p in (tmp_path / 'plots').iterdir()} >= {
        'tracking.png', 'errors.png', 'torque_and_identification.png',
        'forgetting_and_covariance.png'}
    written = json.loads((first / 'summary.json').read_text())
    assert written['scenario']['seed'] == 11 and written['versions']['numpy']


@pytest.mark.parametrize('repeat', range(REPEAT))
def test_replay_into_a_fresh_identifier_reproduces_its_snapshots(two_runs, launch, test_node,
                                                                 repeat):
    """(``SERNN_TEST_REPEAT`` replays of the same recording: issue 10's replay count.)"""
    _, (first, _), _ = two_runs
    recorded = [data for _, data in payloads(first / 'bag', '/sernn/weights')]
    weights = test_node.collect('/sernn/weights', Float64MultiArray, depth=5000, raw=True)
    launch('sernn_ident', 'sernn_ident', params_file=first / 'params' / 'sernn_ident.yaml')
    test_node.wait_for_match(weights, timeout=30.0)     # no snapshot may be lost to us
    player = launch('sernn_experiment', 'sernn_replay',
                    args=[str(first / 'bag'), '--lockstep', '--wait-for-subscribers', '30',
                          '--topics', '/joint_states', '/loq_controller/reference', '/clock'])
    assert player.wait(timeout=120) == 0

    def replayed():
        seen, first_per_stamp = set(), []
        for data in list(weights.messages):
            stamp = decode_snapshot(deserialize_message(data, Float64MultiArray)).stamp_ns
            if stamp not in seen:
                seen.add(stamp)
                first_per_stamp.append(data)
        return first_per_stamp

    wait_for(lambda: len(replayed()) >= len(recorded), timeout=60.0,
             what=f'{len(recorded)} snapshots from the replayed identifier')
    assert replayed() == recorded
