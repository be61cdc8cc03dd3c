"""Analogue of thesis 5.4.6 (figs. 42-49): single-layer SERNN identifying PUMA joint velocities.

In the experiment package, which depends on both the identifier and the
arm (``sernn-bench`` runs it when this package is installed).  The 3-joint
arm of ``puma_sim`` tracks variable velocity references under a
velocity-feedback law with gravity compensation (only to generate data; the
identifier sees the torques and measured velocities only). A 2.3 kg payload is
picked up at k = 800 (8 s, Ts = 0.01 s). The identifier is the single-layer
SERNN (fig. 41) trained by SRLS with CFF 0.95 against the EW-VFF.
Network input: torque / 100 N m.
"""

import numpy as np
from puma_sim.simulator import ArmSimulator, SimulatorConfig
from sernn_ident.network import SingleLayerSERNN
from sernn_ident.online import run_online

TORQUE_SCALE = 100.0
PICKUP = 800


def puma_data(n_samples=1600, noise_variance=0.0):
    """Torques (n, 3) [N m] and measured joint velocities (n, 3) [rad/s]."""
    cfg = SimulatorConfig.from_dict(dict(payload_mass=2.3, payload_pickup_time=PICKUP * 0.01,
                                         velocity_noise_variance=noise_variance))
    sim = ArmSimulator(cfg)
    kd = np.array([8.0, 15.0, 1.5])
    tau = np.zeros((n_samples, 3))
    vel = np.zeros((n_samples, 3))
    for k in range(n_samples):
        t = k * sim.Ts
        # variable velocity references of the three joints
        ref = np.array([0.6 * np.sin(2 * np.pi * 0.25 * t),
                        0.4 * np.sin(2 * np.pi * 0.2 * t + 1.0),
                        0.5 * np.sin(2 * np.pi * 0.3 * t + 2.0)])
        vel[k] = sim.measured_velocity
        tau[k] = sim.model.gravity(sim.q) + kd * (ref - sim.qd)
        sim.step(tau[k])
    return tau, vel


def compare_forgetting(base_cfg, n_samples=1600):
    """Runs of the single-layer SERNN with CFF 0.95 and with the EW-VFF (SRLS both).

    Returns
    -------
    dict name -> run (see :func:`sernn_ident.online.run_online`), and metrics.
    """
    tau, vel = puma_data(n_samples)
    u = tau / TORQUE_SCALE
    runs, metrics = {}, {}
    for name, ch in (('SRLS CFF 0.95', dict(forgetting='constant', cff=0.95)),
                     ('SRLS EW-VFF', dict(forgetting='variable'))):
        cfg = base_cfg.replace(network='single_layer', estimator='srls', **ch)
        net = SingleLayerSERNN(3, 3, cfg, initial_weights='I')
        run = run_online(net, u, vel)
        runs[name] = run
        e = run['error']
        metrics[name] = dict(
            rmse_per_joint=np.sqrt(np.nanmean(e[1:] ** 2, axis=0)).tolist(),
            initial_rms_first_100=np.sqrt(np.nanmean(e[1:100] ** 2, axis=0)).tolist(),
            max_error_after_pickup=np.nanmax(np.abs(e[PICKUP:PICKUP + 100]), axis=0).tolist(),
            rms_last_30pct=np.sqrt(np.nanmean(e[int(0.7 * n_samples):] ** 2, axis=0)).tolist(),
            diverged_at=run['diverged_at'])
    return runs, metrics


def figures(path_prefix, runs):
    """Figs. 42-49 analogues: outputs, VFF profiles, errors, initial tracking."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    names = list(runs)
    k = np.arange(runs[names[0]]['y'].shape[0])
    fig, axes = plt.subplots(3, 2, figsize=(12, 8), sharex=True)
    for c, nm in enumerate(names):
        for j in range(3):
            axes[j, c].plot(k, runs[nm]['y'][:, j], 'k-', lw=1, label='actual')
            axes[j, c].plot(k, runs[nm]['yhat'][:, j], 'r--', lw=1, label='model')
            axes[j, c].set_title(f'({"ab"[c]}) {nm}: joint {j + 1} velocity', fontsize=9)
            axes[j, c].axvline(PICKUP, color='g', lw=0.5)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(f'{path_prefix}_fig42_outputs.png', dpi=80)
    plt.close(fig)
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for j in range(3):
        for nm in names:
            axes[j].plot(k, runs[nm]['forgetting']['output'][:, j], lw=0.8, label=nm)
        axes[j].set_ylabel(f'gamma joint {j + 1}')
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(f'{path_prefix}_fig43-45_forgetting.png', dpi=80)
    plt.close(fig)
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for j in range(3):
        for nm in names:
            axes[j].plot(k, runs[nm]['error'][:, j], lw=0.8, label=nm)
        axes[j].set_ylabel(f'error joint {j + 1}')
        axes[j].axvline(PICKUP, color='g', lw=0.5)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(f'{path_prefix}_fig46-48_errors.png', dpi=80)
    plt.close(fig)
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for j in range(3):
        axes[j].plot(k[:100], runs[names[0]]['y'][:100, j], 'k-', lw=1, label='actual')
        for nm in names:
            axes[j].plot(k[:100], runs[nm]['yhat'][:100, j], '--', lw=1, label=nm)
        axes[j].set_ylabel(f'joint {j + 1}')
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(f'{path_prefix}_fig49_initial_tracking.png', dpi=80)
    plt.close(fig)
