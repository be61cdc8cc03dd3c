"""``sernn-experiment run`` runs in ROS_DOMAIN_ID when it is set (watchable), else privately.

What a wrong implementation gets wrong: a run that ignores the user's
domain (nothing arrives at a watcher there), one that says nothing about
the domain it chose, a private domain that is the user's variable's value
when it is unset, or a bad ROS_DOMAIN_ID taken silently.
"""

import io
import json

import pytest
from sensor_msgs.msg import JointState

from sernn_experiment.cli_errors import InputError
from sernn_experiment.runner import experiment_domain, run_experiment, user_domain
from sernn_experiment.scenario import load_scenario


@pytest.mark.parametrize('environ, expected', [
    ({}, None), ({'ROS_DOMAIN_ID': ''}, None), ({'ROS_DOMAIN_ID': ' 42 '}, 42),
    ({'ROS_DOMAIN_ID': '0'}, 0), ({'ROS_DOMAIN_ID': '232'}, 232)])
def test_user_domain_reads_ros_domain_id(environ, expected):
    assert user_domain(environ) == expected


@pytest.mark.parametrize('value', ['233', '-1', 'abc', '4.5'])
def test_a_bad_ros_domain_id_is_one_line_naming_it(value):
    with pytest.raises(InputError, match=f"ROS_DOMAIN_ID = '{value}' is not allowed"):
        user_domain({'ROS_DOMAIN_ID': value})


def test_set_domain_is_used_and_named_unset_domain_is_a_locked_private_one():
    with experiment_domain({'ROS_DOMAIN_ID': '57'}) as (domain, origin):
        assert domain == 57 and 'ROS_DOMAIN_ID' in origin and 'live' in origin
    with experiment_domain({}) as (first, origin):
        assert 'private' in origin
        with experiment_domain({}) as (second, _):
            assert second != first          # locked: a second run gets another one


def test_a_run_in_the_users_domain_can_be_watched_live(ros_domain, test_node, tmp_path,
                                                       monkeypatch):
    """``ros_domain`` sets ROS_DOMAIN_ID: the run must use it, so a watcher there
    (the test node, as ``ros2 topic echo`` would be) receives every state."""
    monkeypatch.setenv('ROS_DOMAIN_ID', str(ros_domain))
    states = test_node.collect('/joint_states', JointState, depth=1000)
    scenario = load_scenario('thesis_7_4_1').with_changes(duration=0.3, seed=2)
    stream = io.StringIO()
    # the sim waits for its three readers and this watcher (in another domain it would
    # never match: the run starts after startup_timeout and the watcher sees nothing);
    # a 0.3 s run can otherwise end before a watcher on a loaded machine has matched
    run_experiment(scenario, tmp_path / 'run', stream=stream,
                   node_parameters={'puma_sim': {'min_state_subscribers': 4}})
    assert f'ROS_DOMAIN_ID {ros_domain} (from ROS_DOMAIN_ID' in stream.getvalue()
    published = json.loads((tmp_path / 'run' / 'statistics' / 'puma_sim.json').read_text())
    sent = published['published']['/joint_states']
    states.wait_for_count(sent, timeout=30.0, what='states seen in the user domain')
    assert len(states) == sent
