"""Realtime: u(k) computed again when state k's own snapshot arrives after it was sent.

The realtime controller answers state k at once, and the identifier updates on
state k beside it, so u(k) is nearly always computed from snapshot k-1 (the
one-sample-old weights cost the delayed loop about 1.4x against 1.7x its
lockstep tracking, docs/method.md section 8).  If snapshot k arrives while the
sim has not latched u(k) yet, the law is run again on sample k from the
controller's state *before* the first u(k) (a copy taken after the previous
command was sent, off the critical path) with snapshot k, and the result is
sent with the same stamp; the sim applies the newest command of a stamp that
arrives before its latch (:mod:`puma_sim.command_latch`).  A revised sample and
all after it are then those of a controller that had snapshot k in time, bit
for bit (``closed_loop.run(snapshot_lag='revised')`` checks it).

Plain Python, no ROS; the ``loq_controller`` node drives it.
"""

import copy


def copy_core(core):
    """A copy of a :class:`LoqController` to compute from again.

    The configuration, reference, arm model and activation are shared, not copied:
    nothing in a compute changes them (a run-time change of Q, R or rho discards
    the pending revision, :meth:`CommandRevision.discard`).  0.37 ms against 0.47
    ms for a full ``copy.deepcopy`` of the realtime scenario's core on this machine.
    """
    shared = (core.cfg, core.reference, core.model, core.activation)
    return copy.deepcopy(core, {id(obj): obj for obj in shared})


class CommandRevision:
    """The state u(k) was computed from, kept until snapshot k arrives or sample k+1 starts.

    Use: :meth:`checkpoint` after each command was sent; :meth:`computed` after the
    law ran on sample k (with its inputs); :meth:`revise` when snapshot k arrives.
    """

    def __init__(self):
        self._before = None      # copy of the core before the next compute
        self._pending = None     # (k, inputs, core before u(k)) of a revisable u(k)

    def checkpoint(self, core):
        """Copy ``core`` as it is now: the state the next sample's compute starts from."""
        self._before = copy_core(core)

    def computed(self, k, own_snapshot, **inputs):
        """u(k) was computed from ``inputs`` (the keywords of ``compute`` but the snapshot);
        revisable unless it had its own snapshot or no checkpoint precedes it."""
        before, self._before = self._before, None
        self._pending = None if own_snapshot or before is None else (k, inputs, before)

    def pending(self, k):
        """Whether u(k) can be revised."""
        return self._pending is not None and self._pending[0] == k

    def revise(self, k, snapshot):
        """``(core, u)``: the core after computing sample k again with ``snapshot`` (it
        replaces the caller's), and the revised u(k); None if u(k) is not revisable."""
        if not self.pending(k):
            return None
        _, inputs, core = self._pending
        self._pending = None
        u = core.compute(k, snapshot=snapshot, **inputs)
        return core, u

    def discard(self):
        """Forget the checkpoint and any pending revision (a restart, a parameter change)."""
        self._before = self._pending = None
