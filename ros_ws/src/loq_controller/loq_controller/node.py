"""``loq_controller``: LOQ torques from the latest SERNN weights, as a ROS 2 node.

A thin adapter over :class:`loq_controller.controller.LoqController`.
Topics (remappable):

``/joint_states`` (sensor_msgs/JointState, in)
    sample k: measured velocity y(k).
``/sernn/weights`` (std_msgs/Float64MultiArray, in)
    snapshots (:mod:`sernn_ident.weight_snapshot`), each stamped with the
    ``/joint_states`` stamp of the sample it was computed from.
``/effort_controller/commands`` (std_msgs/Float64MultiArray, out)
    u(k) [N m], one per sample, the sim's joint order.
``/loq_controller/reference`` (sensor_msgs/JointState, out)
    q_d, qd_d of a sample, stamped with that sample's time, published one
    sample ahead: reference(0) at start-up, reference(k+1) with u(k).  The
    identifier's averaged forgetting signal (eq. 7.6) reads y_des(k) from it
    before it updates on sample k.  Reliable and transient-local, so that
    reference(0) reaches a reader that matches late.
``/loq_controller/state_estimate`` (sensor_msgs/JointState, out)
    the controller's own integrated position Y(k) (eq. 2.48) and y(k).
``/diagnostics`` (diagnostic_msgs/DiagnosticArray, out)

Which snapshot u(k) uses: the one whose stamp equals state k's stamp
(exactly the in-process loop's order).  If it has not arrived
``snapshot_timeout`` seconds (wall clock: in lockstep, sim time stands still
while everyone waits) after state k, the newest snapshot no older than
``max_snapshot_age`` samples is used instead, and counted as stale; with none
such the controller's safe law is used (no weights: the core's ``None``).
States are processed strictly in order, one command each.
"""

import re
import time
from collections import OrderedDict

import numpy as np
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from sernn_ident.node_parameters import (ParameterError, ParameterSpec, add_set_callback,
                                         declare)
from sernn_ident.node_lifecycle import PublicationCounter, spin_node
from sernn_ident.weight_snapshot import SnapshotError, decode_snapshot
from std_msgs.msg import Float64MultiArray

from loq_controller.controller import PRESETS, ControllerConfig, LoqController
from loq_controller.references import Reference

#: QoS of the lockstep chain (state -> snapshot -> command): reliable,
#: volatile (a restarted node must not replay old commands), keep-all so that a
#: slow reader (a recorder) is waited for, never overrun.  Start-up order is the
#: sim's job: it publishes state 0 only once its publisher and subscription are matched.
LOCKSTEP_QOS = QoSProfile(depth=100, history=HistoryPolicy.KEEP_ALL,
                          reliability=ReliabilityPolicy.RELIABLE)
#: QoS of /loq_controller/reference (see the module docstring).
REFERENCE_QOS = QoSProfile(depth=100, history=HistoryPolicy.KEEP_ALL,
                           reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)

NODE_PARAMETERS = (
    ParameterSpec('preset', 'default',
                  'controller preset: default (every start-up measure found useful) or '
                  'thesis (the pure law of eq. 7.4)', choices=tuple(PRESETS)),
    ParameterSpec('reference_file', '',
                  'YAML file with a "reference:" mapping (a scenario file works); '
                  'empty: hold the initial position'),
    ParameterSpec('snapshot_timeout', 5.0,
                  'wall-clock seconds to wait for the snapshot of the current sample',
                  low=0.0, high=3600.0, dynamic=True),
    ParameterSpec('max_snapshot_age', 10,
                  'oldest snapshot [samples] used when the current one is late', low=0,
                  high=1000000, dynamic=True),
    ParameterSpec('oracle_sim_params_file', '',
                  'mode computed_torque: the puma_sim params file whose model the oracle '
                  'reads (payload events included)'),
    ParameterSpec('statistics_file', '',
                  'if set, messages published per topic are written there (JSON) at exit'),
    ParameterSpec('diagnostics_period', 1.0,
                  'period of /diagnostics [s, node clock: sim time with use_sim_time]',
                  low=0.01, high=3600.0),
)


def _config_descriptions():
    """Parameter descriptions from the numpydoc ``Attributes`` of ControllerConfig."""
    descriptions, names = {}, []
    for line in (ControllerConfig.__doc__ or '').splitlines():
        header = re.match(r'^    (\w+(?:, \w+)*) : (.*)$', line)
        if header:
            names = header.group(1).split(', ')
            for name in names:
                descriptions[name] = ''
        elif names and line.startswith('        '):
            for name in names:
                descriptions[name] = (descriptions[name] + ' ' + line.strip()).strip()
    return descriptions


def config_specs(preset):
    """One ParameterSpec per ControllerConfig field, defaults from ``preset``."""
    base = ControllerConfig.from_dict({}, preset=preset).to_dict()
    descriptions = _config_descriptions()
    runtime = ('Q', 'R', 'rho')
    return tuple(
        ParameterSpec(name, value, descriptions.get(name, name), dynamic=name in runtime)
        for name, value in base.items())


class OracleModel:
    """The true arm model for ``computed_torque``, with the sim's payload events."""

    def __init__(self, params_file):
        from puma_sim.simulator import ArmSimulator, SimulatorConfig
        with open(params_file) as stream:
            document = yaml.safe_load(stream)
        params = next(iter(document.values()))['ros__parameters']
        names = set(SimulatorConfig.__dataclass_fields__)
        config = SimulatorConfig.from_dict({k: v for k, v in params.items() if k in names})
        self.model = ArmSimulator(config).model
        self.config = config

    def at_sample(self, k):
        """The model with the payload of sample k (the simulator's event rule)."""
        c = self.config

        def sample_of(t):
            return int(round(t / c.sample_time)) if t >= 0 else -1
        loaded = 0 <= sample_of(c.payload_pickup_time) <= k and not (
            0 <= sample_of(c.payload_release_time) <= k)
        self.model.set_payload(c.payload_mass if loaded else 0.0)
        return self.model


class LoqControllerNode(Node):
    """Answers each /joint_states sample with one torque command."""

    def __init__(self):
        super().__init__('loq_controller')
        self.params = declare(self, NODE_PARAMETERS)
        preset = self.params['preset']
        self.config_specs = config_specs(preset)
        config_values = declare(self, self.config_specs)
        try:
            self.config = ControllerConfig.from_dict(config_values, preset=preset)
        except ValueError as error:
            raise ParameterError(f'loq_controller parameter: {error}') from None
        self.reference = self._load_reference()
        self.oracle = None
        if self.config.mode == 'computed_torque':
            if not self.params['oracle_sim_params_file']:
                raise ParameterError("parameter 'oracle_sim_params_file' = '' is invalid: "
                                     'mode computed_torque needs the puma_sim params file')
            self.oracle = OracleModel(self.params['oracle_sim_params_file'])
        self.core = LoqController(
            self.config, self.reference,
            model=self.oracle.model if self.oracle is not None else None)
        add_set_callback(self, NODE_PARAMETERS + self.config_specs, self._on_parameter_change)

        self.pending_states = OrderedDict()   # stamp_ns -> (msg, wall time received)
        self.snapshots = OrderedDict()        # stamp_ns -> WeightSnapshot
        self.sample = 0                       # k of the next command
        self.last_stamp = -1
        self.counts = {'stale_snapshots': 0, 'no_snapshot': 0, 'rejected_snapshots': 0,
                       'rejected_states': 0}
        self.counter = PublicationCounter('loq_controller')
        self.joint_names = None
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)

        self.command_pub = self.create_publisher(
            Float64MultiArray, '/effort_controller/commands', LOCKSTEP_QOS)
        self.reference_pub = self.create_publisher(
            JointState, '/loq_controller/reference', REFERENCE_QOS)
        self.estimate_pub = self.create_publisher(
            JointState, '/loq_controller/state_estimate', LOCKSTEP_QOS)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.create_subscription(JointState, '/joint_states', self.on_joint_states, LOCKSTEP_QOS)
        self.create_subscription(Float64MultiArray, '/sernn/weights', self.on_weights,
                                 LOCKSTEP_QOS)
        self.create_timer(0.005, self.on_timeout_check, clock=self.wall)
        # On the node clock: with use_sim_time, diagnostics follow the simulation.
        self.create_timer(self.params['diagnostics_period'], self.publish_diagnostics)
        self._rate_start = (time.monotonic(), 0)
        self._publish_reference(0, 0)
        self.get_logger().info(
            f"mode {self.config.mode}, preset {preset!r}, reference "
            f"{self.reference.name!r}; waiting for /joint_states and /sernn/weights")

    def _publish_reference(self, k, stamp_ns):
        """reference(k) = q_d(k Ts), qd_d(k Ts), stamped ``stamp_ns``."""
        q_d, qd_d = self.reference(k * self.config.Ts)
        msg = JointState(name=self.joint_names or [], position=[float(x) for x in q_d],
                         velocity=[float(x) for x in qd_d])
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(int(stamp_ns), 1_000_000_000)
        self.counter.publish(self.reference_pub, msg)

    def _load_reference(self):
        path = self.params['reference_file']
        q0 = self.config.q0
        if not path:
            return Reference.from_dict({'name': 'hold', 'joints': [{'profile': 'hold'}] * len(q0)},
                                       q0)
        try:
            with open(path) as stream:
                spec = yaml.safe_load(stream)['reference']
            return Reference.from_dict(spec, q0)
        except (OSError, KeyError, TypeError, ValueError) as error:
            raise ParameterError(
                f"parameter 'reference_file' = {path!r} is invalid: {error}") from None

    def _on_parameter_change(self, name, value):
        if name in ('Q', 'R', 'rho'):
            try:
                self.core.set_weights(**{name: list(value)})
            except ValueError as error:
                raise ParameterError(str(error)) from None
        self.params[name] = value

    # -- inputs ----------------------------------------------------------------

    def on_joint_states(self, msg):
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        y = np.asarray(msg.velocity, dtype=float)
        if stamp <= self.last_stamp or stamp in self.pending_states:
            return  # a state already answered (transient-local replay)
        bad_position = self.config.position_source == 'measured' and (
            len(msg.position) != self.config.n_joints
            or not np.all(np.isfinite(msg.position)))
        if y.size != self.config.n_joints or not np.all(np.isfinite(y)) or bad_position:
            self.counts['rejected_states'] += 1
            self.get_logger().warn(
                f'/joint_states rejected: {y.size} velocities (expected '
                f'{self.config.n_joints}), non-finite, or no valid position '
                f'(position_source {self.config.position_source}); no command for it',
                throttle_duration_sec=1.0)
            return
        if self.joint_names is None:
            self.joint_names = list(msg.name)
        self.pending_states[stamp] = (msg, self.wall.now().nanoseconds)
        self._process()

    def on_weights(self, msg):
        try:
            snapshot = decode_snapshot(msg)
            missing = [name for name in ('A', 'B', 'C', 'E_o') if name not in snapshot.matrices]
            if missing:
                raise SnapshotError(f'blocks {missing} missing')
        except SnapshotError as error:
            self.counts['rejected_snapshots'] += 1
            self.get_logger().warn(f'/sernn/weights rejected: {error}',
                                   throttle_duration_sec=1.0)
            return
        self._remember(snapshot)
        self._process()

    def _remember(self, snapshot):
        self.snapshots[snapshot.stamp_ns] = snapshot
        while len(self.snapshots) > max(2, self.params['max_snapshot_age'] + 2):
            self.snapshots.popitem(last=False)

    # -- one command per state, in order ---------------------------------------

    def _process(self):
        while self.pending_states:
            stamp, (msg, received) = next(iter(self.pending_states.items()))
            snapshot = self.snapshots.get(stamp)
            if snapshot is None:
                waited = (self.wall.now().nanoseconds - received) * 1e-9
                newer_state = len(self.pending_states) > 1
                if not (newer_state or waited >= self.params['snapshot_timeout']):
                    return
                snapshot = self._fallback_snapshot(stamp)
            del self.pending_states[stamp]
            self._command(stamp, msg, snapshot)

    def on_timeout_check(self):
        if self.pending_states:
            self._process()

    def _fallback_snapshot(self, stamp):
        """Newest snapshot not older than max_snapshot_age samples, else None."""
        limit_ns = self.params['max_snapshot_age'] * self.config.Ts * 1e9
        for snap_stamp in reversed(self.snapshots):
            if snap_stamp <= stamp and stamp - snap_stamp <= limit_ns + 1:
                self.counts['stale_snapshots'] += 1
                return self.snapshots[snap_stamp]
        self.counts['no_snapshot'] += 1
        return None

    def _command(self, stamp, msg, snapshot):
        k = self.sample
        if self.oracle is not None:
            self.oracle.at_sample(k)
        y = np.asarray(msg.velocity, dtype=float)
        position = None
        if self.config.position_source == 'measured':
            position = np.asarray(msg.position, dtype=float)
        u = self.core.compute(k, y, snapshot, position_k=position)
        self.sample += 1
        self.last_stamp = stamp
        self.counter.publish(self.command_pub, Float64MultiArray(data=[float(x) for x in u]))
        info = self.core.last
        self._publish_reference(k + 1, stamp + round(self.config.Ts * 1e9))
        self.counter.publish(self.estimate_pub, JointState(
            header=msg.header, name=self.joint_names,
            position=[float(x) for x in info['Y']], velocity=[float(x) for x in y],
            effort=[float(x) for x in u]))

    # -- diagnostics -------------------------------------------------------------

    def publish_diagnostics(self):
        now = time.monotonic()
        start, start_samples = self._rate_start
        rate = (self.sample - start_samples) / max(now - start, 1e-9)
        self._rate_start = (now, self.sample)
        values = {'mode': self.config.mode, 'preset': self.params['preset'],
                  'phase': self.core.phase, 'samples': self.sample,
                  'step_rate_hz': f'{rate:.1f}',
                  'missing_snapshots': self.core.missing_snapshot_count,
                  'non_finite_commands': self.core.nonfinite_count, **self.counts}
        status = DiagnosticStatus(name='loq_controller: controller', hardware_id='sernn')
        degraded = self.counts['stale_snapshots'] + self.counts['no_snapshot'] \
            + self.counts['rejected_snapshots'] + self.counts['rejected_states']
        status.level = DiagnosticStatus.WARN if degraded else DiagnosticStatus.OK
        status.message = f'phase {self.core.phase}' + (
            f' ({degraded} degraded inputs)' if degraded else '')
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self.counter.publish(self.diagnostics_pub, array)

    def write_statistics(self):
        self.counter.write(self.params['statistics_file'], samples=self.sample, **self.counts)


def main(args=None):
    spin_node(LoqControllerNode, 'loq_controller', args)


if __name__ == '__main__':
    main()
