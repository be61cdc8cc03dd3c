"""``loq_controller``: LOQ torques from the latest SERNN weights, as a ROS 2 node.

A thin adapter over :class:`loq_controller.controller.LoqController`.
Topics (remappable):

``/joint_states`` (sensor_msgs/JointState, in)
    sample k: measured velocity y(k).
``/sernn/weights`` (std_msgs/Float64MultiArray, in)
    snapshots (:mod:`sernn_node_common.weight_snapshot`), each stamped with the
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

import time
from collections import OrderedDict

import numpy as np
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from sernn_node_common.lifecycle import PublicationCounter, spin_node
from sernn_node_common.ros_parameters import (NodeParameterError, add_set_callback,
                                              declare_table, warn_undeclared)
from sernn_node_common.stamps import ns_to_stamp, stamp_to_ns
from sernn_node_common.weight_snapshot import SnapshotError, decode_snapshot
from std_msgs.msg import Float64MultiArray

from loq_controller.controller import ControllerConfig, LoqController
from loq_controller.parameters import NODE_PARAMETERS, config_specs
from loq_controller.references import Reference
from puma_sim.oracle import OracleModel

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


class LoqControllerNode(Node):
    """Answers each /joint_states sample with one torque command."""

    def __init__(self):
        super().__init__('loq_controller')
        self.params = declare_table(self, NODE_PARAMETERS)
        preset = self.params['preset']
        self.config_specs = config_specs(preset)
        n_joints = declare_table(self, [s for s in self.config_specs if s.name == 'n_joints'])
        config_values = declare_table(
            self, [s for s in self.config_specs if s.name != 'n_joints'], n=n_joints['n_joints'])
        config_values = {name: value.tolist() if isinstance(value, np.ndarray) else value
                         for name, value in dict(config_values, **n_joints).items()}
        try:
            self.config = ControllerConfig.from_dict(config_values, preset=preset)
        except ValueError as error:
            raise NodeParameterError(f'parameter {error}') from None
        self.reference = self._load_reference()
        self.oracle = None
        if self.config.mode == 'computed_torque':
            if not self.params['oracle_sim_params_file']:
                raise NodeParameterError(
                    "parameter 'oracle_sim_params_file' = '' is not allowed: "
                    'mode computed_torque needs the puma_sim params file')
            path = self.params['oracle_sim_params_file']
            try:
                self.oracle = OracleModel.from_params_file(path)
            except (OSError, yaml.YAMLError, LookupError, TypeError, AttributeError,
                    StopIteration, ValueError) as error:
                raise NodeParameterError(
                    f"parameter 'oracle_sim_params_file' = {path!r} is not allowed: "
                    f'{type(error).__name__}: {error}; expected a puma_sim params file '
                    '({node: {ros__parameters: ...}})') from None
        self.core = LoqController(
            self.config, self.reference,
            model=self.oracle.model if self.oracle is not None else None)
        add_set_callback(self, NODE_PARAMETERS + self.config_specs, self._on_parameter_change,
                         n=self.config.n_joints)
        warn_undeclared(self)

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
        msg.header.stamp = ns_to_stamp(stamp_ns)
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
            raise NodeParameterError(
                f"parameter 'reference_file' = {path!r} is not allowed: {error}") from None

    def _on_parameter_change(self, name, value):
        if name in ('Q', 'R', 'rho'):
            self.core.set_weights(**{name: list(value)})
        self.params[name] = value

    # -- inputs ----------------------------------------------------------------

    def on_joint_states(self, msg):
        stamp = stamp_to_ns(msg.header.stamp)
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
