"""Shared pytest fixtures: ROS domain per test, node processes, a test node.

Every process a test starts runs with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
and a ROS_DOMAIN_ID that no other running test holds, so that DDS discovery
never leaves this machine and parallel runs never cross-talk.
"""

import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from ros_harness import NodeProcess, TestNode, random_start_selector  # noqa: E402

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


@pytest.hookimpl(tryfirst=True, hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """Attach the output of the test's node processes to a failing report."""
    outcome = yield
    report = outcome.get_result()
    if report.failed:
        for process in getattr(item, 'node_processes', ()):
            report.sections.append(
                (f'node {process.package}/{process.name} (rc={process.returncode})',
                 process.output()))


@pytest.fixture
def ros_domain():
    """A ROS_DOMAIN_ID locked for this test (also set in os.environ)."""
    from domain_coordinator import domain_id
    previous = os.environ.get('ROS_DOMAIN_ID')
    with domain_id(random_start_selector()) as value:
        os.environ['ROS_DOMAIN_ID'] = str(value)
        yield value
    if previous is None:
        os.environ.pop('ROS_DOMAIN_ID', None)
    else:
        os.environ['ROS_DOMAIN_ID'] = previous


@pytest.fixture
def launch(request, ros_domain, tmp_path):
    """Factory: ``launch(pkg, exe, params=..., params_file=..., env=...)`` -> NodeProcess.

    All processes are stopped at teardown; if the test failed, their output is
    attached to the report (section "node <pkg>/<exe>").
    """
    processes = []
    request.node.node_processes = processes

    def start(package, name, **kwargs):
        process = NodeProcess(package, name, tmp_path / 'nodes', ros_domain, **kwargs)
        processes.append(process)
        return process

    yield start
    for process in processes:
        process.stop()


@pytest.fixture
def test_node(ros_domain):
    """A :class:`ros_harness.TestNode` in the test's ROS domain."""
    node = TestNode(ros_domain)
    yield node
    node.close()


@pytest.fixture
def rng():
    """A seeded random generator (tests that need randomness take a seed)."""
    import numpy as np
    return np.random.default_rng(20261212)
