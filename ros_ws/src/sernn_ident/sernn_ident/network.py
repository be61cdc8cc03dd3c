"""SERNN identifiers (thesis chapter 4, eq. 5.39, 7.2) and the conventional RNN (6.1).

One online step API for every network::

    net.update(y)            # y(k): train on (x_o(k-1), y(k)); E_o(k) = y(k) - yhat(k)
    yhat = net.predict(u)    # u(k): form x_o(k), return yhat(k+1), shape (P,)
    yhat = net.step(y, u)    # update(y); predict(u)

The first sample, before a regressor exists, only fills the state. Weight
matrices use the thesis's names and shapes: output neuron j's weights are
column j of the stacked matrix (e.g. ``[A; B; C]`` for the single layer).
"""

import copy

import numpy as np

from sernn_ident.activation import Activation
from sernn_ident.config import IdentifierConfig
from sernn_ident.estimator import LayerEstimator
from sernn_ident.teaching_signal import hidden_teaching_signal
from sernn_ident.weights import weight_set


class NeuronLayer:
    """A layer of ``L`` tanh neurons trained by per-neuron RLS (5.5.1 linearisation).

    Parameters
    ----------
    blocks : dict[str, int]
        Ordered names and row counts of the weight blocks (the regressor's parts).
    n_neurons : int
    config : IdentifierConfig
    activation : Activation
    """

    def __init__(self, blocks, n_neurons, config, activation):
        self.blocks = dict(blocks)
        self.n = sum(self.blocks.values())
        self.L = int(n_neurons)
        self.cfg = config
        self.act = activation
        self.est = LayerEstimator(self.L, self.n, config)

    def set_weights(self, mats):
        """Set the estimator weights from thesis blocks (each (rows, L))."""
        W = np.vstack([np.asarray(mats[k], dtype=float).reshape(r, self.L)
                       for k, r in self.blocks.items()])
        self.est.W = W.T.copy()

    def weights(self):
        """Copies of the thesis blocks, dict name -> (rows, L)."""
        out, i = {}, 0
        Wt = self.est.W.T
        for k, r in self.blocks.items():
            out[k] = Wt[i:i + r].copy()
            i += r
        return out

    def block(self, name):
        """View of block ``name`` of the weights, shape (rows, L)."""
        i = 0
        for k, r in self.blocks.items():
            if k == name:
                return self.est.W[:, i:i + r].T
            i += r
        raise KeyError(name)

    def net_input(self, x):
        """``v = W^T x``, shape (L,)."""
        return self.est.W @ x

    def output(self, x):
        """Neuron outputs ``g(W^T x)``, shape (L,)."""
        return self.act.g(self.est.W @ x)

    def train(self, x, target, signal=None, avg=None):
        """Linearise (5.5.1) and update all neurons on ``(x, target)``.

        Parameters
        ----------
        x : numpy.ndarray, shape (n,)
            Regressor that produced the output being corrected.
        target : numpy.ndarray, shape (L,)
            Desired neuron outputs (in the output space of ``g``).
        signal, avg : see :meth:`LayerEstimator.update`.
        """
        if self.cfg.linearisation == 'linear_observation':
            # linear observation: regress z = ginv(y_target) on x
            return self.est.update(x, self.act.ginv(target), signal, avg)
        # Taylor, eq. 5.34-5.37: v0 = x^T w(k-1), q = g'(v0) x, z = y - g(v0) + q^T w(k-1)
        v0 = self.est.W @ x
        gp = self.act.g_prime(v0)
        q = gp[:, None] * x[None, :]
        z = target - self.act.g(v0) + gp * v0
        return self.est.update(q, z, signal, avg)


def _as_vector(name, v, size):
    v = np.asarray(v, dtype=float).reshape(-1)
    if v.shape != (size,):
        raise ValueError(f'{name} must have {size} entries, got {v.shape[0]}')
    if not np.isfinite(v).all():
        raise ValueError(f'{name} must be finite, got {v.tolist()}')
    return v


class _Network:
    """Common API of all identifiers (state, diagnostics, snapshots)."""

    layer_names = ()

    def __init__(self, n_outputs, n_inputs, config=None):
        self.P = int(n_outputs)
        self.M = int(n_inputs)
        if self.P < 1 or self.M < 0:
            raise ValueError(f'need n_outputs >= 1 and n_inputs >= 0, got {self.P}, {self.M}')
        self.cfg = config if config is not None else IdentifierConfig()
        if isinstance(self.cfg, dict):
            self.cfg = IdentifierConfig.from_dict(self.cfg)
        self.act = Activation(self.cfg.activation_a, self.cfg.activation_b, self.cfg.clip_eps)
        self.sample_count = 0
        self.teaching_clip_count = 0
        self.prediction_error = np.zeros(self.P)
        self._yhat_next = np.zeros(self.P)     # yhat(k+1) from the last predict
        self._yhat = np.zeros(self.P)          # yhat(k), prediction of the current sample

    @property
    def n_outputs(self):
        """P, number of outputs."""
        return self.P

    @property
    def n_inputs(self):
        """M, number of external inputs."""
        return self.M

    # -- weights ---------------------------------------------------------------
    def weight_shapes(self):
        """Ordered dict name -> shape of every weight matrix."""
        out = {}
        for ln in self.layer_names:
            layer = getattr(self, '_' + ln)
            for k, r in layer.blocks.items():
                out[k] = (r, layer.L)
        return out

    def _init_weights(self, initial_weights):
        shapes = self.weight_shapes()
        if initial_weights is None:
            mats = weight_set('I', shapes)
        elif isinstance(initial_weights, str):
            mats = weight_set(initial_weights, shapes)
        elif isinstance(initial_weights, np.random.Generator):
            mats = weight_set('IV', shapes, initial_weights)
        elif isinstance(initial_weights, dict):
            mats = weight_set('I', shapes)
            for k, v in initial_weights.items():
                if k not in shapes:
                    raise ValueError(f'initial weight {k!r} is not allowed; expected '
                                     f'{", ".join(shapes)}')
                v = np.asarray(v, dtype=float)
                if v.shape != shapes[k]:
                    raise ValueError(f'initial weight {k!r} must have shape {shapes[k]}, '
                                     f'got {v.shape}')
                mats[k] = v
        else:
            raise ValueError('initial_weights must be None, a weight-set name, a dict or a '
                             f'numpy Generator, got {type(initial_weights).__name__}')
        for ln in self.layer_names:
            layer = getattr(self, '_' + ln)
            layer.set_weights({k: mats[k] for k in layer.blocks})
        self._initial_weights = {k: np.array(v, dtype=float) for k, v in mats.items()}

    # -- run-time control (the identifier's services; not in the thesis) --------
    def reset(self, weights=True, covariance=True):
        """Weights back to their initial values and/or every layer's covariance back
        to ``p0 I`` (:meth:`LayerEstimator.reset_covariance`); the recurrent
        signals (y, u, E_o) stay, so the next sample continues the loop."""
        for ln in self.layer_names:
            layer = getattr(self, '_' + ln)
            if weights:
                layer.set_weights({k: self._initial_weights[k] for k in layer.blocks})
            if covariance:
                layer.est.reset_covariance()

    @property
    def adapting(self):
        """Whether updates change the weights (False: frozen, predictions only)."""
        return all(getattr(self, '_' + ln).est.adapting for ln in self.layer_names)

    @adapting.setter
    def adapting(self, enabled):
        for ln in self.layer_names:
            getattr(self, '_' + ln).est.adapting = bool(enabled)

    @property
    def weights(self):
        """Copies of all weight matrices, thesis names and shapes."""
        out = {}
        for ln in self.layer_names:
            out.update(getattr(self, '_' + ln).weights())
        return out

    # -- diagnostics -------------------------------------------------------------
    def _per_layer(self, attr):
        return {ln: np.array(getattr(getattr(self, '_' + ln).est, attr), dtype=float)
                for ln in self.layer_names}

    @property
    def forgetting(self):
        """dict layer -> current forgetting factors, shape (n_neurons,)."""
        return self._per_layer('gamma')

    @property
    def covariance_trace(self):
        """dict layer -> trace(P_j), shape (n_neurons,)."""
        return self._per_layer('covariance_trace')

    @property
    def q_sum(self):
        """dict layer -> sum of the elements of Q_j, shape (n_neurons,)."""
        return self._per_layer('q_sum')

    @property
    def clip_count(self):
        """Clipped ``ginv`` arguments plus clipped hidden teaching signals."""
        return self.act.clip_count + self.teaching_clip_count

    @property
    def reset_count(self):
        """Covariance resets done, summed over layers and neurons' shared schedule."""
        return sum(getattr(self, '_' + ln).est.reset_count for ln in self.layer_names)

    def is_finite(self):
        """True when all weights and covariances are finite."""
        for ln in self.layer_names:
            est = getattr(self, '_' + ln).est
            if not (np.all(np.isfinite(est.W)) and np.all(np.isfinite(est.P))):
                return False
        return True

    # -- snapshots ---------------------------------------------------------------
    def state_dict(self):
        """Deep copy of the complete state (weights, covariances, recurrent signals)."""
        memo = {id(self.cfg): self.cfg}
        return copy.deepcopy({k: v for k, v in self.__dict__.items() if k != 'cfg'}, memo)

    def load_state_dict(self, d):
        """Restore a :meth:`state_dict` (deep-copied in, so ``d`` stays reusable)."""
        memo = {id(self.cfg): self.cfg}
        self.__dict__.update(copy.deepcopy(d, memo))

    # -- online step -------------------------------------------------------------
    def step(self, y, u, **extra):
        """``update(y, **extra)`` then ``predict(u)``; returns yhat(k+1), shape (P,)."""
        self.update(y, **extra)
        return self.predict(u)

    def _begin_update(self, y, y_nn, y_des, u):
        """Count the sample; return (first sample?, the averaged-forgetting signals).

        Before a regressor exists (the first sample) the update only fills the
        state: the output layer's forgetting rule is primed with y(k), and
        E_o(k) = 0.
        """
        avg = self._avg_signals(y, y_nn, y_des, u)
        self.sample_count += 1
        if self._x_o is None:
            self._output.est.prime(signal=y, avg=avg)
            self._y = y
            self.prediction_error = np.zeros(self.P)
            return True, avg
        return False, avg

    def _avg_signals(self, y, y_nn, y_des, u):
        """(s, u) of eq. 7.6 for the output layer, or None."""
        if self.cfg.vff_signal != 'averaged' or self.cfg.forgetting != 'variable':
            return None
        y_nn = self._yhat if y_nn is None else _as_vector('y_nn', y_nn, self.P)
        y_des = y if y_des is None else _as_vector('y_des', y_des, self.P)
        u = (self._u if u is None else u)
        u = np.asarray(u, dtype=float).reshape(-1)
        if u.shape[0] != self.P:
            raise ValueError(f'vff_signal=averaged needs one input per output (u of {self.P} '
                             f'entries), got {u.shape[0]}')
        # eq. 7.6: s = y_act + y_nn + y_des
        return (y + y_nn + y_des, u)


class SingleLayerSERNN(_Network):
    """Single-layer SERNN (fig. 32/41, eq. 7.2).

    .. math:: \\hat y(k) = g(A^T y(k-1) + B^T u(k-1) + C^T E_o(k-1)),
              \\quad E_o(k) = y(k) - \\hat y(k)

    Parameters
    ----------
    n_outputs : int
        P.
    n_inputs : int
        M.
    config : IdentifierConfig, optional
    initial_weights : None, str, dict or numpy.random.Generator
        None: weight set I; 'I'/'II'/'III'/'IV'; a dict of thesis matrices
        ``A`` (P, P), ``B`` (M, P), ``C`` (P, P); a Generator: set IV from it.
    """

    layer_names = ('output',)

    def __init__(self, n_outputs, n_inputs, config=None, initial_weights=None):
        super().__init__(n_outputs, n_inputs, config)
        P, M = self.P, self.M
        self._output = NeuronLayer({'A': P, 'B': M, 'C': P}, P, self.cfg, self.act)
        self._init_weights(initial_weights)
        self._y = np.zeros(P)            # y(k)
        self._u = np.zeros(M)            # u(k)
        self._x_o = None                 # x_o(k-1) awaiting y(k)

    def update(self, y, y_nn=None, y_des=None, u=None):
        """Train on ``(x_o(k-1), ginv(y(k)))`` and set ``E_o(k) = y(k) - yhat(k)``.

        Parameters
        ----------
        y : array_like, shape (P,)
            Measurement y(k) (finite).
        y_nn, y_des, u : array_like, shape (P,), optional
            Extra signals of the averaged forgetting rule (eq. 7.6): the net's
            output (default: its prediction of y(k)), the desired output
            (default: y) and the input channel per output (default: u(k-1)).
        """
        y = _as_vector('y', y, self.P)
        first, avg = self._begin_update(y, y_nn, y_des, u)
        if first:
            return
        self._yhat = self._yhat_next
        self._output.train(self._x_o, y, signal=y, avg=avg)
        # E_o(k) = y(k) - yhat(k)   (a priori prediction error)
        self.prediction_error = y - self._yhat
        self._y = y
        self._x_o = None

    def predict(self, u):
        """Form ``x_o(k) = [y(k); u(k); E_o(k)]`` and return ``yhat(k+1)``, shape (P,)."""
        u = _as_vector('u', u, self.M)
        self._u = u
        # x_o(k) = [y(k); u(k); E_o(k)]
        self._x_o = np.concatenate([self._y, u, self.prediction_error])
        # yhat(k+1) = g(A^T y(k) + B^T u(k) + C^T E_o(k))
        self._yhat_next = self._output.output(self._x_o)
        return self._yhat_next.copy()


class TwoLayerSERNN(_Network):
    """Two-layer SERNN with inter-layer links and explicit hidden teaching (fig. 59, eq. 5.39).

    Hidden layer (N neurons): ``Y_h(k) = g(W_h^T [u(k-1); S(k-1); E_h(k-1)])``.
    Output layer (P neurons)::

        yhat(k) = g(A^T y(k-1) + B^T Y_h(k-1) + C^T E_o(k-1)
                    + D^T S(k-1) + E^T u(k-1) + F^T E_h(k-1))

    ``S(k) = Yh*(k-1)`` (eq. 5.50) is the hidden teaching signal and
    ``E_h(k) = S(k) - Y_h(k-1)``.

    Parameters
    ----------
    n_outputs, n_inputs : int
        P, M.
    config : IdentifierConfig, optional
        ``n_hidden`` = N (None: N = P).
    initial_weights : None, str, dict or numpy.random.Generator
        Matrices ``W_h`` (M + 2N, N) (rows: u, S, E_h), ``A`` (P, P), ``B`` (N, P),
        ``C`` (P, P), ``D`` (N, P), ``E`` (M, P), ``F`` (N, P).
    """

    layer_names = ('hidden', 'output')

    def __init__(self, n_outputs, n_inputs, config=None, initial_weights=None):
        super().__init__(n_outputs, n_inputs, config)
        P, M = self.P, self.M
        self.N = N = int(self.cfg.n_hidden or P)
        self._hidden = NeuronLayer({'W_h': M + 2 * N}, N, self.cfg, self.act)
        self._output = NeuronLayer({'A': P, 'B': N, 'C': P, 'D': N, 'E': M, 'F': N},
                                   P, self.cfg, self.act)
        self._init_weights(initial_weights)
        self._y = np.zeros(P)
        self._u = np.zeros(M)
        self._S = np.zeros(N)            # S(k)
        self._E_h = np.zeros(N)          # E_h(k)
        self._Y_h = np.zeros(N)          # Y_h(k)
        self._x_h_prev = None            # x_h(k-1), which produced Y_h(k)
        self._x_o = None                 # x_o(k-1) awaiting y(k)
        self.teaching_signal = np.zeros(N)

    def update(self, y, y_nn=None, y_des=None, u=None):
        """One identification update with y(k) (docs/method.md 4, 'Order of one online step').

        Parameters
        ----------
        y : array_like, shape (P,)
        y_nn, y_des, u : optional extra signals of the averaged forgetting (eq. 7.6),
            used by the output layer.
        """
        y = _as_vector('y', y, self.P)
        first, avg = self._begin_update(y, y_nn, y_des, u)
        if first:
            return
        x_o = self._x_o
        Y_h_prev = self._Y_h                                   # Y_h(k-1)
        # 1. output layer on (x_o(k-1), ginv(y(k)))
        self._yhat = self._yhat_next
        self._output.train(x_o, y, signal=y, avg=avg)
        # 2. r(k) = ginv(y(k)) - [A^T y + C^T E_o + D^T S + E^T u + F^T E_h](k-1), updated weights
        B = self._output.block('B')
        r = self.act.ginv(y, count=False) - self._output.net_input(x_o) + B.T @ Y_h_prev
        # Yh*(k-1) = argmin ||r - B^T Yh|| (eq. 5.47-5.49), damped, clipped inside (-b, b)
        Yh_star, nclip = hidden_teaching_signal(
            B, r, self.cfg.teaching_damping, self.cfg.teaching_clip * self.act.b)
        self.teaching_clip_count += nclip
        if self._x_h_prev_valid():
            # hidden layer on (x_h(k-2), Yh*(k-1)); its forgetting reads S
            self._hidden.train(self._x_h_prev, Yh_star, signal=Yh_star)
        else:
            self._hidden.est.prime(signal=Yh_star)
        # 4. x_h(k-1) = [u(k-1); S(k-1); E_h(k-1)], Y_h(k) = g(W_h^T x_h(k-1))
        x_h = np.concatenate([self._u, self._S, self._E_h])
        # 3. E_o(k) = y(k) - yhat(k); S(k) = Yh*(k-1) (eq. 5.50); E_h(k) = S(k) - Y_h(k-1)
        self.prediction_error = y - self._yhat
        self._S = Yh_star
        self._E_h = Yh_star - Y_h_prev
        self.teaching_signal = Yh_star.copy()
        self._Y_h = self._hidden.output(x_h)
        self._x_h_prev = x_h
        self._y = y
        self._x_o = None

    def _x_h_prev_valid(self):
        return self._x_h_prev is not None

    def predict(self, u):
        """Form ``x_o(k) = [y; Y_h; E_o; S; u; E_h](k)`` and return yhat(k+1), shape (P,)."""
        u = _as_vector('u', u, self.M)
        self._u = u
        # x_o(k) = [y(k); Y_h(k); E_o(k); S(k); u(k); E_h(k)]
        self._x_o = np.concatenate([self._y, self._Y_h, self.prediction_error, self._S, u,
                                    self._E_h])
        # yhat(k+1) = g(W_o^T x_o(k))
        self._yhat_next = self._output.output(self._x_o)
        return self._yhat_next.copy()


class ConventionalRNN(_Network):
    """The "conventional" two-layer self-recurrent RNN with bias +1 (thesis 6.1).

    Hidden: ``H(k) = g(W_h^T [u(k); H(k-1); 1])``; output:
    ``yhat(k+1) = g(B^T H(k) + A^T yhat(k) + bias^T 1)``: self-recurrence of
    the net's own outputs, not the plant's. Trained with the same hidden
    teaching signal (5.5.2) and estimator machinery; the thesis
    configuration is SRLS, EW-CFF 0.98, periodic resetting.

    Parameters
    ----------
    n_outputs, n_inputs : int
    config : IdentifierConfig, optional
    initial_weights : None, str, dict or numpy.random.Generator
        ``W_h`` (M + N + 1, N) (rows: u, H, bias), ``B`` (N, P), ``A`` (P, P),
        ``bias`` (1, P).
    """

    layer_names = ('hidden', 'output')

    def __init__(self, n_outputs, n_inputs, config=None, initial_weights=None):
        super().__init__(n_outputs, n_inputs, config)
        P, M = self.P, self.M
        self.N = N = int(self.cfg.n_hidden or P)
        self._hidden = NeuronLayer({'W_h': M + N + 1}, N, self.cfg, self.act)
        self._output = NeuronLayer({'B': N, 'A': P, 'bias': 1}, P, self.cfg, self.act)
        self._init_weights(initial_weights)
        self._H = np.zeros(N)            # H(k-1) until predict forms H(k)
        self._x_h = None                 # regressor that produced the current H
        self._x_o = None
        self._u = np.zeros(M)
        self._y = np.zeros(P)
        self.teaching_signal = np.zeros(N)

    def update(self, y, y_nn=None, y_des=None, u=None):
        """Train on y(k): output layer, then hidden layer on its teaching signal (5.5.2)."""
        y = _as_vector('y', y, self.P)
        first, avg = self._begin_update(y, y_nn, y_des, u)
        if first:
            return
        x_o = self._x_o
        self._yhat = self._yhat_next
        self._output.train(x_o, y, signal=y, avg=avg)
        B = self._output.block('B')
        # r(k) = ginv(y(k)) - [A^T yhat(k-1) + bias], with the updated weights
        r = self.act.ginv(y, count=False) - self._output.net_input(x_o) + B.T @ self._H
        Yh_star, nclip = hidden_teaching_signal(
            B, r, self.cfg.teaching_damping, self.cfg.teaching_clip * self.act.b)
        self.teaching_clip_count += nclip
        self._hidden.train(self._x_h, Yh_star, signal=Yh_star)
        self.teaching_signal = Yh_star.copy()
        self.prediction_error = y - self._yhat
        self._y = y
        self._x_o = None

    def predict(self, u):
        """``H(k) = g(W_h^T [u(k); H(k-1); 1])``; return ``yhat(k+1)``, shape (P,)."""
        u = _as_vector('u', u, self.M)
        self._u = u
        # x_h = [u(k); H(k-1); 1]
        self._x_h = np.concatenate([u, self._H, [1.0]])
        self._H = self._hidden.output(self._x_h)
        # x_o(k) = [H(k); yhat(k); 1]  (self-recurrence)
        self._x_o = np.concatenate([self._H, self._yhat_next, [1.0]])
        self._yhat_next = self._output.output(self._x_o)
        return self._yhat_next.copy()


_NETWORKS = {'single_layer': SingleLayerSERNN, 'two_layer': TwoLayerSERNN,
             'conventional': ConventionalRNN}


def build_network(n_outputs, n_inputs, config=None, initial_weights=None):
    """Network named by ``config.network``.

    Parameters
    ----------
    n_outputs, n_inputs : int
    config : IdentifierConfig or dict, optional
    initial_weights : see the network classes.

    Returns
    -------
    SingleLayerSERNN, TwoLayerSERNN or ConventionalRNN
        or, with signal scaling or tapped delays (``config.scaling`` not
        ``none``, ``order_y`` or ``order_u`` above 1), that network behind a
        :class:`sernn_ident.scaling.ScaledIdentifier` (same online API).
    """
    cfg = config if config is not None else IdentifierConfig()
    if isinstance(cfg, dict):
        cfg = IdentifierConfig.from_dict(cfg)
    if cfg.scaling == 'none' and cfg.order_y == 1 and cfg.order_u == 1:
        return _NETWORKS[cfg.network](n_outputs, n_inputs, cfg, initial_weights)
    from sernn_ident.scaling import ScaledIdentifier, delayed_size
    n_net_inputs = int(n_inputs) + delayed_size(n_outputs, n_inputs, cfg.order_y, cfg.order_u)
    net = _NETWORKS[cfg.network](n_outputs, n_net_inputs, cfg, initial_weights)
    return ScaledIdentifier(net, cfg, n_outputs, n_inputs)
