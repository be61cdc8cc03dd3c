"""Signal scaling and tapped delays at the network input, in one place (extension).

Not in the thesis: its presets keep ``scaling: none`` and order 1, and then
:func:`sernn_ident.network.build_network` returns the bare network. Otherwise
it returns a :class:`ScaledIdentifier`, with the networks' online API, that
maps each channel affinely into the activation's linear range,

    y_s = (y - y_offset) / y_scale,        u_s = (u - u_offset) / u_scale,

trains the network on the scaled signals and returns its prediction in the
user's units, ``yhat = y_offset + y_scale * yhat_s``; the prediction error
``E_o`` is in the user's units as well.

Modes (``IdentifierConfig.scaling``):

``declared``
    a range ``[lo, hi]`` per channel (``output_range``, ``input_range``):
    ``offset = (lo + hi) / 2``, ``scale = (hi - lo) / (2 scaling_target)``,
    so the declared range maps onto ``+-scaling_target``. A side without
    ranges is not scaled (offset 0, scale 1: bit-identical to ``none``).
``auto``
    the same map from robust statistics of the first ``scaling_warmup``
    samples (:func:`robust_range`), then frozen. During the warm-up the
    prediction is persistence, ``yhat(k+1) = y(k)``; at its end the network is
    trained on the buffered samples in their order with the frozen scales, so
    it has seen every sample. The scales never change afterwards, so no
    prediction jumps from a re-scaling: with the saturating output
    ``g`` a change of the output scale cannot be absorbed exactly by the
    weights, which is why the map is frozen rather than adapted.

Tapped delays (``order_y`` = n_y, ``order_u`` = n_u): the network's input at
sample k is ``x(k) = [u_s(k); d(k)]`` with the delayed part
``d(k) = [u_s(k-1), ..., u_s(k-n_u+1), y_s(k-1), ..., y_s(k-n_y+1)]``;
y(k) itself is already in the SERNN regressor (``A^T y(k)``, eq. 7.2), so
``n_y = n_u = 1`` is the thesis structure. The delays start filled with the
first sample. The input weights ``B`` split accordingly into the first M rows
``B_u`` (the current input u(k), the controller's decision) and the rest
``B_d`` (:func:`split_input_weights`); :func:`network_input` and
:func:`split_input_weights` are the one definition of this layout.

The snapshot blocks ``y_offset``, ``y_scale``, ``u_offset``, ``u_scale``
(:data:`SNAPSHOT_BLOCKS`, see :mod:`sernn_ident.weight_snapshot`) carry the map
to the controller, which reads them with :func:`snapshot_scales`. With
tapped delays the snapshot also carries :data:`TAP_BLOCKS`: ``input_orders``
``[n_u, n_y]`` and ``delayed_input`` d(k) (network units), the known part of
the next prediction's input, read with :func:`snapshot_taps`.
"""

import copy

import numpy as np

SNAPSHOT_BLOCKS = ('y_offset', 'y_scale', 'u_offset', 'u_scale')
TAP_BLOCKS = ('input_orders', 'delayed_input')
ROBUST_PERCENTILES = (2.0, 98.0)
MAD_TO_SIGMA = 1.4826


def robust_range(x, target=1.0):
    """Offset and scale per column of ``x`` (n, C) from robust statistics (``auto``).

    ``offset = median``; half range ``h = max(p98 - median, median - p2)``;
    for a channel (nearly) constant over the window ``h`` falls back to
    ``1.4826 MAD``, then to ``|median|``, then to 1. ``scale = h / target``.
    Non-finite entries are ignored.
    """
    x = np.asarray(x, dtype=float)
    x = x.reshape(len(x), -1)
    offset = np.zeros(x.shape[1])
    scale = np.ones(x.shape[1])
    for j in range(x.shape[1]):
        col = x[np.isfinite(x[:, j]), j]
        if col.size == 0:
            continue
        med = float(np.median(col))
        lo, hi = np.percentile(col, ROBUST_PERCENTILES)
        h = max(hi - med, med - lo)
        tiny = 1e-12 * max(1.0, abs(med))
        if h <= tiny:
            h = MAD_TO_SIGMA * float(np.median(np.abs(col - med)))
        if h <= tiny:
            h = abs(med) if abs(med) > 0 else 1.0
        offset[j], scale[j] = med, h / target
    return offset, scale


def declared_range(ranges, n, target=1.0, side='output'):
    """Offset and scale of ``n`` channels from ``[[lo, hi], ...]`` (None: identity)."""
    if ranges is None:
        return np.zeros(n), np.ones(n)
    r = np.asarray(ranges, dtype=float).reshape(-1, 2)
    if r.shape[0] != n:
        raise ValueError(f'{side}_range={np.asarray(ranges).tolist()!r} is not allowed: '
                         f'{r.shape[0]} ranges for {n} {side} channels')
    return 0.5 * (r[:, 0] + r[:, 1]), (r[:, 1] - r[:, 0]) / (2.0 * target)


class SignalScaling:
    """The affine maps of the outputs and the inputs (user units <-> network units)."""

    def __init__(self, y_offset, y_scale, u_offset, u_scale):
        self.y_offset = np.asarray(y_offset, dtype=float).copy()
        self.y_scale = np.asarray(y_scale, dtype=float).copy()
        self.u_offset = np.asarray(u_offset, dtype=float).copy()
        self.u_scale = np.asarray(u_scale, dtype=float).copy()
        for name in SNAPSHOT_BLOCKS:
            v = getattr(self, name)
            if not np.all(np.isfinite(v)) or (name.endswith('scale') and np.any(v <= 0)):
                raise ValueError(f'{name}={v.tolist()!r} is not allowed; expected finite '
                                 'values (scales > 0)')

    @classmethod
    def identity(cls, n_outputs, n_inputs):
        """No scaling (the thesis's units)."""
        return cls(np.zeros(n_outputs), np.ones(n_outputs), np.zeros(n_inputs),
                   np.ones(n_inputs))

    @classmethod
    def from_warmup(cls, u, y, fraction=0.2, spread=2.0):
        """Offsets = mean, scales = ``spread`` x std over the first ``fraction`` of a record.

        Only the warm-up window is read, so the scored window (the last 30 %)
        never informs the map; a channel constant over the window gets scale 1.
        """
        u = np.asarray(u, dtype=float).reshape(len(u), -1)
        y = np.asarray(y, dtype=float).reshape(len(y), -1)
        n = max(2, int(np.ceil(fraction * len(y))))

        def stats(x):
            mu = x[:n].mean(axis=0)
            sd = spread * x[:n].std(axis=0)
            return mu, np.where(sd > 1e-12 * np.maximum(1.0, np.abs(mu)), sd, 1.0)

        return cls(*stats(y), *stats(u))

    @classmethod
    def from_window(cls, u, y, target):
        """The ``auto`` map (:func:`robust_range`) of the records ``u``, ``y``."""
        return cls(*robust_range(y, target), *robust_range(u, target))

    def is_identity(self):
        """True when every offset is 0 and every scale 1."""
        return bool(np.all(self.u_offset == 0) and np.all(self.u_scale == 1)
                    and np.all(self.y_offset == 0) and np.all(self.y_scale == 1))

    def scale_y(self, y):
        """``(y - y_offset) / y_scale``."""
        return (np.asarray(y, dtype=float) - self.y_offset) / self.y_scale

    def unscale_y(self, y_s):
        """``y_offset + y_scale * y_s``."""
        return self.y_offset + self.y_scale * y_s

    def scale_u(self, u):
        """``(u - u_offset) / u_scale``."""
        return (np.asarray(u, dtype=float) - self.u_offset) / self.u_scale

    def blocks(self):
        """The snapshot blocks, name -> (channels,) array."""
        return {name: getattr(self, name).copy() for name in SNAPSHOT_BLOCKS}


def snapshot_scales(snapshot):
    """:class:`SignalScaling` of a snapshot (mapping or WeightSnapshot); None without blocks."""
    try:
        values = [np.ravel(snapshot[name]) for name in SNAPSHOT_BLOCKS]
    except KeyError:
        return None
    return SignalScaling(*values)


def delayed_size(n_outputs, n_inputs, order_y, order_u):
    """Length of d(k): ``M (n_u - 1) + P (n_y - 1)``."""
    return int(n_inputs) * (int(order_u) - 1) + int(n_outputs) * (int(order_y) - 1)


def network_input(u_s, delayed):
    """``x(k) = [u_s(k); d(k)]``: the network's input from the current input and d(k)."""
    return np.concatenate([np.ravel(u_s), np.ravel(delayed)])


def split_input_weights(B, n_inputs):
    """``(B_u, B_d)``: the rows of B for the current input u(k) and for d(k).

    ``B`` (M n_u + P (n_y - 1), P); ``B_u = B[:M]``, ``B_d = B[M:]`` (empty
    for order 1), so ``B^T x(k) = B_u^T u_s(k) + B_d^T d(k)``.
    """
    B = np.asarray(B, dtype=float)
    return B[:int(n_inputs)], B[int(n_inputs):]


def shift_delayed(delayed, u_s, y_s, orders):
    """d(k+1) from d(k), the input u_s(k) and the output y_s(k) (network units).

    ``orders = (n_u, n_y)``; the oldest tap of each kind drops out.
    """
    n_u, n_y = (int(v) for v in np.ravel(orders))
    u_s, y_s = np.ravel(u_s), np.ravel(y_s)
    M, P = u_s.size, y_s.size
    d = np.ravel(delayed)
    u_old, y_old = d[:M * (n_u - 1)], d[M * (n_u - 1):]
    u_new = np.concatenate([u_s, u_old])[:M * (n_u - 1)]
    y_new = np.concatenate([y_s, y_old])[:P * (n_y - 1)]
    return np.concatenate([u_new, y_new])


class InputTaps:
    """The delayed part d(k) of a snapshot: orders and values (network units)."""

    def __init__(self, orders, delayed):
        self.orders = tuple(int(v) for v in np.ravel(orders))
        self.delayed = np.ravel(np.asarray(delayed, dtype=float)).copy()


def snapshot_taps(snapshot):
    """:class:`InputTaps` of a snapshot; None without :data:`TAP_BLOCKS` (order 1)."""
    try:
        return InputTaps(snapshot['input_orders'], snapshot['delayed_input'])
    except KeyError:
        return None


class ScaledIdentifier:
    """A network behind the signal map and the tapped delays; the networks' online API.

    ``update(y)``, ``predict(u)``, ``step(y, u)`` take and return the user's
    units; every other attribute (weights, forgetting, covariance traces,
    clip counts, layers) is the wrapped network's, in its own units.

    Parameters
    ----------
    net : network of :mod:`sernn_ident.network`
        Built with ``P`` outputs and ``M n_u + P (n_y - 1)`` inputs.
    config : IdentifierConfig
    n_outputs, n_inputs : int
        P and M of the user's signals.
    """

    def __init__(self, net, config, n_outputs, n_inputs):
        self.net = net
        self.cfg = config
        self.P, self.M = int(n_outputs), int(n_inputs)
        self.order_y, self.order_u = int(config.order_y), int(config.order_u)
        self.scaling = None
        if config.scaling == 'declared':
            self.scaling = SignalScaling(
                *declared_range(config.output_range, self.P, config.scaling_target, 'output'),
                *declared_range(config.input_range, self.M, config.scaling_target, 'input'))
        elif config.scaling == 'none':
            self.scaling = SignalScaling(np.zeros(self.P), np.ones(self.P),
                                         np.zeros(self.M), np.ones(self.M))
        self.warmup = [] if self.scaling is None else None   # buffered (y, extra, u)
        self.sample_count = 0
        self.prediction_error = np.zeros(self.P)
        self._y = None                    # y(k), user units
        self._extra = {}
        self._yhat_next = np.zeros(self.P)
        self._y_taps = None               # scaled y(k), ..., y(k-n_y+1)
        self._u_taps = None               # scaled u(k), ..., u(k-n_u+1)

    @property
    def n_outputs(self):
        return self.P

    @property
    def n_inputs(self):
        return self.M

    @property
    def scales_frozen(self):
        """True once the map is known (always, except during the ``auto`` warm-up)."""
        return self.scaling is not None

    def __getattr__(self, name):
        if name in ('net', '__setstate__', '__deepcopy__'):
            raise AttributeError(name)
        return getattr(self.net, name)

    # -- online step -------------------------------------------------------------
    def update(self, y, **extra):
        """y(k) in user units; ``extra`` (``y_nn``, ``y_des``: outputs) as the network's."""
        y = np.asarray(y, dtype=float).reshape(-1)
        if y.shape != (self.P,) or not np.isfinite(y).all():
            raise ValueError(f'y must have {self.P} finite entries, got {y.tolist()}')
        self.sample_count += 1
        if self.scaling is None:
            # warm-up: E_o(k) of the persistence prediction
            self.prediction_error = y - self._y if self._y is not None else np.zeros(self.P)
            self._y, self._extra = y, extra
            return
        self._update_scaled(y, extra)
        self._y = y

    def _update_scaled(self, y, extra):
        sc = self.scaling
        ys = sc.scale_y(y)
        kw = {k: (sc.scale_y(v) if k in ('y_nn', 'y_des') else sc.scale_u(v))
              for k, v in extra.items() if v is not None}
        first = self._y_taps is None
        if (self.order_u > 1 or self.order_y > 1) and 'u' not in kw \
                and self.cfg.vff_signal == 'averaged':
            # the averaged forgetting's u(k-1) (eq. 7.6): the current input, not x(k-1)
            kw['u'] = np.zeros(self.M) if self._u_taps is None else self._u_taps[0]
        self.net.update(ys, **kw)
        # E_o(k) in user units (a model without E_o, e.g. ArxRls: y(k) - yhat(k))
        inner = getattr(self.net, 'prediction_error', None)
        self.prediction_error = sc.y_scale * inner if inner is not None else (
            np.zeros(self.P) if first else y - self._yhat_next)
        if first:
            self._y_taps = np.tile(ys, (self.order_y, 1))
        else:
            self._y_taps[1:] = self._y_taps[:-1]      # shift the taps in place
            self._y_taps[0] = ys

    def _predict_scaled(self, u):
        sc = self.scaling
        us = sc.scale_u(u)
        if self._u_taps is None:
            self._u_taps = np.tile(us, (self.order_u, 1))
        else:
            self._u_taps[1:] = self._u_taps[:-1]
            self._u_taps[0] = us
        x = network_input(self._u_taps[0], self._delayed(self._u_taps[1:]))
        return sc.unscale_y(self.net.predict(x))

    def _delayed(self, u_past):
        """d = [u_past, y_s(k-1), ..., y_s(k-n_y+1)] (y taps after update(y(k)))."""
        return np.concatenate([np.ravel(u_past), self._y_taps[1:].ravel()])

    def predict(self, u):
        """u(k) in user units; returns yhat(k+1) in user units, shape (P,)."""
        u = np.asarray(u, dtype=float).reshape(-1)
        if u.shape != (self.M,) or not np.isfinite(u).all():
            raise ValueError(f'u must have {self.M} finite entries, got {u.tolist()}')
        if self._y is None:
            raise ValueError('predict(u) before the first update(y)')
        if self.scaling is None:
            self.warmup.append((self._y, self._extra, u))
            if len(self.warmup) < self.cfg.scaling_warmup:
                self._yhat_next = self._y.copy()           # persistence
                return self._yhat_next.copy()
            ys = np.array([w[0] for w in self.warmup])
            us = np.array([w[2] for w in self.warmup]).reshape(len(ys), self.M)
            t = self.cfg.scaling_target
            self.scaling = SignalScaling(*robust_range(ys, t), *robust_range(us, t))
            error = self.prediction_error
            for y_k, extra_k, u_k in self.warmup:
                self._update_scaled(y_k, extra_k)
                pred = self._yhat_next = self._predict_scaled(u_k)
            self.prediction_error = error
            self.warmup = None
            self._yhat_next = pred
            return pred.copy()
        self._yhat_next = self._predict_scaled(u)
        return self._yhat_next.copy()

    def step(self, y, u, **extra):
        """``update(y, **extra)`` then ``predict(u)``; returns yhat(k+1), user units."""
        self.update(y, **extra)
        return self.predict(u)

    # -- snapshots ---------------------------------------------------------------
    def signal_scales(self):
        """The snapshot blocks (name -> array) once the map is known, else None."""
        return None if self.scaling is None else self.scaling.blocks()

    def input_taps(self):
        """The :data:`TAP_BLOCKS` of the next prediction (after ``update(y(k))``), or None
        with order 1.

        ``delayed_input`` = d(k) = [u_s(k-1), ..., y_s(k-1), ...]; zeros before
        the first sample (and the first input) is known.
        """
        if self.order_u == 1 and self.order_y == 1:
            return None
        size = self.M * (self.order_u - 1) + self.P * (self.order_y - 1)
        if self._y_taps is None:
            d = np.zeros(size)
        else:
            u_past = (np.zeros((self.order_u - 1, self.M)) if self._u_taps is None
                      else self._u_taps[:self.order_u - 1])
            d = self._delayed(u_past)
        return {'input_orders': np.array([float(self.order_u), float(self.order_y)]),
                'delayed_input': d}

    def state_dict(self):
        """Deep copy of the complete state (the network's and the map's)."""
        own = {k: v for k, v in self.__dict__.items() if k not in ('net', 'cfg')}
        return {'net': self.net.state_dict(), 'own': copy.deepcopy(own)}

    def load_state_dict(self, d):
        """Restore a :meth:`state_dict`."""
        self.net.load_state_dict(d['net'])
        self.__dict__.update(copy.deepcopy(d['own']))
