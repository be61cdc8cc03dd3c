"""Which command the realtime sim applies over each sample period, and how late it was.

Plain Python, no ROS (the ``puma_sim`` node feeds it).  The rule
(``command_delay`` = d, in samples)::

    the step k -> k+1 applies the newest accepted command that arrived
    before the latch of period k; that latch takes place
      d = 1: at the tick that publishes state k (a real robot: the command
             computed from state k-1 acts from sample k on; its deadline is
             one period after state k-1 was published);
      d = 0: at the tick that steps k -> k+1 (the command computed from
             state k acts over the whole period k -> k+1 although it
             arrived during it: no delay; the deadline is the same tick).

The command *due* at the latch of period k answers state k - d.  If none has
arrived since the last latch, the last command is held (``held_commands``);
if the newest one answers an older state than due, it is applied a sample or
more late (``applied_late``, lateness in samples).  Either way the sample
missed its deadline (``missed_deadlines`` = held + applied late).  A command
received after its own latch has passed is *late* (``late_commands``,
``max_command_lateness`` in samples, the existing counters).  Each accepted
command's sense-to-command latency (receipt minus the wall time its state
was published) is kept, with its sample and lateness, for the run's summary.

A *revision* (a second command for the same state from the same source: the
controller computed u(k) again once state k's own weights arrived,
:mod:`loq_controller.command_revision`) replaces the first if that has not been
latched yet (``revised_commands``); after its latch it is refused
(``late_revisions``: the first one acts).  The first command's latency is the
one recorded: it is the one that met, or missed, the deadline.
"""

import numpy as np

#: Command delays the sim implements (parameter ``command_delay``).
COMMAND_DELAYS = (0, 1)


class CommandLatch:
    """Commands in, the torque of each period out, with the deadline counters.

    Parameters
    ----------
    n : int
        Joints.
    delay : int
        ``command_delay`` (0 or 1), see the module docstring.
    """

    def __init__(self, n, delay=1):
        if delay not in COMMAND_DELAYS:
            raise ValueError(f'command_delay={delay!r} is not allowed; expected one of '
                             f'{COMMAND_DELAYS}')
        self.delay = delay
        self.applied = np.zeros(n)        # torque applied over the current period
        self.applied_sample = None        # state the applied command answers
        self._newest = None               # (torque, sample) arrived since the last latch
        self.held_commands = 0
        self.applied_late = 0
        self.late_commands = 0
        self.max_command_lateness = 0
        self.revised_commands = 0
        self.late_revisions = 0
        self.records = []                 # [sample, latency_ns, lateness] per accepted command
        self._latched_through = -1        # latest due sample whose latch has passed

    @property
    def missed_deadlines(self):
        """Periods whose due command had not arrived by their latch."""
        return self.held_commands + self.applied_late

    def receive(self, torque, sample, latency_ns):
        """An accepted command answering state ``sample``, ``latency_ns`` after that state."""
        lateness = max(0, self._latched_through + 1 - sample)
        if sample <= self._latched_through:
            self.late_commands += 1
            self.max_command_lateness = max(self.max_command_lateness, lateness)
        self.records.append([int(sample), int(latency_ns), int(lateness)])
        self._newest = (np.asarray(torque, dtype=float), int(sample))

    def revise(self, torque, sample):
        """A revision of the accepted command answering state ``sample``.

        True if it replaced that command (not latched yet), False if it came too late.
        """
        if self._newest is None or self._newest[1] != int(sample):
            self.late_revisions += 1
            return False
        self._newest = (np.asarray(torque, dtype=float), int(sample))
        self.revised_commands += 1
        return True

    def latch(self, due, running=True):
        """Latch the torque of the period whose due command answers state ``due``.

        ``running``: False while the sim is in its safe stop (nothing counted).
        Returns the torque to apply (the held one when nothing new arrived).
        """
        self._latched_through = max(self._latched_through, due)
        if self._newest is not None:
            self.applied, self.applied_sample = self._newest
            self._newest = None
            if running and self.applied_sample < due:
                self.applied_late += 1
        elif running and due >= 0:
            self.held_commands += 1
        return self.applied

    def stop(self):
        """The sim entered its safe stop: forget the applied command (nothing is held
        across a stop; the next accepted command is latched before it acts)."""
        self.applied = np.zeros_like(self.applied)
        self.applied_sample = None
        self._newest = None

    def as_values(self):
        """The counters, for diagnostics and the statistics file."""
        return {'held_commands': self.held_commands, 'applied_late': self.applied_late,
                'missed_deadlines': self.missed_deadlines, 'late_commands': self.late_commands,
                'max_command_lateness': self.max_command_lateness,
                'revised_commands': self.revised_commands,
                'late_revisions': self.late_revisions}
