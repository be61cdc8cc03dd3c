"""Topic-level test harness: real node processes, a test node, predicate waits.

Every node under test runs as its own process, started from the colcon
install (``ros_ws/install/<pkg>/lib/<pkg>/<exe>``) with a params file, in a
ROS domain that no other running test uses.  The test itself talks to the
nodes through a :class:`TestNode` (an rclpy node in its own context, spun by
an executor thread).  Nothing here sleeps to synchronise: every wait is
:func:`wait_for` on a predicate, with a timeout.

Used through the fixtures in ``tests/conftest.py``:

``ros_domain``
    a ROS_DOMAIN_ID locked for the test (``domain_coordinator``).
``launch``
    ``launch(pkg, exe, params={...} | params_file=path, name=None)`` starts a
    :class:`NodeProcess`; all are stopped at teardown (SIGINT, then SIGTERM,
    then SIGKILL) and their output is attached to a failing test's report.
``test_node``
    a :class:`TestNode` in the test's domain.
"""

import os
import random
import signal
import subprocess
import threading
import time
from pathlib import Path

import yaml

REPO_ROOT = Path(__file__).resolve().parents[1]
INSTALL_DIR = REPO_ROOT / 'ros_ws' / 'install'
CONFIG_DIR = REPO_ROOT / 'config'


def wait_for(predicate, timeout, interval=0.005, what='condition'):
    """Poll ``predicate()`` until it is truthy; return its value.

    Raises
    ------
    TimeoutError
        if ``predicate()`` stays falsy for ``timeout`` seconds; the message
        names ``what``.
    """
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            raise TimeoutError(f'timed out after {timeout:.1f} s waiting for {what}')
        time.sleep(interval)


def executable(package, name):
    """Path of a node executable in the colcon install."""
    path = INSTALL_DIR / package / 'lib' / package / name
    if not path.exists():
        raise FileNotFoundError(
            f'{path} does not exist: build the workspace first (make build)')
    return path


def ros_environment(domain_id, extra=None):
    """Environment for a process of this project in ``domain_id``."""
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    env.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')
    if extra:
        env.update({k: str(v) for k, v in extra.items()})
    return env


def write_params_file(path, node_name, params):
    """Write ``params`` as a ROS 2 params file for ``node_name`` (``/**`` = any)."""
    path = Path(path)
    path.write_text(yaml.safe_dump({node_name: {'ros__parameters': params}}))
    return path


class NodeProcess:
    """One node executable as a subprocess, with its output captured to files."""

    def __init__(self, package, name, log_dir, domain_id, params_file=None,
                 params=None, ros_args=(), args=(), env=None):
        self.package = package
        self.name = name
        log_dir = Path(log_dir)
        log_dir.mkdir(parents=True, exist_ok=True)
        stem = f'{package}.{name}.{os.getpid()}.{id(self)}'
        self.stdout_path = log_dir / f'{stem}.stdout'
        self.stderr_path = log_dir / f'{stem}.stderr'
        command = [str(executable(package, name)), *map(str, args), '--ros-args']
        if params_file is not None:
            command += ['--params-file', str(params_file)]
        if params:
            extra = write_params_file(log_dir / f'{stem}.params.yaml', '/**', params)
            command += ['--params-file', str(extra)]
        command += list(map(str, ros_args))
        self.command = command
        self._stdout = open(self.stdout_path, 'wb')
        self._stderr = open(self.stderr_path, 'wb')
        self.process = subprocess.Popen(
            command, stdout=self._stdout, stderr=self._stderr, stdin=subprocess.DEVNULL,
            env=ros_environment(domain_id, env), cwd=REPO_ROOT)

    @property
    def returncode(self):
        return self.process.poll()

    def running(self):
        return self.process.poll() is None

    def wait(self, timeout):
        """Wait for the process to exit by itself; return its exit code."""
        return self.process.wait(timeout=timeout)

    def stop(self, timeout=10.0):
        """SIGINT, then SIGTERM, then SIGKILL, each after ``timeout``; return the exit code."""
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            if self.process.poll() is not None:
                break
            self.process.send_signal(sig)
            try:
                self.process.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                continue
        self._stdout.close()
        self._stderr.close()
        return self.process.returncode

    def output(self):
        """Captured stdout and stderr so far, as text."""
        for stream in (self._stdout, self._stderr):
            if not stream.closed:
                stream.flush()
        out = self.stdout_path.read_text(errors='replace')
        err = self.stderr_path.read_text(errors='replace')
        return f'--- stdout ---\n{out}\n--- stderr ---\n{err}'

    def __repr__(self):
        return f'NodeProcess({self.package}/{self.name}, pid={self.process.pid})'


class MessageCollector:
    """Thread-safe list of the messages received on one subscription."""

    def __init__(self):
        self._lock = threading.Lock()
        self._messages = []

    def __call__(self, msg):
        with self._lock:
            self._messages.append(msg)

    @property
    def messages(self):
        with self._lock:
            return list(self._messages)

    def __len__(self):
        with self._lock:
            return len(self._messages)

    def wait_for_count(self, count, timeout, what='messages'):
        """Wait until at least ``count`` messages arrived; return them."""
        wait_for(lambda: len(self) >= count, timeout, what=f'{count} {what}')
        return self.messages


class TestNode:
    """An rclpy node in its own context and domain, spun by a background executor."""

    __test__ = False  # not a pytest test class

    def __init__(self, domain_id, name='harness'):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self._rclpy = rclpy
        self.context = rclpy.context.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node(f'{name}_{os.getpid()}', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self):
        from rclpy.executors import ExternalShutdownException
        try:
            self.executor.spin()
        except ExternalShutdownException:
            pass

    def collect(self, topic, msg_type, depth=1000, reliable=True, raw=False):
        """Subscribe to ``topic``; return the :class:`MessageCollector`."""
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        qos = QoSProfile(
            depth=depth, history=HistoryPolicy.KEEP_LAST,
            reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT)
        collector = MessageCollector()
        collector.subscription = self.node.create_subscription(
            msg_type, topic, collector, qos, raw=raw)
        return collector

    def wait_for_match(self, collector, timeout, count=1):
        """Wait until ``collector``'s subscription is matched with ``count`` publishers.

        (The graph can show a publisher before DDS has matched it: a message
        it sends in between is lost to this subscription.  A publisher of this
        test node on the same topic is matched at once and counts too: wait
        before creating one, or count it.)
        """
        subscription = collector.subscription
        return wait_for(lambda: subscription.get_publisher_count() >= count, timeout,
                        what=f'{count} matched publisher(s) on {subscription.topic_name}')

    def publisher(self, topic, msg_type, depth=100):
        return self.node.create_publisher(msg_type, topic, depth)

    def wait_for_publishers(self, topic, timeout, count=1):
        """Wait until ``topic`` has ``count`` publishers (discovery done)."""
        return wait_for(lambda: self.node.count_publishers(topic) >= count, timeout,
                        what=f'{count} publisher(s) on {topic}')

    @staticmethod
    def wait_for_publisher_match(publisher, timeout, count=1):
        """Wait until ``publisher`` is matched with ``count`` subscriptions."""
        return wait_for(lambda: publisher.get_subscription_count() >= count, timeout,
                        what=f'{count} matched subscription(s) on {publisher.topic_name}')

    def wait_for_subscribers(self, topic, timeout, count=1):
        return wait_for(lambda: self.node.count_subscribers(topic) >= count, timeout,
                        what=f'{count} subscriber(s) on {topic}')

    def close(self):
        # Executor first: shutting rclpy down under a spinning executor aborts.
        self.executor.shutdown(timeout_sec=5.0)
        self.node.destroy_node()
        self._rclpy.try_shutdown(context=self.context)
        self._thread.join(timeout=5.0)


def call_service(node, srv_type, name, request, timeout):
    """Call service ``name`` from the rclpy ``node``; return the response.

    A response sent before the client's response reader is matched is lost
    (a known DDS service race): the request is sent again after 2 s, so it
    must be one that may be applied twice.
    """
    client = node.create_client(srv_type, name)
    wait_for(lambda: client.wait_for_service(timeout_sec=0.1), timeout, what=f'service {name}')
    deadline = time.monotonic() + timeout
    while True:
        future = client.call_async(request)
        try:
            wait_for(future.done, 2.0, what=f'{name} response')
            return future.result()
        except TimeoutError:
            if time.monotonic() > deadline:
                raise


class random_start_selector:
    """Domain-id selector for ``domain_coordinator`` starting at a random id."""

    def __init__(self):
        self._value = random.Random(os.getpid() ^ time.monotonic_ns()).randrange(100)

    def __call__(self):
        value = (self._value % 100) + 1
        self._value += 1
        return value


def answered_stamps(bag, topic='/effort_controller/commands'):
    """The distinct stamps the commands in ``bag`` answer, in recording order.

    Under load the sim resends a state whose command is late and the
    controller resends that command: every resend is recorded, so the number
    of command messages can exceed the number of samples; the stamps cannot.
    """
    from sernn_experiment.bag_reader import read_messages
    from sernn_node_common.command import command_header
    stamps = []
    for record in read_messages(bag, topics=[topic]):
        stamp = command_header(record.message)[0]
        if stamp not in stamps:
            stamps.append(stamp)
    return stamps
