"""The installed launch files, run by a real ``ros2 launch`` (skipped without one).

``launch`` and ``launch_ros`` are not on PyPI: this test runs where they can
be imported (a full ROS 2 Jazzy install) or where ``SERNN_ROS2CLI_VENV``
names a venv made by ``../shared/ros2cli/make-venv.sh DIR`` (Jazzy's
ros2cli, launch, launch_ros built from source); it skips with that reason
elsewhere. What a wrong launch file gets wrong: nodes outside the
namespace (states on the root ``/joint_states``), params files not applied
under it (``use_sim_time`` False, the identifier's preset the code
default), a launch that does not end with the sim, or one that fails to load.
"""

import importlib.util
import os
import shutil
import signal
import subprocess

import pytest
from rcl_interfaces.srv import GetParameters
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ros_harness import REPO_ROOT, call_service, ros_environment, wait_for

SCRATCH = os.environ.get('SERNN_ROS2CLI_VENV', '')


def ros2_command():
    """The ``ros2`` executable with launch support, or None."""
    if SCRATCH:
        path = os.path.join(SCRATCH, 'bin', 'ros2')
        return path if os.access(path, os.X_OK) else None
    if all(importlib.util.find_spec(m) for m in ('launch', 'launch_ros', 'ros2launch')):
        return shutil.which('ros2')
    return None


pytestmark = pytest.mark.skipif(
    ros2_command() is None,
    reason='ros2 launch unavailable: launch/launch_ros are not importable here (not on PyPI) '
           'and SERNN_ROS2CLI_VENV is not set; make one with ../shared/ros2cli/make-venv.sh '
           'DIR, then SERNN_ROS2CLI_VENV=DIR')


def _launch(ros_domain, tmp_path, *arguments):
    env = ros_environment(ros_domain)
    if SCRATCH:
        env['PATH'] = f"{SCRATCH}/bin:{env['PATH']}"
        env['AMENT_PREFIX_PATH'] = f"{env.get('AMENT_PREFIX_PATH', '')}:{SCRATCH}"
    log = open(tmp_path / 'launch.log', 'wb')
    process = subprocess.Popen([ros2_command(), 'launch', 'sernn_experiment', *arguments],
                               stdout=log, stderr=subprocess.STDOUT, env=env, cwd=REPO_ROOT,
                               start_new_session=True)
    return process, log


def test_closed_loop_launch_under_a_namespace(ros_domain, test_node, tmp_path):
    states = test_node.collect('/arm1/joint_states', JointState, depth=5000)
    commands = test_node.collect('/arm1/effort_controller/commands', Float64MultiArray,
                                 depth=5000)
    root = test_node.collect('/joint_states', JointState, depth=10)
    # realtime, 4 s: the loop runs long enough in wall time to be asked for parameters
    process, log = _launch(ros_domain, tmp_path, 'closed_loop.launch.py',
                           'namespace:=/arm1', 'mode:=realtime', 'duration:=4.0')
    output = lambda: (tmp_path / 'launch.log').read_text(errors='replace')  # noqa: E731
    try:
        for node, names, check in [
                ('sernn_ident', ['use_sim_time', 'preset'],
                 lambda v: v[0].bool_value and v[1].string_value == 'thesis_proposed'),
                ('puma_sim', ['mode', 'duration'],
                 lambda v: v[0].string_value == 'realtime' and v[1].double_value == 4.0)]:
            response = call_service(test_node.node, GetParameters,
                                    f'/arm1/{node}/get_parameters',
                                    GetParameters.Request(names=names), 120.0)
            assert check(response.values), (node, response.values)
        assert process.wait(timeout=300) == 0, output()
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGINT)
            process.wait(timeout=30)
        log.close()
    text = output()
    assert 'final sample k = 400 reached' in text, text
    assert "was required: shutting down launched system" in text, text
    wait_for(lambda: len(states) > 0 and len(commands) > 0, 10.0, what='/arm1 topics')
    assert len(root) == 0


def _launch_python_has_the_project():
    """Whether ``ros2``'s Python imports the scenario writer's dependencies (pinocchio)."""
    with open(ros2_command()) as stream:
        python = stream.readline()[2:].strip()
    env = ros_environment(0)
    return subprocess.run([python, '-c', 'import sernn_experiment.node_params, pinocchio'],
                          env=env, capture_output=True).returncode == 0


def test_two_arms_launch_runs_both_loops_and_ends_after_both(ros_domain, test_node, tmp_path):
    if not _launch_python_has_the_project():
        pytest.skip("ros2's Python cannot import pinocchio (scenario:=...): add the project's "
                    "venv to the scratch venv (a .pth with site.addsitedir)")
    counts = {ns: test_node.collect(f'/{ns}/effort_controller/commands', Float64MultiArray,
                                    depth=5000) for ns in ('arm1', 'arm2')}
    process, log = _launch(ros_domain, tmp_path, 'two_arms.launch.py', 'duration:=1.0')
    try:
        assert process.wait(timeout=300) == 0
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGINT)
            process.wait(timeout=30)
        log.close()
    text = (tmp_path / 'launch.log').read_text(errors='replace')
    for ns in ('arm1', 'arm2'):
        assert f'[{ns}.puma_sim]: final sample k = 100 reached' in text, text
    assert 'finished; waiting for' in text, text        # the first sim did not end the launch
    assert all(len(c) > 0 for c in counts.values())
