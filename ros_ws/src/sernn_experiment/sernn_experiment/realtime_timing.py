"""The timing of one realtime run, from the sim's statistics file (``realtime`` block).

``puma_sim`` in ``mode: realtime`` writes, per accepted command, ``[sample,
latency_ns, lateness]`` (latency: command receipt at the sim minus the wall
time the state it answers was published; -1 where that time was no longer
kept) and its deadline counters (:mod:`puma_sim.command_latch`).
:func:`realtime_timing` turns them into the run's summary: the
sense-to-command latency percentiles (numpy's linear interpolation), the
missed deadlines and their share of the samples.
"""

import numpy as np

#: Counters of the sim copied into the summary as they are.
COUNTERS = ('missed_deadlines', 'held_commands', 'applied_late', 'late_commands',
            'max_command_lateness', 'overrun_ticks', 'safe_stops', 'revised_commands',
            'late_revisions')


def realtime_timing(statistics):
    """Summary of a realtime run; None when ``statistics`` (the sim's) has no ``realtime``.

    Returns
    -------
    dict
        ``sample_time``, ``speed_factor``, ``command_delay``, ``samples``,
        ``commands`` (accepted), ``latency_ms`` {``p50``, ``p99``, ``max``}
        (None without commands), ``missed_deadline_fraction`` (missed /
        samples) and :data:`COUNTERS`.
    """
    block = statistics.get('realtime')
    if block is None:
        return None
    records = np.asarray(block.get('commands') or [], dtype=float).reshape(-1, 3)
    latency_ms = records[:, 1][records[:, 1] >= 0] * 1e-6
    samples = int(statistics.get('samples', 0))
    summary = {'sample_time': block['sample_time'], 'speed_factor': block['speed_factor'],
               'command_delay': block['command_delay'], 'samples': samples,
               'commands': int(len(records))}
    if len(latency_ms):
        p50, p99 = np.percentile(latency_ms, [50, 99])
        summary['latency_ms'] = {'p50': float(p50), 'p99': float(p99),
                                 'max': float(latency_ms.max())}
    else:
        summary['latency_ms'] = None
    summary.update({name: int(block[name]) for name in COUNTERS})
    summary['missed_deadline_fraction'] = (summary['missed_deadlines'] / samples
                                           if samples else None)
    return summary


def timing_lines(timing):
    """Markdown lines for ``report.md``."""
    latency = timing['latency_ms']
    text = ('none received' if latency is None else
            f"p50 {latency['p50']:.2f} ms, p99 {latency['p99']:.2f} ms, "
            f"max {latency['max']:.2f} ms")
    return ['', '## Real time', '',
            f"Ts = {timing['sample_time']} s, speed factor {timing['speed_factor']}, "
            f"command delay {timing['command_delay']} sample(s) (puma_sim.command_latch).",
            '',
            f"* sense-to-command latency (state published -> command received by the sim): "
            f"{text}, over {timing['commands']} commands",
            f"* missed deadlines: {timing['missed_deadlines']} of {timing['samples']} samples "
            f"(held {timing['held_commands']}, applied late {timing['applied_late']}); "
            f"late commands {timing['late_commands']} (at most "
            f"{timing['max_command_lateness']} samples)",
            f"* revised commands (u(k) again with state k's own weights, before its latch): "
            f"{timing['revised_commands']}; too late to act: {timing['late_revisions']}",
            f"* sim ticks more than 1.5 periods apart: {timing['overrun_ticks']}; "
            f"safe stops: {timing['safe_stops']}", '']
