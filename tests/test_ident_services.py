"""The identifier's services change what it publishes, in a running closed loop.

``~/enable_adaptation`` (SetBool), ``~/reset_covariance`` and ``~/reset``
(Trigger) on ``sernn_ident``, called while the three-node lockstep loop
runs. What a wrong implementation gets wrong: frozen weights that still
drift (or a freeze that only stops publishing), a covariance reset that is
not ``p0 I`` (trace ``p0 n`` for each neuron, n regressors), a weight reset
that does not give back the initial weights (snapshot 0's), or diagnostics
that do not show the state. Each service response names the sample count at
which it took effect; the snapshot of that sample (header ``sample``) is the
first one made with the new state.
"""

import re

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import SetBool, Trigger

from ros_harness import call_service, wait_for
from sernn_experiment.node_params import write_node_params
from sernn_experiment.scenario import load_scenario
from sernn_ident.config import load_preset
from sernn_node_common.weight_snapshot import decode_snapshot

WEIGHTS = ('A', 'B', 'C')
TIMEOUT = 60.0


def _snapshots(collector):
    """Decoded snapshots by header sample (the first of a resent one)."""
    out = {}
    for msg in collector.messages:
        snapshot = decode_snapshot(msg)
        out.setdefault(snapshot.sample, snapshot.matrices)
    return out


def _wait_snapshots(collector, last):
    wait_for(lambda: max(_snapshots(collector), default=-1) >= last, TIMEOUT,
             what=f'the snapshot of sample {last}')
    return _snapshots(collector)


def _call(test_node, srv_type, name, request):
    """Call the service; return the sample count its response names."""
    response = call_service(test_node.node, srv_type, f'/sernn_ident/{name}', request, TIMEOUT)
    assert response.success, response.message
    return int(re.search(r'at sample (\d+)', response.message).group(1))


def _diagnostics(collector, adaptation, weight_resets=0, covariance_resets=0):
    """Wait for an identifier status with ``adaptation`` and at least these resets."""
    def find():
        for msg in reversed(collector.messages):
            for status in msg.status:
                values = {kv.key: kv.value for kv in status.values}
                if status.name == 'sernn_ident: identifier' \
                        and values.get('adaptation') == adaptation \
                        and int(values['weight_resets']) >= weight_resets \
                        and int(values['covariance_resets']) >= covariance_resets:
                    return values
        return None
    return wait_for(find, TIMEOUT, what=f'diagnostics: adaptation {adaptation}, '
                    f'{weight_resets} weight and {covariance_resets} covariance resets')


def _status_message(collector):
    """The message of the newest identifier status that says adaptation is disabled."""
    def find():
        for msg in reversed(collector.messages):
            for status in msg.status:
                if status.name == 'sernn_ident: identifier' and 'disabled' in status.message:
                    return status.message
        return None
    return wait_for(find, TIMEOUT, what='a status message naming the freeze')


def _same(a, b, names=WEIGHTS):
    return all(np.array_equal(a[n], b[n]) for n in names)


def test_freeze_reset_covariance_reset_and_resume(launch, test_node, tmp_path):
    scenario = load_scenario('thesis_7_4_2').with_changes(duration=120.0, seed=5)
    config = load_preset(scenario.identifier['preset']).replace(
        **scenario.identifier['overrides'])
    paths = write_node_params(scenario, tmp_path, state_readers=3)
    weights = test_node.collect('/sernn/weights', Float64MultiArray, depth=20000)
    diagnostics = test_node.collect('/diagnostics', DiagnosticArray, depth=1000)
    test_node.collect('/joint_states', JointState, depth=10)
    nodes = [launch('sernn_ident', 'sernn_ident', params_file=paths['sernn_ident'],
                    params={'diagnostics_period': 0.1}),
             launch('loq_controller', 'loq_controller', params_file=paths['loq_controller'])]
    test_node.wait_for_match(weights, timeout=TIMEOUT)
    nodes.append(launch('puma_sim', 'puma_sim', params_file=paths['puma_sim']))
    start = _wait_snapshots(weights, 20)
    initial = start[0]
    n = sum(initial[name].shape[0] for name in WEIGHTS)          # regressors of a neuron
    full = config.p0 * n                                         # trace(p0 I)
    assert not _same(start[19], start[20]), 'the weights do not adapt to begin with'
    assert not np.array_equal(start[20]['covariance_trace_output'].ravel(),
                              np.full(3, full))
    assert _diagnostics(diagnostics, 'enabled')['weight_resets'] == '0'

    # freeze: every later snapshot carries the same weights, covariance and forgetting
    frozen_at = _call(test_node, SetBool, 'enable_adaptation', SetBool.Request(data=False))
    snaps = _wait_snapshots(weights, frozen_at + 60)
    frozen = snaps[frozen_at]
    for k in range(frozen_at, frozen_at + 61):
        assert _same(snaps[k], frozen, WEIGHTS + ('covariance_trace_output',
                                                  'forgetting_output')), k
    assert not _same(frozen, initial)
    assert 'adaptation disabled' in _status_message(diagnostics)

    # covariance reset (still frozen): trace(P_j) = p0 n for every neuron, weights kept
    reset_at = _call(test_node, Trigger, 'reset_covariance', Trigger.Request())
    snaps = _wait_snapshots(weights, reset_at + 20)
    for k in range(reset_at, reset_at + 21):
        np.testing.assert_array_equal(snaps[k]['covariance_trace_output'].ravel(),
                                      np.full(3, full))
        assert _same(snaps[k], frozen), k
    _diagnostics(diagnostics, 'disabled', covariance_resets=1)

    # full reset: the initial weights (snapshot 0's) and p0 I
    weights_at = _call(test_node, Trigger, 'reset', Trigger.Request())
    snaps = _wait_snapshots(weights, weights_at + 20)
    for k in range(weights_at, weights_at + 21):
        assert _same(snaps[k], initial), k
        np.testing.assert_array_equal(snaps[k]['covariance_trace_output'].ravel(),
                                      np.full(3, full))
    _diagnostics(diagnostics, 'disabled', weight_resets=1, covariance_resets=2)

    # resume: the weights move away from the initial ones, the covariance shrinks
    resumed_at = _call(test_node, SetBool, 'enable_adaptation', SetBool.Request(data=True))
    snaps = _wait_snapshots(weights, resumed_at + 5)
    later = snaps[resumed_at + 5]
    assert not _same(later, initial)
    assert np.all(later['covariance_trace_output'] < full)
    _diagnostics(diagnostics, 'enabled', weight_resets=1, covariance_resets=2)
    for node in nodes:
        node.stop()
