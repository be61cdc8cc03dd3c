"""``puma_sim``: the simulated PUMA arm as a ROS 2 node (a thin adapter).

The physics is :class:`puma_sim.simulator.ArmSimulator`; this module turns
messages into arrays, calls it, and publishes.

Topics (names remappable)
-------------------------
Names as in the root namespace: they are relative and follow the node's
namespace, except ``/clock`` and ``/diagnostics`` (remap ``/clock`` per arm).

``/joint_states`` (sensor_msgs/JointState, published)
    ``name`` = ``joint_names``; ``velocity`` = measured (noisy) qd(k) [rad/s];
    ``effort`` = torque applied over the last step k-1 -> k, after saturation
    [N m] (zeros at k = 0); ``position`` = measured q(k) [rad] only if
    ``publish_position`` (else empty).  ``header.stamp`` = sim time k Ts.
``/puma/ground_truth`` (sensor_msgs/JointState, published)
    true q(k), qd(k), and the same effort; for evaluation only.
``/clock`` (rosgraph_msgs/Clock, published)
    sim time k Ts, once per sample (other nodes run with ``use_sim_time``).
``/diagnostics`` (diagnostic_msgs/DiagnosticArray)
    one status ``puma_sim``: mode, state, sample, saturation counts, rejected,
    unsolicited and held commands, safe stops, step rate (wall clock),
    payload, seed.  realtime: every ``diagnostics_period`` wall seconds.
    lockstep: every ``diagnostics_period`` of *sim* time (same count and
    stamps in equal runs; only ``step_rate_hz`` differs), plus, on the wall
    clock, while the sim makes no progress (startup wait; WARN "waiting for
    command u(k)" when a command is missing); and once at the end.
``/effort_controller/commands`` (std_msgs/Float64MultiArray, subscribed)
    ros2_control forward-command layout (``data`` = n joint torques [N m]
    in ``joint_names`` order) plus the labels of
    :mod:`sernn_node_common.command`: the stamp of the state it answers and
    its sender.  Each command is checked
    (:func:`sernn_node_common.message_checks.command_problem`: size, finite,
    ``|u| <= 10 x effort_limit``; below that torques are saturated to the
    limit and counted) and its stamp judged; a rejected command never steps
    the sim and is counted per cause as ``rejected_commands.<cause>``:
    ``size``, ``non_finite``, ``bound``, ``unstamped``, ``foreign_source``,
    ``duplicate`` (the stamp already answered: a resend), ``old``,
    ``future``, ``unsolicited`` (before state 0 or after the last state).
    In realtime a second command of the answered stamp from the bound source
    is a *revision*, not a duplicate: it replaces the first before that is
    latched (``revised_commands``), after it it is dropped (``late_revisions``).

All topics are reliable and keep-all (a slow reader holds the writer back by
DDS flow control; no sample is dropped).

Modes
-----
``lockstep`` (deterministic; the default)
    1. Startup: wait until ``/joint_states`` has ``min_state_subscribers``
       matched subscribers and the command topic has a publisher, or until
       ``startup_timeout`` wall seconds have passed (0 = no limit; then with
       a warning), and publish state 0.  State 0 is published once: a node
       that subscribes later misses it (so set ``min_state_subscribers`` to
       the number of consumers, e.g. 3 for identifier, controller, recorder,
       and ``min_truth_subscribers`` to 1 for a recorder: the graph can show
       its ground-truth subscription only after its state subscription).
    2. **Which command is u(k)**: the first valid command whose stamp is
       state k's stamp, from the bound source.  The source is bound by the
       first such command; a command of another source is rejected
       (``foreign_source``) unless the bound source has sent no accepted
       command for ``QUIET_S`` wall seconds (another controller taking
       over; a restarted one keeps its node name, the source), which
       rebinds (counted, ``source_changes``).  The sim then steps with it
       and publishes state k+1.  While no valid u(k) has come, state k is
       published again every ``RESEND_PERIOD_S`` wall seconds (counted,
       ``resent_states``), so that a node that (re)started and missed it,
       or that rejected it, answers; the same stamp is a duplicate to a node
       that already used it (see :class:`sernn_node_common.message_checks.StampOrder`).
    3. After the final sample K = round(duration / Ts) (``duration`` > 0) is
       published, the node waits for its reliable messages to be
       acknowledged and exits with status 0.
``realtime``
    Startup as in lockstep (1.), then a wall timer of period
    ``Ts / speed_factor``, started with state 0, steps the sim, one sample a
    tick (a tick that comes more than 1.5 periods after the previous one is
    counted, ``overrun_ticks``: the sim then runs slower than the wall
    clock, it never skips samples).  A command is accepted if valid, stamped
    and from the bound source (same rules as lockstep) and its stamp is one of
    the last ``MAX_LATE_SAMPLES`` states.  Which accepted command acts over
    which period is the rule of :mod:`puma_sim.command_latch`
    (``command_delay``, default 1: the command computed from state k acts
    over k+1 -> k+2, as on a real robot; its deadline is the tick that
    publishes state k+1).  A period whose due command has not arrived holds
    the last command (``held_commands``) or applies the newest, older one
    (``applied_late``); both are ``missed_deadlines``, and /diagnostics is
    WARN for a report period in which a deadline was missed.  A command
    received after its deadline is ``late_commands`` (largest lateness in
    samples: ``max_command_lateness``).  Each accepted command's
    sense-to-command latency (receipt minus the wall time its state was
    published) goes to the ``statistics_file`` (``realtime``), which
    ``sernn-experiment run`` summarises.  Safe stop:
    when no valid command has arrived for ``command_timeout`` seconds of sim
    time (``command_timeout / speed_factor`` wall seconds; default 0.05 s, 5
    periods at 100 Hz: holding a torque for 0.5 s let the arm run away after a
    stall, docs/method.md section 8)
    (and before the first command), the sim steps with ``safe_stop``:
    ``brake`` (default; joint brakes engaged, qd = 0 and q held, zero motor
    torque, like the PUMA's power-off brakes) or ``zero_torque``; the applied
    command is forgotten.  A new valid command releases the stop once latched.
    Each entry into the stop after running is counted (``safe_stops``).

Parameters: see :func:`puma_sim.config.parameter_specs`; all declared with
descriptions and ranges, validated at start (an invalid value ends the node
with status 2 and a message naming parameter, value and what is allowed;
parameters of the params file that the node does not declare are named in a
warning).
At run time only the noise variances may change; other changes are refused.
"""

import array
import sys
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.task import Future
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from sernn_node_common.command import command_header
from sernn_node_common.lifecycle import PublicationCounter, spin_node
from sernn_node_common.message_checks import (MAX_LATE_SAMPLES, PLAUSIBLE_TORQUE_RATIO, QUIET_S,
                                              RESEND_PERIOD_S, Rejections, command_problem)
from sernn_node_common.parameter_table import STATISTICS_FILE
from sernn_node_common.ros_parameters import add_set_callback, declare_table, warn_undeclared
from sernn_node_common.stamps import ns_to_stamp, sample_stamp_ns
from sernn_node_common.throttled_log import ThrottledLog
from std_msgs.msg import Float64MultiArray

from .command_latch import CommandLatch
from .config import ARM_PARAMETERS, SimulatorConfig, arm_of, parameter_specs
from .simulator import ArmSimulator

EXIT_OK = 0
#: Reliable and keep-all: a slow reader (a recorder) holds the writer back through
#: DDS flow control instead of losing samples (SPEC: recording loses nothing).
RELIABLE = QoSProfile(depth=100, history=HistoryPolicy.KEEP_ALL,
                      reliability=ReliabilityPolicy.RELIABLE)


#: Parameters of the node that are not simulator options (SimulatorConfig).
NODE_ONLY_PARAMETERS = ('statistics_file',)


class PumaSimNode(Node):
    """The ``puma_sim`` node; see the module docstring for its contract."""

    def __init__(self):
        super().__init__('puma_sim')
        self.config = self._declare_and_validate()
        self.counter = PublicationCounter('puma_sim')
        self.sim = ArmSimulator(self.config)
        self.done = Future()
        self._last_command_wall = None
        self.latch = CommandLatch(self.sim.n, self.config.command_delay)
        self._published_walls = {}        # realtime: sample -> wall time it was published
        self._tick_wall = None            # realtime: wall time of the last tick
        self.overrun_ticks = 0            # realtime: ticks > 1.5 periods after the previous
        self._warned_missed = 0           # missed deadlines at the last diagnostics
        self.rejections = Rejections()
        self.throttled = ThrottledLog(self.get_logger())     # per-message warnings
        self._source = None               # the bound commander (sernn_node_common.command)
        self._source_wall = None          # wall time of its last accepted command
        self._command_stamp = None        # stamp answered by the last accepted command
        self.source_changes = 0
        self.resent_states = 0
        self._published_wall = None       # wall time state k was (last) published
        self.safe_stops = 0
        self._state = 'waiting'
        # realtime: u(0) is due at the first tick; until it is applied, a late or missing
        # first command counts as a missed deadline (the start-up brakes are not a safe stop)
        self._first_command_due = True
        self._started = False
        self._start_wall = time.monotonic()
        self._rate_mark = (self._start_wall, 0)
        self._step_rate = 0.0

        self.state_pub = self.create_publisher(JointState, 'joint_states', RELIABLE)
        self.truth_pub = self.create_publisher(JointState, 'puma/ground_truth', RELIABLE)
        # (a keep-last-10 /clock writer dropped samples to a busy recorder under load)
        self.clock_pub = self.create_publisher(Clock, '/clock', RELIABLE)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', RELIABLE)
        self.command_sub = self.create_subscription(
            Float64MultiArray, 'effort_controller/commands', self._on_command, RELIABLE)
        add_set_callback(self, parameter_specs(self.config.arm_model, self.arm),
                         self._apply_parameter, self.sim.n)
        warn_undeclared(self)
        self._diag_every = max(1, int(round(self.config.diagnostics_period
                                            / self.config.sample_time)))
        self._k_at_timer = -1
        self._period_ns = sample_stamp_ns(1, self.config.sample_time)
        self.diag_timer = self.create_timer(self.config.diagnostics_period, self._diag_tick)
        self.startup_timer = self.create_timer(0.02, self._startup)
        if self.config.mode == 'lockstep':
            self.resend_timer = self.create_timer(RESEND_PERIOD_S / 5, self._resend_state)
        else:
            period = self.config.sample_time / self.config.speed_factor
            self.step_timer = self.create_timer(period, self._realtime_tick)
            self.step_timer.cancel()          # started with state 0 (_startup)
        self.get_logger().info(
            f'{self.config.arm_model} arm, {self.config.mode} mode, Ts = '
            f'{self.config.sample_time} s, {self.config.integrator} x{self.config.substeps}, '
            f'noise seed {self.sim.seed}, joints {self.sim.joint_names}')

    # --- parameters -----------------------------------------------------

    def _declare_and_validate(self):
        """Declare every parameter (arm_model first: it sets the defaults); validate."""
        arm_specs = parameter_specs()[:len(ARM_PARAMETERS)]
        arm_values = declare_table(self, arm_specs)
        self.arm = arm_of(arm_values)
        specs = parameter_specs(arm_values['arm_model'], self.arm)
        values = declare_table(self, specs[len(ARM_PARAMETERS):], n=self.arm.n)
        self.statistics_file = declare_table(self, [STATISTICS_FILE])['statistics_file']
        return SimulatorConfig.from_dict(dict(values, **arm_values))

    def _apply_parameter(self, name, value):
        if name == 'velocity_noise_variance':
            self.sim.set_noise_variance(velocity=value)
        elif name == 'position_noise_variance':
            self.sim.set_noise_variance(position=value)
        self.get_logger().info(f"'{name}' set to {value}")

    # --- commands -------------------------------------------------------

    @property
    def rejected_commands(self):
        """Commands rejected, all causes."""
        return self.rejections.total('commands')

    def _reject(self, cause, detail=''):
        self.rejections.reject('commands', cause)
        self.throttled.warn(
            'commands', f'rejected command ({cause}{detail}): not stepping on it '
            f'({self.rejected_commands} rejected so far)')

    def _accept_command(self, msg, now):
        """The torques of ``msg`` if the sim may use it now, else None (counted by cause)."""
        problem = command_problem(msg.data, self.sim.n, self.config.effort_limit,
                                  PLAUSIBLE_TORQUE_RATIO)
        if problem is not None:
            self._reject(problem, f'; expected {self.sim.n} finite torques, order '
                         f'{self.sim.joint_names}, got {len(msg.data)} values')
            return None
        stamp, source = command_header(msg)
        if stamp is None or source is None:
            self._reject('unstamped')
            return None
        if not self._started or self.done.done():
            self._reject('unsolicited')
            return None
        current = self._stamp_ns(self.sim.k)
        answered = self._command_stamp
        if stamp > current:
            self._reject('future')
            return None
        if stamp == answered:
            if self.config.mode == 'realtime' and source == self._source:
                self._revision(msg, stamp, now)
                return None
            self._reject('duplicate')
            return None
        lockstep = self.config.mode == 'lockstep'
        if stamp < current and (lockstep or stamp < self._stamp_ns(
                self.sim.k - MAX_LATE_SAMPLES) or (answered is not None and stamp < answered)):
            self._reject('old')
            return None
        if self._source is not None and source != self._source:
            if now - self._source_wall < QUIET_S:
                self._reject('foreign_source', f' {source!r}, bound to {self._source!r}')
                return None
            self.source_changes += 1
            self.get_logger().warn(f'commands now from {source!r} (was {self._source!r})')
        if self._source is None:
            self.get_logger().info(f'commands from {source!r}')
        self._source, self._source_wall = source, now
        self._command_stamp = stamp
        return np.asarray(msg.data, dtype=float)

    def _revision(self, msg, stamp, now):
        """Realtime: a second command for the answered state from the bound source
        replaces the first before its latch, else is counted as late
        (:mod:`puma_sim.command_latch`)."""
        self._source_wall = now
        self.latch.revise(np.asarray(msg.data, dtype=float), int(round(stamp / self._period_ns)))

    def _stamp_ns(self, k):
        return sample_stamp_ns(k, self.config.sample_time)

    def _on_command(self, msg):
        now = time.monotonic()
        command = self._accept_command(msg, now)
        if command is None:
            return
        self._last_command_wall = now
        if self.config.mode == 'lockstep':
            # lockstep: u(k), the command answering state k
            self.sim.step(command)
            self._after_step()
            return
        sample = int(round(self._command_stamp / self._period_ns))
        published = self._published_walls.get(sample)
        latency_ns = -1 if published is None else int((now - published) * 1e9)
        self.latch.receive(command, sample, latency_ns)

    # --- stepping -------------------------------------------------------

    def _subscribers_matched(self):
        """Every subscriber the graph shows is matched on every topic of the sim.

        (A recorder's too: nothing the sim publishes from then on is lost.)
        """
        return all(
            publisher.get_subscription_count() >= self.count_subscribers(publisher.topic_name)
            for publisher in (self.state_pub, self.truth_pub, self.clock_pub, self.diag_pub))

    def _truth_readers(self):
        """Matched subscribers of both the ground-truth and the clock topic (the fewer)."""
        return min(self.truth_pub.get_subscription_count(),
                   self.clock_pub.get_subscription_count())

    def _startup(self):
        subscribers = self.state_pub.get_subscription_count()
        commanders = self.command_sub.get_publisher_count()
        truth_readers = self._truth_readers()
        ready = (subscribers >= self.config.min_state_subscribers and commanders >= 1
                 and truth_readers >= self.config.min_truth_subscribers
                 and self._subscribers_matched())
        waited = time.monotonic() - self._start_wall
        if not ready and not (0 < self.config.startup_timeout < waited):
            return
        if not ready:
            self.get_logger().warn(
                f'startup_timeout: after {waited:.1f} s, {self.state_pub.topic_name} has '
                f'{subscribers} subscriber(s) (want {self.config.min_state_subscribers}) and '
                f'{self.command_sub.topic_name} {commanders} publisher(s) (want 1); '
                f'ground truth and clock {truth_readers} (want '
                f'{self.config.min_truth_subscribers}): publishing state 0 anyway; '
                'waiting for u(0)')
        self.startup_timer.cancel()
        self._started = True
        self._rate_mark = (time.monotonic(), self.sim.k)
        if self.config.mode == 'lockstep':
            self._state = 'running'
        self._publish_state()
        if self.config.mode == 'realtime':
            self.step_timer.reset()           # the wall clock of the run starts at state 0

    def _resend_state(self):
        """Lockstep: state k again while its command is missing (see the module docstring)."""
        if not self._started or self.done.done() or self._published_wall is None:
            return
        if time.monotonic() - self._published_wall >= RESEND_PERIOD_S:
            self.resent_states += 1
            self._published_wall = time.monotonic()
            self.counter.publish(self.state_pub, self._measured)

    def _realtime_tick(self):
        """Step k -> k+1 with the latched command (:mod:`puma_sim.command_latch`)."""
        if self.done.done():
            return
        now = time.monotonic()
        period = self.config.sample_time / self.config.speed_factor
        if self._tick_wall is not None and now - self._tick_wall > 1.5 * period:
            self.overrun_ticks += 1
        self._tick_wall = now
        timed_out = (self._last_command_wall is None
                     or now - self._last_command_wall
                     > self.config.command_timeout / self.config.speed_factor)
        delay = self.config.command_delay
        if delay == 0:
            self.latch.latch(self.sim.k, running=self._deadlines_count(timed_out))
        if timed_out or self.latch.applied_sample is None:
            if timed_out and self._state == 'running':
                self.safe_stops += 1
                self.latch.stop()
                self.get_logger().warn(
                    f'no valid command for {self.config.command_timeout} s: safe stop '
                    f'({self.config.safe_stop})')
            self._state = 'safe_stop'
            if self.config.safe_stop == 'brake':
                self.sim.step_braked()
            else:
                self.sim.step(np.zeros(self.sim.n))
        else:
            if self._state != 'running':
                self.get_logger().info('commands arriving: running')
            self._state = 'running'
            self._first_command_due = False
            self.sim.step(self.latch.applied)
        self._after_step()
        if delay == 1:
            self.latch.latch(self.sim.k - 1, running=self._deadlines_count(timed_out))

    def _deadlines_count(self, timed_out):
        """Whether the latch counts a missing command now: while running, and before
        the first command has acted (its tick is a deadline too)."""
        return (not timed_out and self._state == 'running') or self._first_command_due

    def _after_step(self):
        self._publish_state()
        if self.config.mode == 'lockstep' and self.sim.k % self._diag_every == 0:
            self._publish_diagnostics()
        if self.sim.finished:
            self._state = 'finished'
            self.get_logger().info(f'final sample k = {self.sim.k} reached')
            self._finish(EXIT_OK)

    def _finish(self, code):
        self._publish_diagnostics()
        for publisher in (self.state_pub, self.truth_pub, self.clock_pub, self.diag_pub):
            publisher.wait_for_all_acked(Duration(seconds=2.0))
        if not self.done.done():
            self.done.set_result(code)

    # --- publishing -----------------------------------------------------

    def _stamp(self):
        return ns_to_stamp(sample_stamp_ns(self.sim.k, self.config.sample_time))

    def _publish_state(self):
        self._published_wall = time.monotonic()
        if self.config.mode == 'realtime':
            self._published_walls[self.sim.k] = self._published_wall
            self._published_walls.pop(self.sim.k - MAX_LATE_SAMPLES - 2, None)
        stamp = self._stamp()
        sim = self.sim
        effort = sim.applied_effort.tobytes()
        # array('d'): the message takes it as it is (a list is type-checked value by value)
        measured = JointState()
        measured.header.stamp = stamp
        measured.name = sim.joint_names
        measured.velocity = array.array('d', sim.measured_velocity.tobytes())
        measured.effort = array.array('d', effort)
        position = sim.measured_position
        if position is not None:
            measured.position = array.array('d', position.tobytes())
        truth = JointState()
        truth.header.stamp = stamp
        truth.name = sim.joint_names
        truth.position = array.array('d', sim.q.tobytes())
        truth.velocity = array.array('d', sim.qd.tobytes())
        truth.effort = array.array('d', effort)
        # /joint_states first: it starts the identifier's and the controller's work
        # (each publish costs 0.1-0.2 ms of this process)
        self._measured = measured     # resent (/joint_states only) while u(k) is missing
        self.counter.publish(self.state_pub, measured)
        self.counter.publish(self.clock_pub, Clock(clock=stamp))
        self.counter.publish(self.truth_pub, truth)

    def write_statistics(self):
        """Messages published per topic, to ``statistics_file`` (JSON), if set."""
        realtime = {}
        if self.config.mode == 'realtime':
            # the run's timing (sernn_experiment.realtime_timing summarises it)
            realtime = {'realtime': dict(
                self.latch.as_values(), sample_time=self.config.sample_time,
                speed_factor=self.config.speed_factor,
                command_delay=self.config.command_delay, overrun_ticks=self.overrun_ticks,
                safe_stops=self.safe_stops, commands=self.latch.records)}
        self.counter.write(self.statistics_file, samples=self.sim.k,
                           rejected_commands=self.rejected_commands,
                           resent_states=self.resent_states, source_changes=self.source_changes,
                           late_commands=self.latch.late_commands,
                           **self.rejections.as_values(), **realtime)

    def _diag_tick(self):
        # realtime: every period; lockstep: only while the sim makes no progress
        # (startup wait, a missing command), the rest is published every
        # diagnostics_period of sim time, so that equal runs give equal messages
        stalled = self.sim.k == self._k_at_timer
        self._k_at_timer = self.sim.k
        truth_readers = self._truth_readers()
        if not self._started and (
                self.state_pub.get_subscription_count() < self.config.min_state_subscribers
                or truth_readers < self.config.min_truth_subscribers
                or not self._subscribers_matched()):
            # Reported once its readers (a recorder's too) are matched: on the console
            # until then, so that a recorded run's diagnostics are all in its bag.
            self.get_logger().info(
                f'waiting: {self.state_pub.topic_name} has '
                f'{self.state_pub.get_subscription_count()} of '
                f'{self.config.min_state_subscribers} subscribers, ground truth and clock '
                f'{truth_readers} of {self.config.min_truth_subscribers}',
                throttle_duration_sec=5.0)
            return
        if self.config.mode == 'realtime' or stalled or not self._started:
            self._publish_diagnostics(stalled=stalled and self._started)

    def _publish_diagnostics(self, stalled=False):
        now = time.monotonic()
        mark_time, mark_k = self._rate_mark
        if now > mark_time:
            self._step_rate = (self.sim.k - mark_k) / (now - mark_time)
        self._rate_mark = (now, self.sim.k)
        sim = self.sim
        status = DiagnosticStatus()
        # realtime: WARN while commands miss their deadlines (since the last report)
        missed = self.latch.missed_deadlines - self._warned_missed
        self._warned_missed = self.latch.missed_deadlines
        warn = self._state == 'safe_stop' or stalled or missed > 0
        status.level = DiagnosticStatus.WARN if warn else DiagnosticStatus.OK
        status.name = self.get_fully_qualified_name().lstrip('/')
        status.hardware_id = 'puma_sim'
        status.message = f'waiting for command u({sim.k})' if stalled else self._state
        if missed > 0:
            status.message += f'; {missed} samples missed their command deadline'
        values = {
            'mode': self.config.mode,
            'state': self._state,
            'sample': sim.k,
            'sim_time': f'{sim.t:.6f}',
            'saturation_count': sim.saturation_count,
            'saturation_per_joint': sim.saturation_per_joint.tolist(),
            'rejected_commands': self.rejected_commands,
            **self.rejections.as_values(),
            'command_source': self._source or '',
            'source_changes': self.source_changes,
            'resent_states': self.resent_states,
            **self.latch.as_values(),
            'command_delay': self.config.command_delay,
            'overrun_ticks': self.overrun_ticks,
            'safe_stops': self.safe_stops,
            'step_rate_hz': f'{self._step_rate:.1f}',
            'payload_mass': sim.payload,
            'noise_seed': sim.seed,
            'integrator': f'{self.config.integrator} x{self.config.substeps}',
        }
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        array = DiagnosticArray()
        array.header.stamp = self._stamp()
        array.status = [status]
        self.counter.publish(self.diag_pub, array)


def main(args=None):
    """Run the node; returns the exit status (0 ok, 2 bad parameter)."""
    return spin_node(PumaSimNode, 'puma_sim', args)


if __name__ == '__main__':
    sys.exit(main())
