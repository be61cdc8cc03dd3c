"""The in-process closed loop: simulator, identifier and controller in one Python loop.

No middleware.  The three cores are stepped in exactly the order of the three
lockstep nodes (README.md "Timing"), so the numbers of a sweep speak for them::

    for k = 0, 1, ..., K-1:
        y(k), u(k-1) = sim.measured_velocity, sim.applied_effort   # /joint_states k
        identifier.step(y(k), u(k-1) if k > 0)                     # yhat(k); E_o(k),
        (the node's guarded step: undone if it diverged)           # weights
        snapshot(k) = A, B, C, E_o(k)                              # /sernn/weights k
        u(k) = controller.compute(k, y(k), snapshot(k))            # /effort_controller/commands
        sim.step(u(k))                                             # -> sample k+1

The identifier is built as the ``sernn_ident`` node builds it (initial
weights ``scale * N(0, 1)`` from the seed; divergence guard).

Usage::

    from sernn_experiment.closed_loop import run_scenario
    result = run_scenario('thesis_7_4_2', seed=3)
    result.metrics['rms_true_position'], result.log['u']
"""

from dataclasses import dataclass

import numpy as np

from loq_controller.command_revision import CommandRevision
from loq_controller.delay_compensation import advance_snapshot
from sernn_ident.guarded_step import GuardedIdentifier

from .metrics import compute_metrics
from .scenario import Scenario, load_scenario

PHASE_CODES = {'startup': 0, 'blend': 1, 'loq': 2, 'fallback': 3, 'pd': 4,
               'computed_torque': 5}


def build_identifier(scenario):
    """The single-layer SERNN of the scenario, initialised as the node does.

    Returns
    -------
    sernn_ident.network.SingleLayerSERNN
        behind a :class:`sernn_ident.scaling.ScaledIdentifier` when the
        identifier scales its signals or has tapped delays (``order_u``,
        ``order_y`` above 1; the LOQ law reads the snapshot's taps).
    """
    from sernn_ident.config import load_preset
    from sernn_ident.network import SingleLayerSERNN
    from sernn_ident.scaling import ScaledIdentifier, delayed_size
    from sernn_ident.weights import initial_weights

    ident = scenario.identifier
    cfg = load_preset(ident['preset']).replace(**ident['overrides'])
    n = len(scenario.controller['q0'])
    n_delayed = delayed_size(n, n, cfg.order_y, cfg.order_u)
    init = initial_weights(ident['initial_weights'], n, seed=scenario.seed,
                           scale=ident['initial_weights_scale'], n_delayed=n_delayed)
    net = SingleLayerSERNN(n_outputs=n, n_inputs=n + n_delayed, config=cfg,
                           initial_weights=init)
    if cfg.scaling == 'none' and not n_delayed:
        return net
    return ScaledIdentifier(net, cfg, n, n)


def build_controller(scenario, model):
    """``LoqController`` of the scenario (``model``: the simulator's, for the oracle)."""
    from loq_controller.controller import ControllerConfig, LoqController
    from loq_controller.references import Reference

    cfg = ControllerConfig.from_dict(scenario.controller)
    reference = Reference.from_dict(scenario.absolute_reference(), cfg.q0)
    return LoqController(cfg, reference, model=model if cfg.mode == 'computed_torque' else None)


def build_simulator(scenario):
    """``ArmSimulator`` of the scenario."""
    from puma_sim.simulator import ArmSimulator, SimulatorConfig

    params = dict(scenario.sim, duration=scenario.duration)
    return ArmSimulator(SimulatorConfig.from_dict(params))


@dataclass
class RunResult:
    """What one run gives back.

    Attributes
    ----------
    scenario : Scenario
    log : dict of numpy.ndarray
        Per sample k (K rows): ``t``, true ``q``, ``qd``; measured ``ydot``;
        the controller's ``Y``; ``q_d``, ``qd_d``; command ``u``; ``applied``
        (after the simulator's saturation); ``alpha``, ``phase`` (codes of
        :data:`PHASE_CODES`); ``E_o``; ``gamma`` (forgetting factors);
        ``trace`` (covariance traces).
    metrics : dict
    identifier_recoveries : int
        Updates undone by the divergence guard.
    fallbacks : int
        Supervisor fallbacks of the controller.
    """

    scenario: Scenario
    log: dict
    metrics: dict
    identifier_recoveries: int
    fallbacks: int


def run(scenario, progress=None, command_delay=0, true_velocity=(), snapshot_lag=None):
    """Run one scenario in process.

    Parameters
    ----------
    scenario : Scenario or str
        A scenario, or a name / path for :func:`load_scenario`.
    progress : callable, optional
        ``progress(k, K)`` called every 100 samples.
    command_delay : int, optional
        1: u(k) acts over k+1 -> k+2 and u(k-1) over k -> k+1 (the realtime
        sim's ``command_delay: 1`` with every command on time, without its
        timing: deterministic; over 0 -> 1, before any command, its
        ``safe_stop``: brakes by default); 0 (default): the lockstep order above.
    true_velocity : tuple of str, optional
        A diagnostic oracle: ``'identifier'`` and/or ``'controller'`` are fed
        the simulator's true joint velocity instead of the measured one (which
        part of a noise's cost is whose; docs/method.md section 8).
    snapshot_lag : str, optional
        With ``command_delay`` 1, what the realtime node without ``snapshot_wait``
        does: u(k) from snapshot k-1 (state 0 its own).  ``'previous'``: as it
        arrives; ``'advanced'``: its E_o brought to sample k
        (:func:`loq_controller.delay_compensation.advance_snapshot`; with the
        identifier's ``scaling: auto`` exact once its scales are calibrated);
        ``'revised'``: computed from snapshot k-1, then again from snapshot k
        (:class:`loq_controller.command_revision.CommandRevision`, the realtime
        node when snapshot k arrives before the latch): must equal None.  None
        (default): snapshot k.

    Returns
    -------
    RunResult
    """
    if snapshot_lag not in (None, 'previous', 'advanced', 'revised'):
        raise ValueError(f'snapshot_lag={snapshot_lag!r} is not allowed; expected None, '
                         "'previous', 'advanced' or 'revised'")
    unknown = set(true_velocity) - {'identifier', 'controller'}
    if unknown:
        raise ValueError(f'true_velocity={tuple(true_velocity)!r}: {sorted(unknown)} not allowed; '
                         "expected 'identifier', 'controller'")
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    sim = build_simulator(scenario)
    net = build_identifier(scenario)
    ctrl = build_controller(scenario, sim.model)
    ident = scenario.identifier
    use_y_des = ident['y_des'] == 'reference' and net.cfg.vff_signal == 'averaged'
    commanded = ident.get('input_signal', 'applied') == 'commanded'
    K = int(round(scenario.duration / sim.Ts))
    P = sim.n
    log = {name: np.full((K, P), np.nan) for name in
           ('q', 'qd', 'ydot', 'Y', 'q_d', 'qd_d', 'u', 'applied', 'E_o', 'gamma', 'trace')}
    log['t'] = np.arange(K) * sim.Ts
    log['alpha'] = np.zeros(K)
    log['phase'] = np.zeros(K, dtype=int)
    identifier = GuardedIdentifier(net, ident['weight_limit'], ident['covariance_trace_limit'])
    u_acting = np.zeros(P)               # command_delay 1: the command acting over k -> k+1
    braked_start = command_delay and sim.config.safe_stop == 'brake'
    previous_snapshot = previous_y = None   # snapshot_lag: snapshot k-1, y(k-1)
    revision = CommandRevision()
    for k in range(K):
        # /joint_states k: y(k) and the torque applied over the last step u(k-1)
        # (identifier.input_signal 'commanded': the saturated command of that step)
        y = sim.measured_velocity
        u_prev = sim.commanded_effort if commanded else sim.applied_effort
        log['q'][k], log['qd'][k], log['ydot'][k] = sim.q, sim.qd, y
        # yhat(k) = g(A^T y(k-1) + B^T u(k-1) + C^T E_o(k-1)), then the update on y(k)
        y_identifier = sim.qd if 'identifier' in true_velocity else y
        y_controller = sim.qd if 'controller' in true_velocity else y
        identifier.step(y_identifier, u_prev if k > 0 else None,
                        y_des=ctrl.reference(k * sim.Ts)[1] if use_y_des else None)
        snapshot = identifier.snapshot()
        used = snapshot
        if snapshot_lag is not None and k > 0:
            used = advance_snapshot(previous_snapshot, previous_y, u_prev, y_controller,
                                    ctrl.activation) if snapshot_lag == 'advanced' \
                else previous_snapshot
        previous_snapshot, previous_y = snapshot, y_controller
        inputs = {'ydot_k': y_controller, 'position_k': sim.measured_position,
                  'u_acting': u_acting if command_delay else None}
        if snapshot_lag == 'revised':
            revision.checkpoint(ctrl)
        u = ctrl.compute(k, snapshot=used, **inputs)
        if snapshot_lag == 'revised':
            revision.computed(k, used is snapshot, **inputs)
            if revision.pending(k):
                ctrl, u = revision.revise(k, snapshot)
        info = ctrl.last
        log['Y'][k], log['q_d'][k], log['qd_d'][k] = info['Y'], info['q_d'], info['qd_d']
        log['u'][k] = u
        log['alpha'][k] = info.get('alpha', 0.0)
        log['phase'][k] = PHASE_CODES.get(info.get('phase'), -1)
        log['E_o'][k] = snapshot['E_o']
        log['gamma'][k] = net.forgetting['output']
        log['trace'][k] = net.covariance_trace['output']
        if command_delay:
            if k == 0 and braked_start:
                sim.step_braked()            # no command yet: the realtime sim's safe stop
            else:
                sim.step(u_acting)
            u_acting = u
        else:
            sim.step(u)
        log['applied'][k] = sim.applied_effort
        if progress is not None and k % 100 == 0:
            progress(k, K)
        if not np.all(np.isfinite(sim.q)) or np.max(np.abs(sim.q)) > 1e3:
            break                            # the arm itself blew up: stop the run
    pickup = scenario.sim.get('payload_pickup_time', 3.0) \
        if scenario.sim.get('payload_mass', 0.0) > 0 else None
    metrics = compute_metrics(log, sim.Ts, sim.config.effort_limit, pickup_time=pickup)
    recoveries = identifier.recoveries
    metrics['identifier_recoveries'] = recoveries
    metrics['fallbacks'] = ctrl.supervisor.fallback_count if ctrl.cfg.mode == 'loq' else 0
    metrics['sim_saturation_count'] = sim.saturation_count
    return RunResult(scenario, log, metrics, recoveries, metrics['fallbacks'])


def run_scenario(name_or_scenario, seed=None, controller=None, reference=None, duration=None,
                 sim=None, identifier=None, progress=None, command_delay=0, true_velocity=(),
                 snapshot_lag=None):
    """Load (or take) a scenario, apply changes, run it; returns :class:`RunResult`.

    ``controller``/``sim``/``identifier`` are merged into the scenario's
    sections, ``reference`` replaces its reference (see
    :meth:`Scenario.with_changes`).
    """
    sc = name_or_scenario if isinstance(name_or_scenario, Scenario) \
        else load_scenario(name_or_scenario)
    if any(v is not None for v in (seed, controller, reference, duration, sim, identifier)):
        sc = sc.with_changes(seed=seed, controller=controller, reference=reference,
                             duration=duration, sim=sim, identifier=identifier)
    return run(sc, progress=progress, command_delay=command_delay, true_velocity=true_velocity,
               snapshot_lag=snapshot_lag)


def payload_effect(scenario, threshold=0.005, window=0.2, hold=0.3, search=1.5):
    """Payload compensation by counterfactual: the run with and without the pick-up.

    Same seed, so the noise, dither and reference are identical; the
    difference of the controller's own tracking error level (max joint,
    ``window`` trailing moving RMS of |Y - q_d|) isolates the payload's effect.

    Parameters
    ----------
    scenario : Scenario
        With ``sim.payload_mass > 0`` and a pick-up time.
    threshold : float
        Excess error level [rad] counted as "not compensated".
    window, hold, search : float
        Moving-RMS window, how long the excess must stay below the threshold,
        and how long after the pick-up to search [s].

    Returns
    -------
    dict
        ``payload_excess_peak`` [rad] (max excess in the ``search`` seconds
        after the pick-up), ``payload_settle_time`` [s] (from the pick-up until
        the excess stays below ``threshold`` for ``hold``; 0 if never above,
        inf if not within ``search``), and both runs' metrics.
    """
    from .metrics import _moving_rms, _stays_below

    with_payload = run(scenario)
    without = run(scenario.with_changes(sim={'payload_mass': 0.0}))
    Ts = float(scenario.controller['Ts'])
    n = max(1, int(round(window / Ts)))
    excess = (_moving_rms(np.max(np.abs(with_payload.log['Y'] - with_payload.log['q_d']), 1), n)
              - _moving_rms(np.max(np.abs(without.log['Y'] - without.log['q_d']), 1), n))
    k_p = int(round(scenario.sim.get('payload_pickup_time', 3.0) / Ts))
    seg = excess[k_p:k_p + int(round(search / Ts))]
    if not np.all(np.isfinite(seg)):
        peak, settle = float('inf'), float('inf')
    else:
        peak = float(np.max(seg)) if seg.size else float('nan')
        if not np.any(seg > threshold):
            settle = 0.0
        else:
            i = _stays_below(np.abs(seg), threshold, int(np.argmax(seg > threshold)),
                             max(1, int(round(hold / Ts))))
            settle = float(i * Ts) if i is not None else float('inf')
    return {'payload_excess_peak': peak, 'payload_settle_time': settle,
            'with_payload': with_payload.metrics, 'without_payload': without.metrics}
