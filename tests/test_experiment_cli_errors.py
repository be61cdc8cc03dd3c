"""Bad input to every ``sernn-experiment`` subcommand: one line, exit 2, nothing touched.

Table-driven: per case the command (run as the installed entry point, in a
working folder of its own), the expected exit status, one line on stderr
that names the culprit, no traceback, and a listing of the whole temporary
tree (sentinel files inside and outside the bags included) before and
after: an error case changes nothing at all; a case that succeeds changes
nothing outside its output folder. The bad bags are made here: random
bytes, an MCAP file cut in the middle of a record (from a bag written with
the project's bag writer), zeros inside a chunk, an empty folder, a
metadata.yaml that is not YAML, and metadata.yaml listing a (valid) bag
file outside the bag folder by an absolute path or by ``..``.
"""

import hashlib
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
import yaml

K = 80          # samples of the small experiment bag
STAMP_NS = 5_000_000


def _joint_state(k, position=(), velocity=(), effort=()):
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState
    msg = JointState()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k * STAMP_NS, 1_000_000_000)
    msg.position, msg.velocity, msg.effort = list(position), list(velocity), list(effort)
    return serialize_message(msg)


def write_experiment_bag(path):
    """The topics ``report`` reads, K samples of a 3-joint run (small chunks)."""
    from sernn_experiment.bag_writer import BagWriter
    rng = np.random.default_rng(5)
    topics = ('/puma/ground_truth', '/joint_states', '/loq_controller/state_estimate',
              '/loq_controller/reference')
    with BagWriter(path, chunk_size=2048) as bag:
        for topic in topics:
            bag.add_topic(topic, 'sensor_msgs/msg/JointState')
        for k in range(K):
            q, qd = rng.normal(0, 0.1, 3), rng.normal(0, 0.5, 3)
            t = 10**9 + k * STAMP_NS
            bag.write(topics[0], _joint_state(k, q, qd), t)
            bag.write(topics[1], _joint_state(k, (), qd + 0.01, [1.0] * 3), t)
            bag.write(topics[2], _joint_state(k, q + 0.001, (), rng.normal(0, 5, 3)), t)
            bag.write(topics[3], _joint_state(k, q * 0.9, qd * 0.9), t)


def scenario_text(**changes):
    """thesis_7_4_1 with ``changes`` (section: value, or 'section.key': value)."""
    from sernn_experiment.scenario import load_scenario
    d = load_scenario('thesis_7_4_1').to_dict()
    for key in ('Ts', 'q0', 'torque_limit', 'activation_a', 'activation_b', 'dither_seed',
                'n_joints'):
        d['controller'].pop(key, None)
    d['sim'].pop('noise_seed', None)
    for key, value in changes.items():
        section, _, sub = key.partition('.')
        if sub:
            d[section][sub] = value
        else:
            d[section] = value
    return yaml.safe_dump(d)


@pytest.fixture(scope='module')
def root(tmp_path_factory):
    """The inputs: bags good and bad, scenarios, a user's folder, sentinels."""
    root = tmp_path_factory.mktemp('cli_errors')
    (root / 'cwd').mkdir()                                   # each command runs here
    (root / 'sentinel').mkdir()
    (root / 'sentinel' / 'notes.txt').write_text('the user\'s file\n')
    write_experiment_bag(root / 'good')
    mcap = (root / 'good' / 'good_0.mcap').read_bytes()
    shutil.copy(root / 'good' / 'good_0.mcap', root / 'sentinel' / 'outside.mcap')
    # a killed recorder's file: no summary, no metadata.yaml, ends inside a record
    (root / 'truncated').mkdir()
    (root / 'truncated' / 'truncated_0.mcap').write_bytes(mcap[:int(len(mcap) * 0.6) + 3])
    (root / 'random.mcap').write_bytes(np.random.default_rng(1).bytes(4096))
    middle = len(mcap) // 2                                  # zeros inside a chunk
    (root / 'corrupt.mcap').write_bytes(mcap[:middle] + bytes(1500) + mcap[middle + 1500:])
    (root / 'random_dir').mkdir()
    (root / 'random_dir' / 'random_dir_0.mcap').write_bytes(np.random.default_rng(2).bytes(4096))
    (root / 'empty').mkdir()
    (root / 'bad_yaml').mkdir()
    shutil.copy(root / 'good' / 'good_0.mcap', root / 'bad_yaml' / 'bad_yaml_0.mcap')
    (root / 'bad_yaml' / 'metadata.yaml').write_text('rosbag2_bagfile_information: [open\n')
    metadata = yaml.safe_load((root / 'good' / 'metadata.yaml').read_text())
    for name, listed in (('absolute', str(root / 'sentinel' / 'outside.mcap')),
                         ('dotdot', '../sentinel/outside.mcap')):
        (root / name).mkdir()
        info = metadata['rosbag2_bagfile_information']
        info['relative_file_paths'] = [listed]
        info['files'][0]['path'] = listed
        (root / name / 'metadata.yaml').write_text(yaml.safe_dump(metadata))
    (root / 'not_ours').mkdir()                              # a user's folder, no marker
    (root / 'not_ours' / 'thesis.tex').write_text('do not delete\n')
    (root / 'existing').mkdir()
    (root / 'existing' / 'keep.txt').write_text('keep\n')
    (root / 'a_file').write_text('a file, not a folder\n')
    (root / 'user_summary').mkdir()                          # not ours: never overwritten
    (root / 'user_summary' / 'summary.json').write_text('{"my": "results"}\n')
    (root / 'user_report').mkdir()
    (root / 'user_report' / 'report.md').write_text('# my report\n')
    scenarios = {
        'bad_duration': scenario_text(duration='fast'),
        'bad_section': scenario_text(sim=5),
        'unknown_key': scenario_text(durations=3),
        'sim_key': scenario_text(**{'sim.velocity_noise_variances': 0.1}),
        'controller_type': scenario_text(**{'controller.pd_kp': 'high'}),
        'derived_key': scenario_text(**{'controller.Ts': 0.01}),
        'preset': scenario_text(**{'identifier.preset': 'no_such_preset'}),
        'scale': scenario_text(**{'identifier.initial_weights_scale': 'big'}),
        'escape_name': scenario_text(name='../../escape'),
        'absolute_name': scenario_text(name=str(root / 'sentinel' / 'abs')),
        'not_yaml': 'name: x\nsim: [\n',
        'a_list': '- 1\n- 2\n',
    }
    ref = yaml.safe_load(scenario_text())['reference']
    ref['joints'][1]['amplitude'] = 'wide'
    scenarios['reference'] = scenario_text(reference=ref)
    (root / 'scenarios').mkdir()
    for name, text in scenarios.items():
        (root / 'scenarios' / f'{name}.yaml').write_text(text)
    return root


def tree(root):
    """{relative path: (kind, size, sha1)} of everything under ``root``."""
    listing = {}
    for folder, dirs, files in os.walk(root):
        for name in dirs + files:
            path = os.path.join(folder, name)
            rel = os.path.relpath(path, root)
            if os.path.isdir(path) and not os.path.islink(path):
                listing[rel] = ('dir', 0, '')
            else:
                data = open(path, 'rb').read()
                listing[rel] = ('file', len(data), hashlib.sha1(data).hexdigest())
    return listing


def command():
    exe = shutil.which('sernn-experiment')
    return [exe] if exe else [sys.executable, '-m', 'sernn_experiment.cli']


def run_cli(root, args, env):
    args = [str(a).replace('ROOT', str(root)) for a in args]
    result = subprocess.run(command() + args, cwd=root / 'cwd', env=env, capture_output=True,
                            text=True, timeout=120)
    return result.returncode, result.stdout, result.stderr


@pytest.fixture
def env(ros_domain):
    return dict(os.environ, ROS_DOMAIN_ID=str(ros_domain),
                ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')


S = 'ROOT/scenarios/'
#: (case, arguments, exit status, texts the stderr line must contain)
CASES = [
    ('scenario: duration not a number', ['run', S + 'bad_duration.yaml'], 2,
     ['bad_duration.yaml', "duration='fast'", 'number > 0']),
    ('scenario: section not a mapping', ['run', S + 'bad_section.yaml'], 2,
     ['bad_section.yaml', 'sim=5', 'mapping']),
    ('scenario: unknown top-level key', ['run', S + 'unknown_key.yaml'], 2,
     ['unknown_key.yaml', 'durations', 'reference']),
    ('scenario: unknown sim key', ['run', S + 'sim_key.yaml'], 2,
     ['sim_key.yaml', 'sim:', 'velocity_noise_variances', 'velocity_noise_variance']),
    ('scenario: controller value type', ['run', S + 'controller_type.yaml'], 2,
     ['controller_type.yaml', "'pd_kp' = 'high'", 'finite numbers']),
    ('scenario: derived controller key', ['run', S + 'derived_key.yaml'], 2,
     ['derived_key.yaml', 'controller.Ts', 'derived']),
    ('scenario: missing identifier preset', ['run', S + 'preset.yaml'], 2,
     ['preset.yaml', "identifier.preset='no_such_preset'", 'thesis_proposed']),
    ('scenario: identifier number', ['run', S + 'scale.yaml'], 2,
     ['scale.yaml', "initial_weights_scale='big'", 'number > 0']),
    ('scenario: reference joint value', ['run', S + 'reference.yaml'], 2,
     ['reference.yaml', 'reference.joints[1]', "'wide'"]),
    ('scenario: not YAML', ['run', S + 'not_yaml.yaml'], 2,
     ['not_yaml.yaml', 'not valid YAML', 'line 3']),
    ('scenario: not a mapping', ['run', S + 'a_list.yaml'], 2,
     ['a_list.yaml', 'expected a mapping']),
    ('scenario: no such scenario', ['run', 'no_such_scenario'], 2,
     ["'no_such_scenario' not found", 'thesis_7_4_1']),
    ('scenario: name with ../', ['run', S + 'escape_name.yaml'], 2,
     ['escape_name.yaml', "name='../../escape'", 'plain name']),
    ('scenario: absolute name', ['run', S + 'absolute_name.yaml'], 2,
     ['absolute_name.yaml', 'sentinel/abs', 'plain name']),
    ('run --duration -1', ['run', 'thesis_7_4_1', '--duration', '-1'], 2,
     ['--duration', "'-1'", 'number > 0']),
    ('run --duration nan', ['run', 'thesis_7_4_1', '--duration', 'nan'], 2,
     ['--duration', "'nan'", 'number > 0']),
    ('run --seed -3', ['run', 'thesis_7_4_1', '--seed', '-3'], 2,
     ['--seed', "'-3'", 'integer >= 0']),
    ('run --force on a user folder', ['run', 'thesis_7_4_1', '--out', 'ROOT/not_ours',
                                      '--force'], 2,
     ['not_ours', '.sernn-experiment-run', '--force replaces only']),
    ('run into a non-empty folder', ['run', 'thesis_7_4_1', '--out', 'ROOT/existing'], 2,
     ['existing', 'not empty', '--force']),
    ('run --out a file', ['run', 'thesis_7_4_1', '--out', 'ROOT/a_file'], 2,
     ['a_file', 'not a folder']),
    ('info: random bytes', ['info', 'ROOT/random.mcap'], 2,
     ['random.mcap', 'not a readable MCAP file', 'magic']),
    ('info: folder of random bytes', ['info', 'ROOT/random_dir'], 2,
     ['random_dir_0.mcap', 'not a readable MCAP file']),
    ('info: corrupt chunk', ['info', 'ROOT/corrupt.mcap'], 2,
     ['corrupt.mcap', 'not a readable MCAP file', 'corrupt data']),
    ('report: corrupt chunk', ['report', 'ROOT/corrupt.mcap', '--out', 'ROOT/out'], 2,
     ['corrupt.mcap', 'corrupt data']),
    ('info: missing path', ['info', 'ROOT/no_such_bag'], 2,
     ['no_such_bag', 'no such file or folder']),
    ('info: empty folder', ['info', 'ROOT/empty'], 2, ['empty', 'no .mcap file']),
    ('info: metadata.yaml not YAML', ['info', 'ROOT/bad_yaml'], 2,
     ['bad_yaml/metadata.yaml', 'not valid YAML', 'line 2']),
    ('info: metadata lists an absolute path', ['info', 'ROOT/absolute'], 2,
     ['absolute', 'sentinel/outside.mcap', 'outside the bag folder']),
    ('info: metadata lists ../', ['info', 'ROOT/dotdot'], 2,
     ['dotdot', "'../sentinel/outside.mcap'", 'outside the bag folder']),
    ('report: random bytes', ['report', 'ROOT/random.mcap', '--out', 'ROOT/out'], 2,
     ['random.mcap', 'not a readable MCAP file']),
    ('report: missing path', ['report', 'ROOT/no_such_bag', '--out', 'ROOT/out'], 2,
     ['no_such_bag', 'no such file or folder']),
    ('report: empty folder', ['report', 'ROOT/empty', '--out', 'ROOT/out'], 2,
     ['empty', 'no .mcap file']),
    ('report: metadata.yaml not YAML', ['report', 'ROOT/bad_yaml', '--out', 'ROOT/out'], 2,
     ['bad_yaml/metadata.yaml', 'not valid YAML']),
    ('report: metadata lists an absolute path',
     ['report', 'ROOT/absolute', '--out', 'ROOT/out'], 2,
     ['absolute', 'outside the bag folder']),
    ('report: --out a file', ['report', 'ROOT/good', '--out', 'ROOT/a_file'], 2,
     ['a_file', 'not a folder']),
    ('report over a summary.json not ours',
     ['report', 'ROOT/good', '--out', 'ROOT/user_summary'], 2,
     ['user_summary/summary.json', 'not a summary of sernn-experiment', 'not overwritten']),
    ('report over a report.md not ours', ['report', 'ROOT/good', '--out', 'ROOT/user_report'],
     2, ['user_report', 'report.md', 'not overwritten']),
    ('replay --rate 0', ['replay', 'ROOT/good', '--rate', '0'], 2,
     ['--rate', "'0'", 'number > 0']),
    ('replay: random bytes', ['replay', 'ROOT/random.mcap'], 2,
     ['random.mcap', 'not a readable MCAP file']),
    ('replay: missing path', ['replay', 'ROOT/no_such_bag'], 2,
     ['no_such_bag', 'no such file or folder']),
    ('replay: empty folder', ['replay', 'ROOT/empty'], 2, ['empty', 'no .mcap file']),
    ('replay: metadata.yaml not YAML', ['replay', 'ROOT/bad_yaml'], 2,
     ['bad_yaml/metadata.yaml', 'not valid YAML']),
    ('replay: topic not in the bag', ['replay', 'ROOT/good', '--topics', '/nope'], 2,
     ['/nope', 'not in the bag', '/puma/ground_truth']),
    ('recover into an existing folder', ['recover', 'ROOT/truncated', 'ROOT/existing'], 2,
     ['existing', 'exists', 'new folder']),
    ('recover: random bytes', ['recover', 'ROOT/random.mcap', 'ROOT/out'], 2,
     ['random.mcap', 'not a readable MCAP file']),
    ('recover: one argument', ['recover', 'ROOT/truncated'], 2, ['BAG NEW_BAG_DIR']),
    ('record into a non-empty folder', ['record', '-o', 'ROOT/existing', '/joint_states'], 2,
     ['existing', 'not empty']),
    ('record without topics', ['record', '-o', 'ROOT/out'], 2, ['required', 'topics']),
    ('report without a bag', ['report'], 2, ['required', 'bag']),
    ('unknown command', ['frobnicate'], 2, ["'frobnicate'", 'report']),
    ('sweep --seeds -1', ['sweep', '--seeds', '-1', '--out', 'ROOT/sweep_out'], 2,
     ['--seeds', "'-1'", 'integer >= 1']),
    ('sweep --duration 0', ['sweep', '--duration', '0', '--out', 'ROOT/sweep_out'], 2,
     ['--duration', "'0'", 'number > 0']),
    ('sweep: unknown option', ['sweep', '--bogus'], 2, ['--bogus', 'sernn-experiment sweep']),
]


@pytest.mark.parametrize('case, args, status, names', CASES, ids=[c[0] for c in CASES])
def test_bad_input_gives_one_line_and_exit_2_and_touches_nothing(root, env, case, args,
                                                                 status, names):
    before = tree(root)
    code, _, err = run_cli(root, args, env)
    lines = err.strip().splitlines()
    assert code == status, err
    assert len(lines) == 1, err
    assert 'Traceback' not in err
    for text in names:
        assert text.replace('ROOT', str(root)) in lines[0], (text, lines[0])
    assert tree(root) == before


def test_debug_shows_the_traceback(root, env):
    code, _, err = run_cli(root, ['--debug', 'info', 'ROOT/random.mcap'], env)
    assert code != 0 and 'Traceback' in err and 'BagError' in err


def changed_folders(before, after):
    """Top-level folders under which a path was added, removed or changed."""
    return {k.split(os.sep)[0] for k in set(before) | set(after)
            if before.get(k) != after.get(k)}


def strict_load(path):
    def refuse(constant):
        raise ValueError(f'{path}: {constant} is not JSON')
    return json.loads(path.read_text(), parse_constant=refuse)


def both_topic_stamps(bag):
    """Stamps present on /puma/ground_truth and /loq_controller/state_estimate."""
    from sernn_experiment.bag_reader import read_messages
    stamps = {}
    for m in read_messages(bag):
        s = m.message.header.stamp
        stamps.setdefault(m.topic, set()).add(s.sec * 10**9 + s.nanosec)
    return stamps['/puma/ground_truth'] & stamps['/loq_controller/state_estimate']


def test_truncated_and_recovered_bags_are_read_and_reported(root, env):
    """info, report and recover on a cut file; writes only into the output folders."""
    before = tree(root)
    code, out, err = run_cli(root, ['info', 'ROOT/truncated'], env)
    assert code == 0, err
    info = yaml.safe_load(out)
    assert info['truncated'] is True and info['has_summary'] is False
    expected = len(both_topic_stamps(root / 'truncated'))
    assert 0 < expected < K

    code, _, err = run_cli(root, ['report', 'ROOT/truncated', '--out', 'ROOT/rep_cut'], env)
    assert code == 0, err
    summary = strict_load(root / 'rep_cut' / 'summary.json')      # strict JSON
    assert summary['bag']['truncated'] is True
    assert summary['bag']['scenario_stored'] is False
    assert summary['metrics']['samples'] == expected
    assert summary['metrics']['payload_compensation_time'] is None    # NaN: no payload event
    assert 'truncated' in (root / 'rep_cut' / 'report.md').read_text()
    code, _, err = run_cli(root, ['report', 'ROOT/truncated', '--out', 'ROOT/rep_cut'], env)
    assert code == 0, err                                  # over its own summary: allowed

    code, _, err = run_cli(root, ['recover', 'ROOT/truncated', 'ROOT/recovered'], env)
    assert code == 0, err
    code, _, err = run_cli(root, ['report', 'ROOT/recovered', '--out', 'ROOT/rep_rec'], env)
    assert code == 0, err
    again = strict_load(root / 'rep_rec' / 'summary.json')
    assert again['bag']['truncated'] is False and again['bag']['has_summary'] is True
    assert again['metrics'] == summary['metrics']            # the same messages
    assert changed_folders(before, tree(root)) == {'rep_cut', 'rep_rec', 'recovered'}
    shutil.rmtree(root / 'rep_cut')
    shutil.rmtree(root / 'rep_rec')
    shutil.rmtree(root / 'recovered')


def test_force_replaces_only_a_folder_the_runner_made(tmp_path):
    from sernn_experiment.cli_errors import InputError
    from sernn_experiment.runner import _prepare, RUN_MARKER
    made = _prepare(tmp_path / 'run', force=False)
    assert (made / RUN_MARKER).is_file()
    (made / 'old_result.txt').write_text('old')
    with pytest.raises(InputError, match='not empty'):
        _prepare(made, force=False)
    _prepare(made, force=True)
    assert not (made / 'old_result.txt').exists() and (made / RUN_MARKER).is_file()
    user = tmp_path / 'user'
    user.mkdir()
    (user / 'data.csv').write_text('1,2\n')
    with pytest.raises(InputError, match=RUN_MARKER):
        _prepare(user, force=True)
    assert (user / 'data.csv').read_text() == '1,2\n'


def test_default_folder_stays_under_results():
    from sernn_experiment.runner import default_out
    from sernn_experiment.scenario import load_scenario
    scenario = load_scenario('thesis_7_4_1')
    assert str(default_out(scenario)) == 'results/thesis_7_4_1_seed1'
    for name in ('../escape', '/tmp/x', 'a/b', '..', '.hidden'):
        with pytest.raises(ValueError, match='name='):
            default_out(scenario.with_changes(name=name))
