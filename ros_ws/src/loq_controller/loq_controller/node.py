"""``loq_controller``: LOQ torques from the latest SERNN weights, as a ROS 2 node.

A thin adapter over :class:`loq_controller.controller.LoqController`.
Topics (remappable; relative names, shown in the root namespace, except
``/diagnostics``):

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
    the controller's own integrated position Y(k) (eq. 2.48), y(k) and u(k)
    (realtime: again with a revised u(k), see below).
``/diagnostics`` (diagnostic_msgs/DiagnosticArray, out)

Which snapshot u(k) uses (``loop_mode: lockstep``): the one whose stamp
equals state k's stamp (exactly the in-process loop's order).  If it has not
arrived ``snapshot_timeout`` seconds (wall clock: in lockstep, sim time
stands still while everyone waits) after state k, the newest snapshot no
older than ``max_snapshot_age`` samples is used instead, and counted as
stale; with none such the controller's safe law is used (no weights: the
core's ``None``).  States are processed strictly in order, one command each.

``loop_mode: realtime`` (the sim's realtime mode; the runner sets it): a
bounded wait.  u(k) uses state k's own snapshot if it arrives within
``snapshot_wait`` of the period between states (wall clock, the median of
the last publication intervals; for state 0, before the next state), else
the newest one no older than ``max_snapshot_age`` samples (one sample old:
``previous_snapshots``; older: ``stale_snapshots``).  The identifier updates
on state k beside the controller, so without a wait (``snapshot_wait: 0``,
the default: at full speed on a loaded machine a wait costs deadlines) u(k)
nearly always uses snapshot k-1; with one that is long enough, the realtime
loop is the in-process delayed loop (``closed_loop.run(command_delay=1)``)
bit for bit.  Every state is still processed in order (the position
integral needs each velocity), but when a newer state is already waiting,
the command of the older one is not sent (``skipped_commands``: it would
arrive after its deadline).  A command sent without its state's own snapshot
is *revised* (:mod:`.command_revision`, ``revision_window``): if snapshot k
arrives before state k+1 and within ``revision_window`` of the period after
state k, u(k) is computed again with it from the state before the first u(k)
and sent with the same stamp (``revised_commands``); the sim applies the
newest one that arrives before its latch.  ``command_revision: auto`` (default)
revises only when the process runs at a real-time priority
(``SERNN_THREAD_PRIORITY``, which ``sernn-experiment run`` sets for realtime
runs): at normal priority beside a CPU hog the extra compute cost more than it
gained (docs/method.md section 8).
``delay_compensation: auto`` becomes ``predict`` (:mod:`.delay_compensation`),
with the command sent last as the torque acting over k -> k+1.
"""

import array
import dataclasses
import time
from collections import OrderedDict, deque

import numpy as np
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from sernn_node_common.command import encode_command
from sernn_node_common.executor import create_subscription_with_info
from sernn_node_common.lifecycle import PublicationCounter, spin_node
from sernn_node_common.message_checks import (FUTURE_WINDOW_S, QUIET_S, Rejections, StampOrder,
                                              joint_state_problem, snapshot_problem)
from sernn_node_common.ros_parameters import (NodeParameterError, add_set_callback,
                                              declare_table, warn_undeclared)
from sernn_node_common.stamps import ns_to_stamp, source_time_ns, stamp_to_ns
from sernn_node_common.thread_priority import running_at_realtime_priority
from sernn_node_common.throttled_log import ThrottledLog
from std_msgs.msg import Float64MultiArray

from loq_controller.command_revision import CommandRevision
from loq_controller.controller import ControllerConfig, LoqController
from loq_controller.parameters import (JOINT_NAMES, NODE_PARAMETERS, config_specs,
                                       default_joint_names)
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
        joint_spec = dataclasses.replace(
            JOINT_NAMES, default=default_joint_names(n_joints['n_joints']))
        self.joint_names = declare_table(self, [joint_spec],
                                         n=n_joints['n_joints'])['joint_names']
        try:
            self.config = ControllerConfig.from_dict(config_values, preset=preset)
        except ValueError as error:
            raise NodeParameterError(f'parameter {error}') from None
        self.realtime = self.params['loop_mode'] == 'realtime'
        if self.config.delay_compensation == 'auto':
            self.config = dataclasses.replace(
                self.config, delay_compensation='predict' if self.realtime else 'none')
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
                    '({/**: {ros__parameters: ...}})') from None
        self.core = LoqController(
            self.config, self.reference,
            model=self.oracle.model if self.oracle is not None else None)
        add_set_callback(self, NODE_PARAMETERS + self.config_specs, self._on_parameter_change,
                         n=self.config.n_joints)
        warn_undeclared(self)

        self.pending_states = OrderedDict()   # stamp_ns -> (msg, wall time received)
        self.snapshots = OrderedDict()        # stamp_ns -> WeightSnapshot
        self.sample = 0                       # k of the next command
        self.counts = {'stale_snapshots': 0, 'no_snapshot': 0, 'duplicate_snapshots': 0,
                       'flagged_snapshots': 0, 'resent_commands': 0, 'restarts': 0,
                       'previous_snapshots': 0, 'skipped_commands': 0, 'revised_commands': 0,
                       'unrevised_commands': 0}
        self.u_sent = None                    # realtime: torques of the last command sent
        self.revision = CommandRevision()     # realtime: u(k) again with snapshot k
        self.revising = self._revision_on()
        self._revisable = None                # (stamp_ns, wall time received, header, y(k))
        self._checkpoint()                    # u(0) is revisable too
        self.rejections = Rejections()
        self.throttled = ThrottledLog(self.get_logger())     # per-message warnings
        self.source = self.get_fully_qualified_name()
        self.last_command = None              # (stamp_ns, message) of the last command
        self.state_order = StampOrder(FUTURE_WINDOW_S * 1e9, QUIET_S * 1e9)
        self.counter = PublicationCounter('loq_controller')
        bounds = {'velocity': self.params['max_abs_velocity'], 'position': None,
                  'effort': None}
        self.state_bounds = bounds
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)

        self.command_pub = self.create_publisher(
            Float64MultiArray, 'effort_controller/commands', LOCKSTEP_QOS)
        self.reference_pub = self.create_publisher(
            JointState, 'loq_controller/reference', REFERENCE_QOS)
        self.estimate_pub = self.create_publisher(
            JointState, 'loq_controller/state_estimate', LOCKSTEP_QOS)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        create_subscription_with_info(self, JointState, 'joint_states', self.on_joint_states,
                                      LOCKSTEP_QOS)
        self.create_subscription(Float64MultiArray, 'sernn/weights', self.on_weights,
                                 LOCKSTEP_QOS)
        self.create_timer(0.005, self.on_timeout_check, clock=self.wall)
        # realtime: one-shot (cancelled, re-armed per state) end of the wait for a snapshot
        self.wait_timer = self.create_timer(1.0, self.on_wait_expired, clock=self.wall)
        self.wait_timer.cancel()
        self.state_intervals = deque(maxlen=15)   # wall-clock publication intervals [ns]
        self._last_published = None
        # On the node clock: with use_sim_time, diagnostics follow the simulation.
        self.create_timer(self.params['diagnostics_period'], self.publish_diagnostics)
        self._rate_start = (time.monotonic(), 0)
        self._publish_reference(0, 0)
        revision = (f", command revision {'on' if self.revising else 'off'} "
                    f"(command_revision {self.params['command_revision']})"
                    if self.realtime else '')
        self.get_logger().info(
            f"mode {self.config.mode}, preset {preset!r}, reference "
            f"{self.reference.name!r}{revision}; waiting for /joint_states and /sernn/weights")

    def _publish_reference(self, k, stamp_ns):
        """reference(k) = q_d(k Ts), qd_d(k Ts), stamped ``stamp_ns``."""
        q_d, qd_d = self.reference(k * self.config.Ts)
        msg = JointState(name=self.joint_names, position=array.array('d', q_d.tobytes()),
                         velocity=array.array('d', qd_d.tobytes()))   # array('d'): not re-checked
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
        self.revision.discard()               # the copy would not have the change
        self._revisable = None
        if name in ('Q', 'R', 'rho'):
            self.core.set_weights(**{name: list(value)})
        self.params[name] = value

    # -- inputs ----------------------------------------------------------------

    def on_joint_states(self, msg, info):
        """Check, judge the stamp (:class:`StampOrder`), queue; rejected states get no command."""
        required = ('velocity', 'position') if self.config.position_source == 'measured' \
            else ('velocity',)
        problem = joint_state_problem(msg, self.joint_names, self.state_bounds, required)
        if problem is not None:
            self.rejections.reject('states', problem)
            self.throttled.warn(
                'states', f'/joint_states rejected ({problem}; expected joints '
                f'{self.joint_names}, finite, |velocity| <= {self.params["max_abs_velocity"]}); '
                'no command for it')
            return
        stamp = stamp_to_ns(msg.header.stamp)
        now = self.wall.now().nanoseconds
        if stamp in self.pending_states:
            self.rejections.reject('states', 'duplicate')
            return
        # "quiet" is judged on the publication times (a backlog here is not a quiet source)
        published = source_time_ns(info, time.time_ns())
        order = self.state_order.classify(stamp, published)
        if order == 'duplicate':
            # the sim resends a state whose command it has not received: send it again
            self.rejections.reject('states', 'duplicate')
            if self.last_command is not None and self.last_command[0] == stamp:
                self.counts['resent_commands'] += 1
                self.counter.publish(self.command_pub, self.last_command[1])
            return
        if order in ('old', 'future'):
            self.rejections.reject('states', f'{order}_stamp')
            return
        if order == 'restart':
            self._restart(stamp)
        self.state_order.accept(stamp, published)
        if self._last_published is not None and published > self._last_published:
            self.state_intervals.append(published - self._last_published)
        self._last_published = published
        self.pending_states[stamp] = (msg, now)
        self._process()

    def _restart(self, stamp):
        """The state stream started again (a restarted sim): start again from sample 0."""
        self.counts['restarts'] += 1
        self.get_logger().warn(f'/joint_states restarted at stamp {stamp} ns: new controller '
                               'core, sample 0')
        self.pending_states.clear()
        self.snapshots.clear()
        self.sample = 0
        self.last_command = None
        self.u_sent = None
        self.revision.discard()
        self._revisable = None
        self.core = LoqController(
            self.config, self.reference,
            model=self.oracle.model if self.oracle is not None else None)
        self._checkpoint()

    def on_weights(self, msg):
        snapshot, problem = snapshot_problem(msg, self.config.n_joints, self.config.n_joints)
        if problem is not None:
            self.rejections.reject('snapshots', problem)
            self.throttled.warn('snapshots', f'/sernn/weights rejected ({problem})')
            return
        if snapshot.stamp_ns in self.snapshots:
            self.counts['duplicate_snapshots'] += 1     # the first for a sample is used
            return
        self._remember(snapshot)
        self._process()
        if self._revisable is not None and self._revisable[0] == snapshot.stamp_ns:
            self._revise(snapshot)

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
                wait = self._snapshot_wait() if self.realtime else self.params['snapshot_timeout']
                if not newer_state and waited < wait:
                    if self.realtime and wait < float('inf'):
                        self._arm_wait(wait - waited)
                    return
                snapshot = self._fallback_snapshot(stamp)
            del self.pending_states[stamp]
            # realtime: a newer state is waiting; this command would miss its deadline
            send = not (self.realtime and self.pending_states)
            self._command(stamp, msg, snapshot, send, received)

    def on_timeout_check(self):
        if self.pending_states:
            self._process()

    def _snapshot_wait(self):
        """Realtime wait [s]: ``snapshot_wait`` x the period between states on the wall
        clock (the median of the last intervals, so that one late state does not count).
        Before the first interval (state 0) the period is unknown (a slowed sim, a
        real robot): a wait ends with the snapshot or with the next state."""
        if self.params['snapshot_wait'] <= 0.0:
            return 0.0
        if not self.state_intervals:
            return float('inf')
        return self.params['snapshot_wait'] * np.median(self.state_intervals) * 1e-9

    def _arm_wait(self, remaining_s):
        self.wait_timer.timer_period_ns = max(int(remaining_s * 1e9), 100_000)
        self.wait_timer.reset()

    def on_wait_expired(self):
        self.wait_timer.cancel()
        self._process()

    def _fallback_snapshot(self, stamp):
        """Newest snapshot not older than max_snapshot_age samples, else None."""
        limit_ns = self.params['max_snapshot_age'] * self.config.Ts * 1e9
        for snap_stamp in reversed(self.snapshots):
            if snap_stamp <= stamp and stamp - snap_stamp <= limit_ns + 1:
                previous = stamp - snap_stamp <= self.config.Ts * 1e9 + 1
                self.counts['previous_snapshots' if self.realtime and previous
                            else 'stale_snapshots'] += 1
                return self.snapshots[snap_stamp]
        self.counts['no_snapshot'] += 1
        return None

    def _command(self, stamp, msg, snapshot, send=True, received=None):
        k = self.sample
        if self.oracle is not None:
            self.oracle.at_sample(k)
        y = np.asarray(msg.velocity, dtype=float)
        position = None
        if self.config.position_source == 'measured':
            position = np.asarray(msg.position, dtype=float)
        if snapshot is not None and 'measurement_rejected' in snapshot.matrices:
            self.counts['flagged_snapshots'] += 1
        inputs = {'ydot_k': y, 'position_k': position, 'u_acting': self.u_sent}
        u = self.core.compute(k, snapshot=snapshot, **inputs)
        self.sample += 1
        command = encode_command(u, stamp, self.source)
        self.last_command = (stamp, command)
        revising = self._revising()
        if revising:
            own = snapshot is not None and snapshot.stamp_ns == stamp
            self.revision.computed(k, own and send, **inputs)
            if self._revisable is not None:
                self.counts['unrevised_commands'] += 1    # its snapshot never came in time
            self._revisable = (stamp, received, msg.header, y) \
                if self.revision.pending(k) and send else None
        if self.realtime and send:
            self._send(u, command)        # realtime: the command first (its deadline)
        # reference(k+1) before the command in lockstep: the identifier needs it for
        # state k+1, which follows u(k)
        self._publish_reference(k + 1, stamp + round(self.config.Ts * 1e9))
        if not self.realtime:
            self._send(u, command)
        elif not send:
            self.counts['skipped_commands'] += 1
        self._publish_estimate(msg.header, y, u)
        if not self.pending_states:
            self._checkpoint()            # after the send: off the critical path

    def _revision_on(self):
        """``command_revision`` (:mod:`.command_revision`): realtime LOQ only; auto: on
        at a real-time scheduling priority (:mod:`sernn_node_common.thread_priority`)."""
        choice = self.params['command_revision']
        if choice == 'auto':
            choice = 'on' if running_at_realtime_priority() else 'off'
        return self.realtime and self.config.mode == 'loq' and choice == 'on'

    def _revising(self):
        return self.revising and self.params['revision_window'] > 0.0

    def _checkpoint(self):
        if self._revising():
            self.revision.checkpoint(self.core)

    def _publish_estimate(self, header, y, u):
        """Y(k), y(k) and u(k) of the sample just computed (its header)."""
        self.counter.publish(self.estimate_pub, JointState(
            header=header, name=self.joint_names,
            position=array.array('d', self.core.last['Y'].tobytes()),
            velocity=array.array('d', y.tobytes()), effort=array.array('d', u.tobytes())))

    def _revise(self, snapshot):
        """Snapshot k after u(k) was sent without it: u(k) again, if still in time (the
        estimate again too, with the revised u(k): a bag then holds what acted)."""
        stamp, received, header, y = self._revisable
        self._revisable = None
        waited = (self.wall.now().nanoseconds - received) * 1e-9
        # before state 1 the period is unknown: until state 1 arrives (as _snapshot_wait)
        period = np.median(self.state_intervals) * 1e-9 if self.state_intervals \
            else float('inf')
        in_time = not self.pending_states and waited < self.params['revision_window'] * period
        revised = self.revision.revise(self.sample - 1, snapshot) if in_time else None
        if revised is None:
            self.counts['unrevised_commands'] += 1
            return
        self.core, u = revised
        command = encode_command(u, stamp, self.source)
        self.last_command = (stamp, command)
        self._send(u, command)
        self.counts['revised_commands'] += 1
        self._publish_estimate(header, y, u)
        self._checkpoint()

    def _send(self, u, command):
        self.u_sent = u
        self.counter.publish(self.command_pub, command)

    # -- diagnostics -------------------------------------------------------------

    def publish_diagnostics(self):
        now = time.monotonic()
        start, start_samples = self._rate_start
        rate = (self.sample - start_samples) / max(now - start, 1e-9)
        self._rate_start = (now, self.sample)
        values = {'mode': self.config.mode, 'preset': self.params['preset'],
                  'loop_mode': self.params['loop_mode'],
                  'delay_compensation': self.config.delay_compensation,
                  'phase': self.core.phase, 'samples': self.sample,
                  'step_rate_hz': f'{rate:.1f}',
                  'missing_snapshots': self.core.missing_snapshot_count,
                  'non_finite_commands': self.core.nonfinite_count, **self.counts,
                  'rejected_states': self.rejections.total('states'),
                  'rejected_snapshots': self.rejections.total('snapshots'),
                  **self.rejections.as_values()}
        status = DiagnosticStatus(
            name=f"{self.get_fully_qualified_name().lstrip('/')}: controller", hardware_id='sernn')
        degraded = self.counts['stale_snapshots'] + self.counts['no_snapshot'] \
            + self.rejections.total()
        status.level = DiagnosticStatus.WARN if degraded else DiagnosticStatus.OK
        status.message = f'phase {self.core.phase}' + (
            f' ({degraded} degraded inputs)' if degraded else '')
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self.counter.publish(self.diagnostics_pub, array)

    def write_statistics(self):
        self.counter.write(self.params['statistics_file'], samples=self.sample, **self.counts,
                           **self.rejections.as_values())


def main(args=None):
    spin_node(LoqControllerNode, 'loq_controller', args)


if __name__ == '__main__':
    main()
