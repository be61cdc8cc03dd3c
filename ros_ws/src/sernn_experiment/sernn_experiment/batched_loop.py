"""Batched runs: S scenarios of equal shape stepped together, arrays with a leading run axis.

:func:`run_batch` is :func:`sernn_experiment.closed_loop.run` for S runs at
once, in the same order per sample (README.md "Timing")::

    for k = 0, 1, ..., K-1:
        y(k), u(k-1) = arms.measured_velocity, arms.applied_effort     # (S, P) each
        identifier.step(y(k), u(k-1) if k > 0, y_des = qd_d(k))        # guarded, per run
        u(k) = controller.compute(y(k), snapshot(k))                   # (S, M)
        arms.step(u(k))

with the batched cores :class:`puma_sim.batched.BatchedArms`,
:class:`sernn_ident.batched.BatchedSERNN` and
:class:`loq_controller.batched.BatchedController`.  Each run gets the
:class:`~sernn_experiment.closed_loop.RunResult` the single loop gives it
(its log, :func:`~sernn_experiment.metrics.compute_metrics`, recoveries).

Equality with the single runs (tests/test_batched_loop.py):

* ``dynamics='pinocchio'``: each run's arm is the single loop's own
  :class:`~puma_sim.simulator.ArmSimulator`, stepped one by one; identifier
  and controller are batched.  Results are **bit-identical** to
  :func:`~sernn_experiment.closed_loop.run` (``np.array_equal`` on every log).
* ``dynamics='closed_form'`` (default, the fast one): the arms are the
  closed-form Appendix A dynamics vectorised over the runs, which differ
  from Pinocchio's ABA by rounding (relative ~1e-15 per evaluation).  The
  closed loop carries that on: PD runs and the default LOQ controller stay
  at rounding level (below 1e-9 of the signal over 1.2 s, metrics to 1e-9);
  the thesis law (dead-beat on an untrained identifier from the first
  sample) amplifies it about x10 every 2 samples early on, to 1e-6 .. 3e-5
  of the signal at 0.5 s and metrics within about 1e-3 (relative) at 1 s,
  and a thesis-law run that diverges follows another chaotic path: the
  difference two single runs with a 1e-15 perturbation show as well.  For
  the single runs' numbers exactly, use ``dynamics='pinocchio'``.

``arms_kernel='numba'`` integrates the closed-form arms in compiled loops
over the runs (:mod:`puma_sim.batched_kernel`, optional numba; the same
formulas, equal to the numpy arms to rounding): about 3x faster arms.

Supported (everything else is refused up front by a ``ValueError`` naming
the option and its value, never run differently):

* runs of one shape: same duration, ``sim.sample_time``, integrator and
  substeps, ``puma3`` arm without the actuator model (``closed_form``; any
  arm with ``pinocchio``); seeds, references, noise variance, payload,
  disturbance, friction, initial position, effort limits and the
  controller's gains (``Q``, ``R``, ``rho``, ``pd_kp/kd/ki``) may differ;
* identifier: the single-layer SERNN with linear observation, no scaling,
  order 1, numpy kernel; SRLS or MRLS, every forgetting and reset option;
  one identifier configuration for the batch; ``y_des``, ``input_signal``;
* controller ``mode: pd``, and ``mode: loq`` with the ``default`` and
  ``thesis`` presets and their switches (start-up, supervisor, clip, B
  floor, observer, dither, torque-rate limit, weight filter, velocity
  blend, velocity approach, increment weight, effort weight, reference
  prediction, position observation, the encoders' ``position_source:
  measured``); not: ``computed_torque``, ``dither_velocity``, ``safe_law:
  identified``, ``startup_law: probed``, ``delay_compensation: predict``;
  lockstep order (``command_delay`` 0).

Usage::

    from sernn_experiment.batched_loop import run_batch
    from sernn_experiment.scenario import load_scenario
    base = load_scenario('thesis_7_4_2')
    results = run_batch([base.with_changes(seed=s) for s in range(100)])
"""

import numpy as np

from .closed_loop import PHASE_CODES, RunResult
from .metrics import compute_metrics
from .scenario import Scenario, load_scenario

__all__ = ['run_batch', 'check_batch', 'DYNAMICS']

#: Simulator cores of :func:`run_batch`.
DYNAMICS = ('closed_form', 'pinocchio')

_LOGGED = ('q', 'qd', 'ydot', 'Y', 'q_d', 'qd_d', 'u', 'applied', 'E_o', 'gamma', 'trace')


def check_batch(scenarios, dynamics='closed_form'):
    """Refuse what :func:`run_batch` does not support; ValueError naming option and value.

    Returns the cores' inputs per scenario, built as
    :mod:`sernn_experiment.closed_loop` builds them: ``(sim_configs, nets,
    controller_configs, references, simulators)`` (``simulators``: the single
    :class:`~puma_sim.simulator.ArmSimulator` of each run with
    ``dynamics='pinocchio'``, else None).  Configurations that differ only in
    the seed are validated once and copied with the run's seed.
    """
    import copy
    import dataclasses

    from loq_controller.batched import check_supported as check_controller
    from loq_controller.controller import ControllerConfig
    from loq_controller.references import Reference
    from puma_sim.batched import check_supported as check_sim
    from puma_sim.config import SimulatorConfig
    from puma_sim.simulator import ArmSimulator
    from sernn_ident.batched import check_supported as check_identifier
    from sernn_ident.config import load_preset
    from sernn_ident.network import SingleLayerSERNN
    from sernn_ident.weights import initial_weights

    if dynamics not in DYNAMICS:
        raise ValueError(f"run_batch: dynamics={dynamics!r} is not supported; supported: "
                         f"{', '.join(map(repr, DYNAMICS))}")
    if not scenarios:
        raise ValueError('run_batch: scenarios=[] is not allowed; expected at least one')
    first = scenarios[0]
    for sc in scenarios:
        if sc.duration != first.duration:
            raise ValueError(f'run_batch: duration differs between runs ({first.duration!r}, '
                             f'{sc.duration!r}); a batch needs runs of equal shape')
        for key in ('y_des', 'input_signal', 'weight_limit', 'covariance_trace_limit'):
            if sc.identifier.get(key) != first.identifier.get(key):
                raise ValueError(f'run_batch: identifier.{key} differs between runs '
                                 f'({first.identifier.get(key)!r}, {sc.identifier.get(key)!r})')
    sim_cfgs, nets, ctrl_cfgs, references, singles = [], [], [], [], []
    cache = {}

    def cached(kind, key, build):
        if (kind, key) not in cache:
            cache[kind, key] = build()
        return cache[kind, key]

    for sc in scenarios:
        # the simulator: closed_loop.build_simulator's configuration
        params = dict(sc.sim, duration=sc.duration)
        seed = params.pop('noise_seed')
        sim_cfg = cached('sim', repr(sorted(params.items())), lambda: SimulatorConfig.from_dict(
            dict(params, noise_seed=seed)))
        if sim_cfg.noise_seed != seed:
            sim_cfg = dataclasses.replace(sim_cfg, noise_seed=seed)
        if dynamics == 'closed_form':
            check_sim(sim_cfg)
            singles.append(None)
        else:
            singles.append(ArmSimulator(sim_cfg))
        sim_cfgs.append(sim_cfg)
        # the identifier: closed_loop.build_identifier (order 1, no scaling)
        ident = sc.identifier
        cfg = cached('ident', (ident['preset'], repr(ident['overrides'])),
                     lambda: load_preset(ident['preset']).replace(**ident['overrides']))
        check_identifier(cfg)
        n = len(sc.controller['q0'])
        init = initial_weights(ident['initial_weights'], n, seed=sc.seed,
                               scale=ident['initial_weights_scale'], n_delayed=0)
        nets.append(SingleLayerSERNN(n_outputs=n, n_inputs=n, config=cfg, initial_weights=init))
        # the controller: closed_loop.build_controller (dither_seed = the run's seed)
        ctrl = {k: v for k, v in sc.controller.items() if k != 'dither_seed'}
        base = cached('ctrl', repr(sorted(ctrl.items())), lambda: ControllerConfig.from_dict(
            dict(ctrl, dither_seed=sc.controller['dither_seed'])))
        check_controller(base)
        ctrl_cfg = copy.copy(base)
        ctrl_cfg.dither_seed = sc.controller['dither_seed']
        ctrl_cfgs.append(ctrl_cfg)
        # one Reference per distinct reference and arm (a limit-relative one depends on it)
        references.append(cached('ref', (repr(sc.reference), repr(sorted(params.items()))),
                                 lambda: Reference.from_dict(sc.absolute_reference(),
                                                             ctrl_cfg.q0)))
    return sim_cfgs, nets, ctrl_cfgs, references, singles


class _SingleArms:
    """The single loop's own simulators behind the batched interface (exact, slow)."""

    def __init__(self, sims):
        self.sims = sims
        self.Ts = sims[0].Ts

    @property
    def measured_velocity(self):
        return np.array([s.measured_velocity for s in self.sims])

    @property
    def applied_effort(self):
        return np.array([s.applied_effort for s in self.sims])

    @property
    def commanded_effort(self):
        return np.array([s.commanded_effort for s in self.sims])

    @property
    def measured_position(self):
        return np.array([s.measured_position for s in self.sims])

    @property
    def q(self):
        return np.array([s.q for s in self.sims])

    @property
    def qd(self):
        return np.array([s.qd for s in self.sims])

    @property
    def saturation_count(self):
        return np.array([s.saturation_count for s in self.sims])

    def step(self, u, active):
        for sim, u_s, on in zip(self.sims, u, active):
            if on:
                sim.step(u_s)


def run_batch(scenarios, dynamics='closed_form', timings=None, arms_kernel='numpy'):
    """Run S scenarios of equal shape at once (see the module docstring for what is supported).

    Parameters
    ----------
    scenarios : sequence of Scenario or str
        Scenarios or names / paths for :func:`load_scenario`.
    dynamics : {'closed_form', 'pinocchio'}
        The arms' core: vectorised closed form (fast; equal to the single runs
        within rounding, amplified by the closed loop) or the single
        simulators themselves (bit-identical, slow).
    arms_kernel : {'numpy', 'numba'}
        With ``closed_form``: the arms' integration on the run axis in numpy
        (default) or in compiled loops (:mod:`puma_sim.batched_kernel`, needs
        numba; the same formulas, equal to the numpy arms to rounding).
    timings : dict, optional
        Filled with the wall seconds of ``setup`` (validation, cores, reference
        tables), ``loop`` (the K samples) and ``results`` (logs, metrics).

    Returns
    -------
    list of RunResult
        One per scenario, in order.

    Raises
    ------
    ValueError
        An option outside the supported subset (named with its value), or
        runs of unequal shape.
    """
    from loq_controller.batched import BatchedController, reference_table
    from puma_sim.batched import BatchedArms
    from sernn_ident.batched import BatchedSERNN

    import time
    t_start = time.perf_counter()
    scenarios = [sc if isinstance(sc, Scenario) else load_scenario(sc) for sc in scenarios]
    sim_cfgs, nets, ctrl_cfgs, references, singles = check_batch(scenarios, dynamics)
    first = scenarios[0]
    S, Ts, P = len(scenarios), sim_cfgs[0].sample_time, sim_cfgs[0].n
    K = int(round(first.duration / Ts))
    ident = first.identifier
    arms = BatchedArms(sim_cfgs, kernel=arms_kernel) if dynamics == 'closed_form' \
        else _SingleArms(singles)
    identifier = BatchedSERNN(nets, ident['weight_limit'], ident['covariance_trace_limit'])
    tables = {}                                # one table per reference object (shared)
    for reference in references:
        if id(reference) not in tables:
            tables[id(reference)] = reference_table(reference, K, Ts)
    controller = BatchedController(ctrl_cfgs, [tables[id(r)] for r in references])
    use_y_des = ident['y_des'] == 'reference' and nets[0].cfg.vff_signal == 'averaged'
    commanded = ident.get('input_signal', 'applied') == 'commanded'
    measured = controller.cfg.position_source == 'measured'
    phase = np.full((S, K), PHASE_CODES['pd' if controller.cfg.mode == 'pd' else 'loq'])

    log = {name: np.full((S, K, P), np.nan) for name in _LOGGED}
    alpha = np.zeros((S, K))
    active = np.ones(S, dtype=bool)            # runs whose arm has not blown up
    stopped_at = np.full(S, K)                 # the sample after which a run stopped
    stopped_saturation = np.zeros(S, dtype=int)
    stopped_recoveries = np.zeros(S, dtype=int)
    stopped_fallbacks = np.zeros(S, dtype=int)
    t_loop = time.perf_counter()
    with np.errstate(all='ignore'):            # a blown-up run's numbers are dropped below
        for k in range(K):
            # /joint_states k: y(k) and the torque applied over the last step u(k-1)
            y = np.array(arms.measured_velocity)
            # (identifier.input_signal 'commanded': the saturated command of that step)
            u_prev = np.array(arms.commanded_effort if commanded else arms.applied_effort)
            row = {'q': arms.q, 'qd': arms.qd, 'ydot': y}
            y_des = controller.reference(k)[1] if use_y_des else None
            identifier.step(y, u_prev if k > 0 else None, y_des=y_des)
            snapshot = identifier.snapshot()
            u = controller.compute(y, snapshot, position=arms.measured_position
                                   if measured else None)
            info = controller.last
            row.update(Y=info['Y'], q_d=info['q_d'], qd_d=info['qd_d'], u=u,
                       E_o=snapshot['E_o'], gamma=snapshot['forgetting'],
                       trace=snapshot['covariance_trace'])
            alpha[:, k] = info['alpha']
            if info['phase'] is not None:
                phase[:, k] = info['phase']
            if dynamics == 'closed_form':
                arms.step(u)
            else:
                arms.step(u, active)
            row['applied'] = arms.applied_effort
            for name, value in row.items():
                log[name][active, k] = value[active]
            q = arms.q
            blown = active & (~np.isfinite(q).all(axis=1) | (np.abs(q).max(axis=1) > 1e3))
            if blown.any():                    # the arm itself blew up: stop that run
                stopped_saturation[blown] = arms.saturation_count[blown]
                stopped_recoveries[blown] = identifier.recoveries[blown]
                stopped_fallbacks[blown] = controller.supervisor.fallback_count[blown]
                stopped_at[blown] = k + 1
                active &= ~blown
            if not active.any():
                break
    t_results = time.perf_counter()
    saturation = np.where(active, arms.saturation_count, stopped_saturation)
    recoveries = np.where(active, identifier.recoveries, stopped_recoveries)
    fallbacks = np.where(active, controller.supervisor.fallback_count, stopped_fallbacks) \
        if controller.cfg.mode == 'loq' else np.zeros(S, dtype=int)
    results = []
    for s, (sc, sim_cfg) in enumerate(zip(scenarios, sim_cfgs)):
        run_log = {name: log[name][s] for name in _LOGGED}
        run_log['t'] = np.arange(K) * Ts
        run_log['alpha'] = alpha[s]
        run_log['phase'] = phase[s].astype(int)
        run_log['alpha'][stopped_at[s]:] = 0.0
        run_log['phase'][stopped_at[s]:] = 0
        pickup = sc.sim.get('payload_pickup_time', 3.0) \
            if sc.sim.get('payload_mass', 0.0) > 0 else None
        metrics = compute_metrics(run_log, Ts, sim_cfg.effort_limit, pickup_time=pickup)
        metrics['identifier_recoveries'] = int(recoveries[s])
        metrics['fallbacks'] = int(fallbacks[s])
        metrics['sim_saturation_count'] = int(saturation[s])
        results.append(RunResult(sc, run_log, metrics, int(recoveries[s]), int(fallbacks[s])))
    if timings is not None:
        timings.update(setup=t_loop - t_start, loop=t_results - t_loop,
                       results=time.perf_counter() - t_results)
    return results
