"""``sernn_ident``: online SERNN identification of the arm, as a ROS 2 node.

A thin adapter over :mod:`sernn_ident.network`.  Topics (remappable):

``/joint_states`` (sensor_msgs/JointState, in)
    sample k: measured velocity y(k) and the torque applied over the last
    step, u(k-1).
``/sernn/weights`` (std_msgs/Float64MultiArray, out)
    one snapshot per accepted sample, encoded by
    :mod:`sernn_node_common.weight_snapshot`, stamped with sample k's header stamp.
``/sernn/prediction`` (sensor_msgs/JointState, out)
    yhat(k+1) in ``velocity``, stamped with sample k (the sample it was
    predicted from), published once u(k) is known (with sample k+1).
``/loq_controller/reference`` (sensor_msgs/JointState, in; only with the
averaged forgetting signal, ``vff_signal: averaged``)
    y_des(k) of eq. 7.6 in ``velocity``: the reference whose stamp equals
    sample k's (to 1 us, for rounding).  Sample k waits for it only while it
    can still come (the rule of :meth:`SernnIdentNode._reference_may_come`):
    not once a newer reference (by at most ``FUTURE_WINDOW_S``) has arrived
    (one controller publishes them in stamp order, one sample ahead: y_des(k)
    will not come; e.g. a controller that started on a later sample than
    this node), not while no reference publisher exists, and at most
    ``reference_timeout``; then it updates without y_des (counted,
    ``missing_references``).  The ``/joint_states`` subscription is made
    once the reference subscription is matched with a publisher (or after
    ``reference_timeout`` without one, with a warning): the sim, which
    waits for its state readers, then cannot start the loop before
    reference(0) can reach this node (a start-up race: sample 0 updated
    without y_des(0) under load, a run unequal to the in-process loop).
``/diagnostics`` (diagnostic_msgs/DiagnosticArray, out)

Topic names are relative (``joint_states``, ``sernn/weights``, ...: they
follow the node's namespace); ``/diagnostics`` is absolute, as in ROS.

Services (run-time control as recursive estimators offer it; not in the thesis):

``~/reset`` (std_srvs/Trigger)
    weights back to their initial values and every covariance to ``p0 I``
    (``Q = 0``, the first forgetting factor); the recurrent signals stay.
``~/reset_covariance`` (std_srvs/Trigger)
    the covariances only; the weights stay.
``~/enable_adaptation`` (std_srvs/SetBool)
    ``false`` freezes the weights, covariances and forgetting factors (the
    network still predicts and publishes snapshots); ``true`` resumes.
    ``adaptation``, ``weight_resets`` and ``covariance_resets`` in
    ``/diagnostics`` show the state.

Per sample k, :meth:`sernn_ident.guarded_step.GuardedIdentifier.step` (the
step the in-process loop runs too): ``predict(u(k-1))`` gives yhat(k), then
``update(y(k))`` trains on it (docs/method.md 4, "Order of one online step").

Every input is checked before it touches any state
(:mod:`sernn_node_common.message_checks`): names equal to ``joint_names``
(which size the network; nothing is sized from a message), one finite
value per joint, ``|y| <= max_abs_velocity``, ``|u| <= max_abs_effort``;
stamps by :class:`~sernn_node_common.message_checks.StampOrder`.  Rejected
messages are counted per cause in ``/diagnostics``
(``rejected_measurements.<cause>``, ``rejected_references.<cause>``).  A
rejected measurement whose stamp would be next still gets a snapshot: the
kept weights, with a block ``measurement_rejected`` = 1 (``flagged_snapshots``).
A duplicate of the last used state (the sim resends it while its command
is missing) gets the same snapshot again, without a second update
(``resent_snapshots``).  An update that leaves non-finite or exploding
weights or covariance is undone (the last good state is restored), counted,
and never published: the snapshot of that sample carries the restored weights.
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
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import SetBool, Trigger

from sernn_ident.config import load_preset
from sernn_ident.guarded_step import GuardedIdentifier
from sernn_ident.network import build_network
from sernn_ident.node_parameters import PARAMETERS
from sernn_ident.scaling import delayed_size
from sernn_ident.weights import initial_weights
from sernn_node_common.executor import create_subscription_with_info
from sernn_node_common.lifecycle import PublicationCounter, spin_node
from sernn_node_common.ros_parameters import (NodeParameterError, add_set_callback,
                                              declare_table, warn_undeclared)
from sernn_node_common.message_checks import (FUTURE_WINDOW_S, QUIET_S, Rejections,
                                              StampOrder, joint_state_problem)
from sernn_node_common.stamps import source_time_ns, stamp_to_ns
from sernn_node_common.throttled_log import ThrottledLog
from sernn_node_common.weight_snapshot import encode_snapshot


class SernnIdentNode(Node):
    """Feeds /joint_states to a SERNN (single layer by default), publishes its weights."""

    def __init__(self):
        super().__init__('sernn_ident')
        self.params = declare_table(self, PARAMETERS)
        add_set_callback(self, PARAMETERS, self._on_parameter_change)
        warn_undeclared(self)
        try:
            self.config = load_preset(self.params['preset'])
        except (ValueError, OSError) as error:
            raise NodeParameterError(
                f"parameter 'preset' = {self.params['preset']!r} is invalid: {error}") from None
        try:
            overrides = yaml.safe_load(self.params['preset_overrides']) or {}
            if not isinstance(overrides, dict):
                raise ValueError('expected a YAML mapping')
            for key in ('scaling', 'output_range', 'input_range'):
                if self.params[key]:
                    overrides[key] = yaml.safe_load(self.params[key])
            self.config = self.config.replace(**overrides)
        except (ValueError, yaml.YAMLError) as error:
            raise NodeParameterError(
                f"parameter 'preset_overrides' = {self.params['preset_overrides']!r} is "
                f'invalid: {error}') from None
        self.joint_names = self.params['joint_names']   # the configured joint set: sizes
        self._build_network(len(self.joint_names))
        self.previous_effort = None  # u(k-1) of the last accepted sample
        self.pending_prediction = None   # (stamp of sample k-1, yhat(k)) waiting for u(k-1)
        self.samples = 0
        self.rejections = Rejections()
        self.throttled = ThrottledLog(self.get_logger())     # per-message warnings
        self.state_order = StampOrder(FUTURE_WINDOW_S * 1e9, QUIET_S * 1e9)
        self.flagged_snapshots = 0
        self.resent_snapshots = 0
        self.restarts = 0
        self.last_snapshot = None    # (stamp_ns, message) of the last published snapshot
        self.errors = []
        self.counter = PublicationCounter('sernn_ident')
        self._rate_start = (time.monotonic(), 0)

        # Keep all: a replay "as fast as the subscribers take them" must not
        # overrun the identifier (DDS flow control holds the player back).
        qos = QoSProfile(depth=100, history=HistoryPolicy.KEEP_ALL,
                         reliability=ReliabilityPolicy.RELIABLE)
        self.weights_pub = self.create_publisher(Float64MultiArray, 'sernn/weights', qos)
        self.prediction_pub = self.create_publisher(JointState, 'sernn/prediction', qos)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self._state_qos = qos
        self.weight_resets = 0
        self.covariance_resets = 0
        self.create_service(Trigger, '~/reset', self._on_reset)
        self.create_service(Trigger, '~/reset_covariance', self._on_reset_covariance)
        self.create_service(SetBool, '~/enable_adaptation', self._on_enable_adaptation)
        self.needs_reference = self.config.vff_signal == 'averaged'
        self.pending = OrderedDict()     # stamp_ns -> (msg, wall ns received)
        self.references = OrderedDict()  # stamp_ns -> desired velocity y_des
        self.newest_reference = None     # newest stamp kept
        self.missing_references = 0
        self.state_subscription = None
        if self.needs_reference:
            reference_qos = QoSProfile(depth=100, history=HistoryPolicy.KEEP_ALL,
                                       reliability=ReliabilityPolicy.RELIABLE,
                                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
            self.reference_subscription = self.create_subscription(
                JointState, 'loq_controller/reference', self.on_reference, reference_qos)
            self.reference_topic = self.reference_subscription.topic_name
            steady = Clock(clock_type=ClockType.STEADY_TIME)
            self.create_timer(0.005, self._process_pending, clock=steady)
            self._start_wall = time.monotonic()
            self._subscribe_timer = self.create_timer(0.01, self._subscribe_states,
                                                      clock=steady)
        else:
            self._subscribe_states()
        # On the node clock: with use_sim_time, diagnostics follow the simulation
        # (the same messages in equal runs, none once the sim has stopped).
        self.diagnostics_timer = self.create_timer(
            self.params['diagnostics_period'], self.publish_diagnostics)
        c = self.config
        self.get_logger().info(
            f"preset {self.params['preset']!r}: {c.network}, {c.estimator}, {c.forgetting} "
            f'forgetting ({c.vff_signal} signal), reset every {c.reset_period}, scaling '
            f'{c.scaling}; waiting for /joint_states')

    # -- parameters ----------------------------------------------------------

    def _on_parameter_change(self, name, value):
        self.params[name] = value
        if name == 'diagnostics_period':
            self.diagnostics_timer.cancel()
            self.diagnostics_timer = self.create_timer(value, self.publish_diagnostics)

    # -- services ------------------------------------------------------------

    def _on_reset(self, request, response):
        self.identifier.reset(weights=True, covariance=True)
        self.weight_resets += 1
        self.covariance_resets += 1
        response.success = True
        response.message = (f'weights back to {self.params["initial_weights"]!r}, covariance '
                            f'to p0 I (p0 = {self.config.p0}) at sample {self.samples}')
        self.get_logger().info(f'reset: {response.message}')
        return response

    def _on_reset_covariance(self, request, response):
        self.identifier.reset(weights=False, covariance=True)
        self.covariance_resets += 1
        response.success = True
        response.message = f'covariance to p0 I (p0 = {self.config.p0}) at sample {self.samples}'
        self.get_logger().info(f'reset_covariance: {response.message}')
        return response

    def _on_enable_adaptation(self, request, response):
        self.identifier.adapting = bool(request.data)
        response.success = True
        response.message = (f"adaptation {'enabled' if request.data else 'disabled'} at "
                            f'sample {self.samples}')
        self.get_logger().info(response.message)
        return response

    def _subscribe_states(self):
        """Subscribe /joint_states (averaged signal: once a reference publisher is matched)."""
        if self.needs_reference:
            matched = self.reference_subscription.get_publisher_count() > 0
            waited = time.monotonic() - self._start_wall
            if not matched and waited < self.params['reference_timeout']:
                return
            self._subscribe_timer.cancel()
            if not matched:
                self.get_logger().warn(
                    f'no publisher of {self.reference_topic} after {waited:.1f} s '
                    '(reference_timeout): taking /joint_states without one')
        self.state_subscription = create_subscription_with_info(
            self, JointState, 'joint_states', self.on_joint_states, self._state_qos)

    # -- measurement validation ----------------------------------------------

    @property
    def rejected(self):
        """Measurements rejected, all causes."""
        return self.rejections.total('measurements')

    def _problem(self, msg):
        """Why a /joint_states message may not be used (None: usable)."""
        return joint_state_problem(
            msg, self.joint_names, {'velocity': self.params['max_abs_velocity'],
                                    'effort': self.params['max_abs_effort'], 'position': None},
            required=('velocity', 'effort'))

    def _build_network(self, n):
        initial = initial_weights(self.params['initial_weights'], n,
                                  seed=self.params['initial_weights_seed'],
                                  scale=self.params['initial_weights_scale'],
                                  n_delayed=delayed_size(n, n, self.config.order_y,
                                                         self.config.order_u))
        self.net = build_network(n, n, config=self.config, initial_weights=initial)
        self.identifier = GuardedIdentifier(self.net, self.params['weight_limit'],
                                            self.params['covariance_trace_limit'])

    # -- the online step -----------------------------------------------------

    def on_reference(self, msg):
        if self._store_reference(msg):
            self._process_pending()

    def _store_reference(self, msg):
        """Check and keep the y_des of one reference message; True if it was kept."""
        problem = joint_state_problem(
            msg, self.joint_names, {'velocity': self.params['max_abs_velocity'],
                                    'position': None, 'effort': None},
            required=('velocity',))
        if problem is not None:
            self.rejections.reject('references', problem)
            self.throttled.warn('references', f'{self.reference_topic} rejected ({problem})')
            return False
        stamp = stamp_to_ns(msg.header.stamp)
        if stamp in self.references:
            self.rejections.reject('references', 'duplicate')   # the first one is kept
            return False
        self.references[stamp] = np.asarray(msg.velocity, dtype=float)
        if self.newest_reference is None or stamp > self.newest_reference:
            self.newest_reference = stamp
        while len(self.references) > 1000:
            self.references.popitem(last=False)
        return True

    def _take_delivered_references(self):
        """Keep every reference DDS has delivered but the executor has not dispatched."""
        sub = self.reference_subscription
        while True:
            with sub.handle:
                taken = sub.handle.take_message(sub.msg_type, sub.raw)
            if taken is None:
                return
            self._store_reference(taken[0])

    def _reference_for(self, stamp):
        """y_des of the reference stamped ``stamp`` (to 1 us, for rounding); None if none."""
        for ref_stamp in reversed(self.references):
            if abs(ref_stamp - stamp) <= 1000:
                return self.references[ref_stamp]
        return None

    def _reference_may_come(self, stamp, received_ns):
        """Whether y_des of the sample stamped ``stamp`` can still arrive (then it waits).

        Not once a reference newer than ``stamp`` (by at most ``FUTURE_WINDOW_S``:
        a stray far-future one ends no wait) has arrived: one controller publishes
        them in stamp order.  Not while no publisher of the reference exists (in the
        graph or matched).  Not after ``reference_timeout`` wall seconds.
        """
        newest = self.newest_reference
        if newest is not None and stamp + 1000 < newest <= stamp + FUTURE_WINDOW_S * 1e9:
            return False
        if (self.reference_subscription.get_publisher_count() == 0
                and self.count_publishers(self.reference_topic) == 0):
            return False
        waited = (time.monotonic_ns() - received_ns) * 1e-9
        return waited < self.params['reference_timeout']

    def on_joint_states(self, msg, info):
        """Check the message and its stamp (:class:`StampOrder`) before it touches anything.

        A duplicate of the last used state gets its snapshot again (a resend
        by the sim); a state whose content is rejected but whose stamp would
        be next gets the current weights, flagged ``measurement_rejected``,
        so that the controller does not wait for them.
        """
        stamp = stamp_to_ns(msg.header.stamp)
        now = time.monotonic_ns()
        # "quiet" is judged on the publication times (a backlog here is not a quiet source)
        published = source_time_ns(info, time.time_ns())
        order = self.state_order.classify(stamp, published)
        problem = self._problem(msg)
        if problem is None and order == 'duplicate':
            self.rejections.reject('measurements', 'duplicate')
            if self.last_snapshot is not None and self.last_snapshot[0] == stamp:
                self.resent_snapshots += 1
                self.counter.publish(self.weights_pub, self.last_snapshot[1])
            return
        if problem is None and order in ('old', 'future'):
            problem = f'{order}_stamp'
        if problem is None and stamp in self.pending:
            problem = 'duplicate'
        if problem is not None:
            self.rejections.reject('measurements', problem)
            self.throttled.warn(
                'measurements', f'/joint_states rejected ({problem}; expected joints '
                f'{self.joint_names}, finite, within max_abs_velocity/max_abs_effort); '
                f'weights kept, {self.rejected} rejected')
            if problem != 'joint_names' and order in ('first', 'next') \
                    and not self.pending:
                self._publish_snapshot(stamp, flagged=True)
            return
        if order == 'restart':
            self.restarts += 1
            self.get_logger().warn(f'/joint_states restarted at stamp {stamp} ns: weights '
                                   'kept, u(k-1) forgotten')
            self.pending.clear()
            self.previous_effort = None
            self.pending_prediction = None
        self.state_order.accept(stamp, published)
        if not self.needs_reference:
            self._step(msg, None)
            return
        self.pending[stamp] = (msg, now)
        self._process_pending()

    def _process_pending(self):
        """Update on the waiting states in order, each once its y_des(k) is known."""
        while self.pending:
            stamp, (msg, received) = next(iter(self.pending.items()))
            y_des = self._reference_for(stamp)
            if y_des is None:
                # After a stall the executor may hand over a newer state (or this timer)
                # before the reference that is already delivered: take those first.
                self._take_delivered_references()
                y_des = self._reference_for(stamp)
            # Wait even if newer states are queued (a lockstep replay sends them in
            # bursts): updating without a y_des that can still come changes the result.
            if y_des is None and self._reference_may_come(stamp, received):
                return
            if y_des is None:
                self.missing_references += 1
                self.throttled.warn(
                    'missing_reference', f'no reference for the sample stamped {stamp} ns: '
                    f'updating without y_des ({self.missing_references} so far)')
            del self.pending[stamp]
            self._step(msg, y_des)

    def _step(self, msg, y_des):
        """The online step on sample k (see the module docstring); ``msg`` was checked."""
        y = np.asarray(msg.velocity, dtype=float)
        u_previous = np.asarray(msg.effort, dtype=float)
        stamp = msg.header.stamp
        yhat = self.identifier.step(y, u_previous if self.previous_effort is not None else None,
                                    y_des=y_des)
        if self.identifier.recovered:
            self.get_logger().error(
                f'estimator diverged at sample {self.samples}; restored the last good '
                f'state ({self.recoveries} recoveries)')
        self.previous_effort = u_previous
        prediction_stamp, self.pending_prediction = self.pending_prediction, stamp
        if self.net.sample_count > 1:
            self.errors.append(float(np.sqrt(np.mean(self.net.prediction_error ** 2))))
            del self.errors[:-self.params['error_window']]
        self._publish_snapshot(stamp_to_ns(stamp))      # first: the controller waits for it
        if yhat is not None:
            # yhat(k) from x_o(k-1) = [y(k-1); u(k-1); E_o(k-1)]
            self._publish_prediction(prediction_stamp, yhat)

    def _publish_snapshot(self, stamp_ns, flagged=False):
        """The snapshot of the sample stamped ``stamp_ns`` (header sample = count so far)."""
        matrices = self.identifier.snapshot()
        if flagged:
            self.flagged_snapshots += 1
            matrices['measurement_rejected'] = np.ones(1)
        msg = encode_snapshot(self.samples, stamp_ns, matrices)
        self.last_snapshot = (stamp_ns, msg)
        self.counter.publish(self.weights_pub, msg)
        self.samples += 1

    @property
    def recoveries(self):
        """Updates undone by the divergence guard."""
        return self.identifier.recoveries if self.identifier is not None else 0

    def _publish_prediction(self, stamp, yhat):
        if stamp is None:
            return
        msg = JointState()
        msg.header.stamp = stamp
        msg.name = self.joint_names
        msg.velocity = [float(v) for v in yhat]
        self.counter.publish(self.prediction_pub, msg)

    # -- diagnostics ---------------------------------------------------------

    def publish_diagnostics(self):
        now = time.monotonic()
        start, start_samples = self._rate_start
        rate = (self.samples - start_samples) / max(now - start, 1e-9)
        self._rate_start = (now, self.samples)
        status = DiagnosticStatus(
            name=f"{self.get_fully_qualified_name().lstrip('/')}: identifier", hardware_id='sernn')
        values = {'samples': self.samples, 'rejected_measurements': self.rejected,
                  'rejected_references': self.rejections.total('references'),
                  **self.rejections.as_values(), 'flagged_snapshots': self.flagged_snapshots,
                  'resent_snapshots': self.resent_snapshots, 'restarts': self.restarts,
                  'missing_references': self.missing_references,
                  'recoveries': self.recoveries, 'step_rate_hz': f'{rate:.1f}',
                  'adaptation': 'enabled' if self.identifier.adapting else 'disabled',
                  'weight_resets': self.weight_resets,
                  'covariance_resets': self.covariance_resets}
        if self.net is not None:
            values['prediction_error_rms'] = (
                f'{np.sqrt(np.mean(np.square(self.errors))):.6g}' if self.errors else 'n/a')
            values['clipped_inputs'] = self.net.clip_count
            for layer, gamma in self.net.forgetting.items():
                values[f'forgetting_{layer}'] = ' '.join(f'{g:.4f}' for g in np.ravel(gamma))
            for layer, trace in self.net.covariance_trace.items():
                values[f'covariance_trace_{layer}'] = ' '.join(
                    f'{t:.4g}' for t in np.ravel(trace))
        status.level = DiagnosticStatus.OK
        status.message = 'identifying' if self.net is not None else 'waiting for /joint_states'
        if not self.identifier.adapting:
            status.message += ', adaptation disabled'
        if self.rejected or self.recoveries:
            status.level = DiagnosticStatus.WARN
            status.message += f' ({self.rejected} rejected, {self.recoveries} recoveries)'
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self.counter.publish(self.diagnostics_pub, array)

    def write_statistics(self):
        self.counter.write(self.params['statistics_file'], samples=self.samples,
                           rejected_measurements=self.rejected, recoveries=self.recoveries,
                           missing_references=self.missing_references,
                           **self.rejections.as_values())


def main(args=None):
    spin_node(SernnIdentNode, 'sernn_ident', args)


if __name__ == '__main__':
    main()
