"""Figures of ``sernn-bench reproduce``: one thesis-style figure per identification case.

The thesis draws, for each case of tables 6.1-6.10, the plant and model
output, the error, the forgetting factors and covariance traces of both
layers and the sum of Q (figures absent from the text); :func:`figure_case`
regenerates them from the runs of :func:`sernn_ident.online.run_online`.
"""

import numpy as np

__all__ = ['figure_case']


def figure_case(path, plant, ws, runs):
    """Thesis-style figure of one case: (a) conventional vs (b) proposed columns."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    methods = [m for m in ('conventional', 'proposed') if m in runs]
    fig, axes = plt.subplots(5, len(methods), figsize=(6 * len(methods), 13), squeeze=False)
    for c, m in enumerate(methods):
        run = runs[m]
        n = run['y'].shape[0]
        k = np.arange(n)
        ax = axes[0, c]
        for j in range(run['y'].shape[1]):
            ax.plot(k, run['y'][:, j], 'k-', lw=1, label=f'plant y{j + 1}')
            ax.plot(k, run['yhat'][:, j], '--', lw=1, label=f'model y{j + 1}')
        ax.set_title(f'({"ab"[c]}) {m}: plant {plant}, weight set {ws}')
        ax.legend(fontsize=7)
        axes[1, c].plot(k, run['error'])
        axes[1, c].set_ylabel('identification error')
        for r, key, ylab in ((2, 'forgetting', 'forgetting factor'),
                             (3, 'trace', 'trace P'), (4, 'q_sum', 'sum of Q')):
            ax = axes[r, c]
            for ln, arr in run[key].items():
                for j in range(arr.shape[1]):
                    ax.plot(k, arr[:, j], lw=0.8, label=f'{ln} {j + 1}')
            ax.set_ylabel(ylab)
            ax.legend(fontsize=7)
            if key == 'trace':
                ax.set_yscale('log')
        axes[4, c].set_xlabel('sample k')
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
