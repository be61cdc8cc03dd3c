"""The field's online learners (sernn_ident.learners) against exact or independent results."""

import itertools

import numpy as np
import pytest
import scipy.linalg

from sernn_bench import learners_bench
from sernn_bench.learners_bench import last30_nrmse
from sernn_ident import online
from sernn_ident.learners import EchoStateNetwork, EkfRnn, KernelRls, ScaledLearner
from sernn_ident.linear_baselines import ArxRls, Persistence
from sernn_ident.online import run_online, score
from sernn_ident.scaling import SignalScaling


def _linear_plant(seed, n=600):
    """y(k+1) = 0.7 y(k) - 0.4 u(k) + 0.1 with a random input."""
    rng = np.random.default_rng(seed)
    u = rng.uniform(-1, 1, size=(n, 1))
    y = np.zeros((n, 1))
    for k in range(n - 1):
        y[k + 1] = 0.7 * y[k] - 0.4 * u[k] + 0.1
    return u, y


def _rnn_teacher(seed, n, n_hidden=3, scale=0.5):
    """Data of a net of EkfRnn's structure: h = tanh(W_h [y; u; h; 1]), y' = W_o [h; 1]."""
    rng = np.random.default_rng(seed)
    W_h = rng.normal(0, scale, (n_hidden, 2 + n_hidden + 1))
    W_o = 2 * rng.normal(0, scale, (1, n_hidden + 1))
    u = rng.uniform(-1, 1, (n, 1))
    y = np.zeros((n, 1))
    h = np.zeros(n_hidden)
    for k in range(n - 1):
        h = np.tanh(W_h @ np.concatenate([y[k], u[k], h, [1.0]]))
        y[k + 1] = W_o @ np.concatenate([h, [1.0]])
    return u, y, W_h, W_o


# -- ESN ------------------------------------------------------------------------------------
def test_esn_reservoir_has_the_documented_spectral_radius():
    esn = EchoStateNetwork(1, 1, n_reservoir=50, spectral_radius=0.8, seed=3)
    assert np.max(np.abs(np.linalg.eigvals(esn.W))) == pytest.approx(0.8, rel=1e-9)
    assert np.count_nonzero(esn.W) < 0.2 * esn.W.size        # connectivity 0.1


def test_esn_identifies_a_linear_plant_in_the_span_of_its_readout():
    # z(k) = [1; y(k); u(k); x(k)] contains the plant's regressor [1; y; u]:
    # RLS without forgetting reaches the exact fit, error limited by 1 / p0 only.
    u, y = _linear_plant(seed=1)
    esn = EchoStateNetwork(1, 1, n_reservoir=30, forgetting=1.0, p0=1e8, seed=0)
    run = run_online(esn, u, y)
    assert last30_nrmse(y, run['yhat']) < 1e-5
    assert score(run)['success']             # online.score takes a learner's run unchanged
    # and the plant is not trivial: persistence is far off
    assert last30_nrmse(y, run_online(Persistence(1, 1), u, y)['yhat']) > 0.3


def test_esn_forgets_its_initial_state_echo_state_property():
    rng = np.random.default_rng(0)
    a, b = EchoStateNetwork(1, 1, n_reservoir=40, spectral_radius=0.9, seed=5), \
        EchoStateNetwork(1, 1, n_reservoir=40, spectral_radius=0.9, seed=5)
    b.x = rng.uniform(-1, 1, 40)
    for k in range(300):
        s = rng.uniform(-1, 1, 2)
        a.step(s[:1], s[1:])
        b.step(s[:1], s[1:])
    assert np.max(np.abs(a.x - b.x)) < 1e-6


# -- KRLS -----------------------------------------------------------------------------------
def test_krls_with_a_quadratic_kernel_identifies_a_quadratic_plant_exactly():
    # y(k+1) = 0.5 y - 0.3 y^2 + 0.4 u + 0.2 y u lies in the span of (x^T x' + 1)^2
    # over x = [y(k), u(k)], a feature space of dimension 6: ALD keeps 6 samples.
    rng = np.random.default_rng(2)
    n = 500
    u = rng.uniform(-1, 1, (n, 1))
    y = np.zeros((n, 1))
    for k in range(n - 1):
        y[k + 1] = 0.5 * y[k] - 0.3 * y[k] ** 2 + 0.4 * u[k] + 0.2 * y[k] * u[k]
    model = KernelRls(1, 1, order_y=1, order_u=1, kernel='polynomial', degree=2, nu=1e-6)
    run = run_online(model, u, y)
    assert model.dictionary_size == 6
    assert last30_nrmse(y, run['yhat']) < 1e-6


def test_krls_with_every_sample_in_the_dictionary_is_kernel_interpolation():
    # nu = 0 and a large budget: alpha = K^-1 y over all samples (Engel et al. eq. 3.14).
    rng = np.random.default_rng(4)
    n = 25
    u = rng.uniform(-1, 1, (n, 1))
    y = np.sin(3 * np.cumsum(u, axis=0) / 5)
    model = KernelRls(1, 1, order_y=1, order_u=1, sigma=0.5, nu=0.0, budget=1000)
    run_online(model, u, y)
    X = model.dictionary
    K = np.exp(-((X[:, None, :] - X[None, :, :]) ** 2).sum(-1) / (2 * 0.5 ** 2))
    targets = y[1:len(X) + 1]
    np.testing.assert_allclose(model.alpha, np.linalg.solve(K, targets), rtol=1e-6,
                               atol=1e-6)
    np.testing.assert_allclose(model.K_inv, np.linalg.inv(K), rtol=1e-6, atol=1e-6)


def test_krls_dictionary_stops_at_its_budget():
    u, y = _linear_plant(seed=5, n=800)
    model = KernelRls(1, 1, sigma=0.3, nu=1e-6, budget=12)
    run = run_online(model, u, y)
    assert model.dictionary_size == 12
    assert run['diverged_at'] is None and model.is_finite()


# -- EKF-RNN --------------------------------------------------------------------------------
def test_ekf_rnn_rtrl_derivatives_equal_finite_differences():
    rng = np.random.default_rng(1)
    n = 30
    u, y = rng.uniform(-1, 1, (n, 1)), rng.uniform(-1, 1, (n, 1))
    W_h = EkfRnn(1, 1, n_hidden=3, seed=2).W_h

    def rolled(W):
        m = EkfRnn(1, 1, n_hidden=3, seed=2, initial_weights=dict(
            W_h=W, W_o=EkfRnn(1, 1, n_hidden=3, seed=2).W_o))
        for k in range(n):
            m._y = y[k]                 # feed y(k) without a filter step
            out = m.predict(u[k])
        return m, out

    J = rolled(W_h)[0].jacobian_hidden()
    eps = 1e-6
    fd = np.zeros_like(J)
    for j in range(W_h.shape[0]):
        for col in range(W_h.shape[1]):
            Wp, Wm = W_h.copy(), W_h.copy()
            Wp[j, col] += eps
            Wm[j, col] -= eps
            fd[:, j, col] = (rolled(Wp)[1] - rolled(Wm)[1]) / (2 * eps)
    np.testing.assert_allclose(J, fd, atol=1e-8)


def test_ekf_rnn_step_equals_the_global_ekf_with_block_diagonal_covariance():
    rng = np.random.default_rng(0)
    P, M, N = 2, 1, 3
    m = EkfRnn(P, M, n_hidden=N, seed=1, q=0.0, r=0.3)
    for _ in range(5):
        m.step(rng.normal(size=P), rng.normal(size=M))
    for g in range(N):
        A = rng.normal(size=(m.n_h, m.n_h))
        m.P_h[g] = A @ A.T + np.eye(m.n_h)
    for g in range(P):
        A = rng.normal(size=(N + 1, N + 1))
        m.P_o[g] = A @ A.T + np.eye(N + 1)
    yhat = m.predict(rng.normal(size=M))
    H = np.zeros((N * m.n_h + P * (N + 1), P))
    H[:N * m.n_h] = m.jacobian_hidden().reshape(P, -1).T
    z = np.concatenate([m.h, [1.0]])
    for p in range(P):
        H[N * m.n_h + p * (N + 1):N * m.n_h + (p + 1) * (N + 1), p] = z
    Pfull = scipy.linalg.block_diag(*m.P_h, *m.P_o)
    w = np.concatenate([m.W_h.ravel(), m.W_o.ravel()])
    y = rng.normal(size=P)
    # Haykin (2001) eq. 2.12-2.15 with one group holding all weights
    K = Pfull @ H @ np.linalg.inv(0.3 * np.eye(P) + H.T @ Pfull @ H)
    w_new = w + K @ (y - yhat)
    P_new = Pfull - K @ H.T @ Pfull
    m.update(y)
    np.testing.assert_allclose(np.concatenate([m.W_h.ravel(), m.W_o.ravel()]), w_new,
                               atol=1e-12)
    mask = scipy.linalg.block_diag(*[np.ones_like(a) for a in (*m.P_h, *m.P_o)]) > 0
    np.testing.assert_allclose(scipy.linalg.block_diag(*m.P_h, *m.P_o)[mask], P_new[mask],
                               atol=1e-12)


@pytest.mark.parametrize('teacher_seed', [1, 2])
def test_ekf_rnn_identifies_a_net_of_its_own_structure(teacher_seed):
    u, y, W_h, W_o = _rnn_teacher(teacher_seed, 2000)
    rng = np.random.default_rng(9)
    start = dict(W_h=W_h + 0.03 * rng.normal(size=W_h.shape),
                 W_o=W_o + 0.03 * rng.normal(size=W_o.shape))
    trained = run_online(EkfRnn(1, 1, n_hidden=3, p0=1.0, r=1e-2, q=1e-4,
                                initial_weights=start), u, y)
    frozen = run_online(EkfRnn(1, 1, n_hidden=3, p0=1e-12, r=1e12, q=0.0,
                               initial_weights=start), u, y)
    # the exact teacher predicts with zero error, the perturbed start does not
    exact = run_online(EkfRnn(1, 1, n_hidden=3, initial_weights=dict(W_h=W_h, W_o=W_o)), u, y)
    assert np.nanmax(np.abs(exact['error'])) < 1e-12
    assert last30_nrmse(y, trained['yhat']) < 0.02
    assert last30_nrmse(y, trained['yhat']) < last30_nrmse(y, frozen['yhat']) / 3


# -- GRU (optional torch) -------------------------------------------------------------------
def test_gru_learns_a_linear_plant_online():
    pytest.importorskip('torch', reason='torch is an optional extra '
                        '(requirements/bench-learners.txt)')
    from sernn_ident.learners.gru import GruTbptt
    # 800 samples of SGD are far from exact (measured 0.14); an untrained or
    # wrongly trained GRU stays near NRMSE 1, persistence near 0.75.
    u, y = _linear_plant(seed=3, n=800)
    run = run_online(GruTbptt(1, 1, n_hidden=8, window=2, learning_rate=1e-2, seed=0), u, y)
    persistence = last30_nrmse(y, run_online(Persistence(1, 1), u, y)['yhat'])
    assert last30_nrmse(y, run['yhat']) < 0.25 < persistence / 3


# -- scaling hook ---------------------------------------------------------------------------
def test_scaled_arx_predicts_as_the_unscaled_one_in_the_data_units():
    # ARX with bias is affine-equivariant: the scaling hook must map predictions back.
    u, y = _linear_plant(seed=6)
    u2, y2 = 50.0 * u + 3.0, 1e3 * y - 20.0
    sc = SignalScaling.from_warmup(u2, y2)
    plain = run_online(ArxRls(1, 1, 1, 1, forgetting=1.0, p0=1e8), u, y)
    scaled = run_online(ScaledLearner(ArxRls(1, 1, 1, 1, forgetting=1.0, p0=1e8), sc), u2, y2)
    np.testing.assert_allclose(scaled['yhat'][50:], 1e3 * plain['yhat'][50:] - 20.0,
                               rtol=1e-6, atol=1e-6)


def test_warmup_scaling_reads_only_the_warmup_window():
    u, y = _linear_plant(seed=7)
    a = SignalScaling.from_warmup(u, y, fraction=0.2)
    y_late = y.copy()
    y_late[200:] *= 100.0
    b = SignalScaling.from_warmup(u, y_late, fraction=0.2)
    assert np.array_equal(a.y_scale, b.y_scale) and np.array_equal(a.y_offset, b.y_offset)
    np.testing.assert_allclose(a.y_offset, y[:120].mean(axis=0))
    np.testing.assert_allclose(a.y_scale, 2 * y[:120].std(axis=0))


# -- benchmark ------------------------------------------------------------------------------
def _tiny_system(seed, n):
    return _linear_plant(seed, n)


def test_benchmark_times_every_learner_in_the_same_run(monkeypatch):
    # A fake clock behind run_online: every figure of the table must come from it,
    # i.e. from this call (no timing reused from another run), and carry its run id.
    ticks = itertools.count()
    monkeypatch.setattr(online.time, 'perf_counter', lambda: next(ticks) * 1e-6)
    monkeypatch.setitem(learners_bench.SYSTEMS, 'tiny', _tiny_system)
    names = [n for n in learners_bench.LEARNERS if n != 'GRU']
    result = learners_bench.benchmark(['tiny'], names, seeds=[0, 1], samples=120)
    assert {r['learner'] for r in result['rows']} == set(names)
    for r in result['rows']:
        assert r['run_id'] == result['run_id']
        assert r['time_per_sample_s'] == pytest.approx(1e-6)


def test_benchmark_nrmse_and_parameters_against_independent_runs(monkeypatch):
    monkeypatch.setitem(learners_bench.SYSTEMS, 'tiny', _tiny_system)
    result = learners_bench.benchmark(['tiny'], ['ARX-RLS', 'persistence', 'KRLS'],
                                      seeds=[3], samples=300, scaling='none')
    u, y = _linear_plant(3, 300)
    rows = {r['learner']: r for r in result['rows']}
    # persistence: error y(k) - y(k-1) over the last 30 % (k = 210..299), by hand
    e = y[210:, 0] - y[209:-1, 0]
    assert rows['persistence']['nrmse_median'] == pytest.approx(
        np.sqrt(np.mean(e ** 2)) / y[210:, 0].std(), rel=1e-12)
    arx = ArxRls(1, 1, *learners_bench.ORDER, forgetting=0.98)
    ref = run_online(arx, u, y)
    err = ref['error'][210:, 0]
    assert rows['ARX-RLS']['nrmse_median'] == pytest.approx(
        np.sqrt(np.mean(err ** 2)) / y[210:, 0].std(), rel=1e-12)
    assert rows['ARX-RLS']['n_parameters'] == 5 + 15        # theta (5) + triangle of 5 x 5
    assert rows['KRLS']['diverged'] == 0
