"""Small GRU trained online by truncated backpropagation through time (torch, CPU).

Gated recurrent unit (Cho et al. 2014, eq. 5-8, torch's ``nn.GRUCell``)
driven by s(k) = [y(k); u(k)], with a linear readout::

    r = sigma(W_ir s + b_ir + W_hr h + b_hr),  z = sigma(W_iz s + b_iz + W_hz h + b_hz)
    n = tanh(W_in s + b_in + r * (W_hn h + b_hn)),  h(k) = (1 - z) * n + z * h(k-1)
    yhat(k+1) = W_o h(k) + b_o

Online training, TBPTT(T, 1) (Williams & Peng 1990): at every sample, once
y(k) is known, the window of the last T inputs is run again from the stored
(detached) state h(k-T), the mean squared one-step error over the window is
backpropagated through the T steps and one Adam step (Kingma & Ba 2015,
Algorithm 1) is taken. torch is imported when the learner is built, so that
nothing else depends on it (``requirements/bench-learners.txt``).
"""

from collections import deque

import numpy as np

from sernn_ident.learners.api import OnlineLearner


def torch_available():
    """True when torch can be imported."""
    try:
        import torch  # noqa: F401
    except ImportError:
        return False
    return True


class GruTbptt(OnlineLearner):
    """GRU with ``n_hidden`` units, TBPTT window ``window``, Adam with ``learning_rate``.

    Parameters
    ----------
    n_outputs, n_inputs : int
        P and M.
    n_hidden : int
        GRU state size.
    window : int
        T, samples backpropagated through at every update.
    learning_rate : float
        Adam step size.
    seed : int
        Seed of torch's initial weights (a local generator: the global seed is
        left alone).
    n_threads : int
        torch intra-op threads (1: comparable with the single-threaded learners).
    """

    def __init__(self, n_outputs, n_inputs, n_hidden=16, window=10, learning_rate=1e-2,
                 seed=0, n_threads=1):
        import torch
        self._torch = torch
        if n_threads:
            torch.set_num_threads(int(n_threads))
        self.P = int(n_outputs)
        self.M = int(n_inputs)
        self.H = int(n_hidden)
        self.window = int(window)
        if self.H < 1 or self.window < 1 or learning_rate <= 0:
            raise ValueError(f'need n_hidden >= 1, window >= 1, learning_rate > 0; got '
                             f'{n_hidden}, {window}, {learning_rate}')
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(int(seed))
            self.cell = torch.nn.GRUCell(self.P + self.M, self.H, dtype=torch.float64)
            self.readout = torch.nn.Linear(self.H, self.P, dtype=torch.float64)
        self.parameters = list(self.cell.parameters()) + list(self.readout.parameters())
        self.optimizer = torch.optim.Adam(self.parameters, lr=float(learning_rate))
        self.h = torch.zeros(1, self.H, dtype=torch.float64)
        self._inputs = deque(maxlen=self.window)     # s(j) of the window
        self._targets = deque(maxlen=self.window)    # y(j+1)
        self._states = deque(maxlen=self.window)     # h(j-1), detached, start of each step
        self._y = np.zeros(self.P)
        self._pending = False

    def update(self, y):
        """Append y(k) as the target of s(k-1); TBPTT over the window and one Adam step."""
        torch = self._torch
        y = np.asarray(y, dtype=float).reshape(self.P)
        if self._pending:
            self._targets.append(torch.as_tensor(y, dtype=torch.float64).reshape(1, self.P))
            h = self._states[0]
            loss = 0.0
            for s, target in zip(self._inputs, self._targets):
                h = self.cell(s, h)
                loss = loss + torch.mean((self.readout(h) - target) ** 2)
            self.optimizer.zero_grad()
            (loss / len(self._targets)).backward()
            self.optimizer.step()
        self._y = y

    def predict(self, u):
        """h(k) from s(k) = [y(k); u(k)] and h(k-1) (current weights); yhat(k+1)."""
        torch = self._torch
        s = torch.as_tensor(np.concatenate([self._y, np.asarray(u, dtype=float).reshape(
            self.M)]), dtype=torch.float64).reshape(1, -1)
        self._states.append(self.h)
        self._inputs.append(s)
        with torch.no_grad():
            self.h = self.cell(s, self.h)
            yhat = self.readout(self.h)
        self._pending = True
        return yhat.numpy().reshape(self.P).copy()

    def _arrays(self):
        return [p.detach().numpy() for p in self.parameters] + [self.h.numpy()]

    @property
    def n_parameters(self):
        """Weights and Adam's two moment estimates of each."""
        return 3 * sum(p.numel() for p in self.parameters)
