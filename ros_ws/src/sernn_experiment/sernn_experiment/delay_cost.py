"""What a one-sample command delay costs each control law, in process.

On a real robot, and in ``puma_sim`` realtime, the command computed from the
state of sample k acts from k+1 on (``closed_loop.run(command_delay=1)``; the
realtime loop over DDS equals that loop when it keeps every deadline,
``tests/test_realtime_loop.py``). For each law and seed, two runs of the
realtime scenario with the same controller section:

* lockstep: ``command_delay=0`` (the command acts at once, as in the thesis);
* delayed: ``command_delay=1`` with ``delay_compensation: predict``;

and one reference per seed, the lockstep scenario as it stands (the LOQ law
with its own defaults): issue 10 asks for the realtime loop within 1.5x of it.

The laws (:data:`LAWS`) are what a user would run instead of the LOQ law: the
PD it falls back to, with the realtime scenario's lowered gains and with the
lockstep scenario's; a PD tuned behind the delay; computed torque (the true
arm model, an oracle). ``scripts/bench_delay.py`` prints the table.

A law's changes may carry ``_true_velocity``: a list of ``identifier`` and/or
``controller``, fed the simulator's true velocity instead of the measured one
(``closed_loop.run(true_velocity=)``, a diagnostic oracle: whose noise costs
what behind the delay), and ``_identifier``: overrides of the identifier's
options (as in the sweep catalogue), e.g. ``{"_identifier": {"reset_period": 35}}``.
"""

import numpy as np

from .closed_loop import run_scenario
from .scenario import load_scenario
from .sweep import identifier_changes

__all__ = ['LAWS', 'delay_cost_run', 'delay_cost_tasks', 'summarise']

#: name -> (what it is, changes to the realtime scenario's controller section).
#: ``{lockstep_gains}`` is filled with the lockstep scenario's PD gains.
LAWS = {
    'loq': ('LOQ, the realtime scenario as shipped (its safe PD lowered)', {}),
    'pd': ('PD, the realtime scenario\'s gains', {'mode': 'pd'}),
    'pd_lockstep_gains': ('PD, the lockstep scenario\'s gains (tuned without delay)',
                          {'mode': 'pd', '{lockstep_gains}': True}),
    'pd_retuned': ('PD, lockstep gains with joint 3 retuned by hand behind the delay '
                   '(kp 100, kd 1.0; on seeds 1-4)',
                   {'mode': 'pd', '{lockstep_gains}': True, 'joint_3': (100.0, 1.0)}),
    'computed_torque': ('computed torque, the true arm model (oracle)',
                        {'mode': 'computed_torque'}),
}


def _controller(law, lockstep):
    """The controller changes of ``law`` (a name of :data:`LAWS` or a dict)."""
    changes = dict(LAWS[law][1] if isinstance(law, str) else law)
    joint_3 = changes.pop('joint_3', None)
    if changes.pop('{lockstep_gains}', False):
        from loq_controller.controller import ControllerConfig
        config = ControllerConfig.from_dict(load_scenario(lockstep).controller)
        changes.update(pd_kp=list(config.pd_kp), pd_kd=list(config.pd_kd))
    if joint_3 is not None:
        changes['pd_kp'][2], changes['pd_kd'][2] = joint_3
    return changes


def delay_cost_tasks(laws, seeds, scenario='thesis_7_4_2_realtime', lockstep='thesis_7_4_2',
                     duration=10.0, extra=None):
    """The runs of the table: one reference per seed, then lockstep and delayed per law.

    ``laws``: names of :data:`LAWS`; ``extra``: more laws, name -> controller changes.
    """
    tasks = [('reference', None, lockstep, seed, 0, duration) for seed in seeds]
    for name, law in [(name, name) for name in laws] + list((extra or {}).items()):
        controller = _controller(law, lockstep)
        tasks += [(name, controller, scenario, seed, delay, duration)
                  for seed in seeds for delay in (0, 1)]
    return tasks


def delay_cost_run(task):
    """One run of :func:`delay_cost_tasks`: ``(law, seed, delay, metrics)``.

    ``delay`` 1 adds ``delay_compensation: predict`` (the realtime node's
    ``auto``). A run that raises counts as diverged.
    """
    law, controller, scenario, seed, delay, duration = task
    controller = dict(controller or {})
    true_velocity = tuple(controller.pop('_true_velocity', ()))
    identifier = identifier_changes(controller)
    if delay:
        controller['delay_compensation'] = 'predict'
    try:
        metrics = run_scenario(scenario, seed=seed, duration=duration, controller=controller,
                               identifier=identifier, command_delay=delay,
                               true_velocity=true_velocity).metrics
    except Exception as error:       # noqa: BLE001 - reported as a diverged run
        metrics = {'diverged': True, 'rms_true_position': np.inf, 'error': str(error)}
    keep = ('rms_true_position', 'diverged', 'fallbacks')
    return law, seed, delay, {key: metrics.get(key) for key in keep}


def _rms(metrics):
    rms = metrics['rms_true_position']
    return np.inf if metrics['diverged'] or rms is None or not np.isfinite(rms) else rms


def summarise(results):
    """Rows of the table from the results of :func:`delay_cost_run`.

    Per law: median true-position RMS lockstep and delayed; per-seed ratios
    delayed / lockstep of the same law (``own``) and delayed / the reference of
    the seed (``reference``); their medians and maxima; divergences of each;
    the seeds' delayed ratios within 1.5x of the reference. A diverged run's
    RMS is inf.
    """
    by = {(law, seed, delay): metrics for law, seed, delay, metrics in results}
    seeds = sorted({seed for law, seed, delay in by if law == 'reference'})
    laws = list(dict.fromkeys(law for law, seed, delay in by if law != 'reference'))
    rows = []
    for law in laws:
        lock = np.array([_rms(by[law, s, 0]) for s in seeds])
        late = np.array([_rms(by[law, s, 1]) for s in seeds])
        ref = np.array([_rms(by['reference', s, 0]) for s in seeds])
        with np.errstate(invalid='ignore', divide='ignore'):
            own, to_ref = late / lock, late / ref
        rows.append({
            'law': law, 'seeds': seeds,
            'rms_lockstep': float(np.median(lock)), 'rms_delayed': float(np.median(late)),
            'own': own.tolist(), 'reference': to_ref.tolist(),
            'own_median': float(np.median(own)), 'reference_median': float(np.median(to_ref)),
            'reference_max': float(np.max(to_ref)),
            'within_1_5': int(np.sum(to_ref <= 1.5)),
            'diverged_lockstep': int(sum(bool(by[law, s, 0]['diverged']) for s in seeds)),
            'diverged_delayed': int(sum(bool(by[law, s, 1]['diverged']) for s in seeds)),
            'fallbacks_delayed': [by[law, s, 1].get('fallbacks') or 0 for s in seeds]})
    return rows
