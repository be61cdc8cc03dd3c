"""Every node executable stops on SIGINT, a double SIGINT and SIGTERM: exit 0, no traceback.

(Before: an ``RCLError ... context is not valid`` traceback with exit 1 in
about 14 of 240 SIGINT stops, SIGTERM exit 1, a KeyboardInterrupt traceback
on a double SIGINT.)  The signal comes while the node is spinning with its
peers' traffic: the three-node loop runs.  ``SERNN_TEST_REPEAT`` repeats.
"""

import os
import signal

import pytest
from std_msgs.msg import Float64MultiArray

from ros_harness import CONFIG_DIR

REPEAT = int(os.environ.get('SERNN_TEST_REPEAT', '1'))
EXECUTABLES = [('puma_sim', 'puma_sim'), ('sernn_ident', 'sernn_ident'),
               ('loq_controller', 'loq_controller')]
SIGNALS = {'SIGINT': (signal.SIGINT,), 'double SIGINT': (signal.SIGINT, signal.SIGINT),
           'SIGTERM': (signal.SIGTERM,)}


@pytest.mark.parametrize('repeat', range(REPEAT))
@pytest.mark.parametrize('how', list(SIGNALS))
@pytest.mark.parametrize('target', [e[1] for e in EXECUTABLES])
def test_signal_stops_the_node_with_exit_0_and_no_traceback(launch, test_node, target, how,
                                                            repeat):
    weights = test_node.collect('/sernn/weights', Float64MultiArray)
    processes = {}
    for package, name in EXECUTABLES:
        params = {'min_state_subscribers': 2, 'duration': 0.0} if name == 'puma_sim' else None
        processes[name] = launch(package, name, params_file=CONFIG_DIR / f'{name}.yaml',
                                 params=params)
    weights.wait_for_count(20, timeout=60.0, what='snapshots: the loop runs')
    process = processes[target]
    for sig in SIGNALS[how]:
        process.process.send_signal(sig)
    code = process.wait(timeout=30.0)
    output = process.output()
    assert code == 0, output
    assert 'Traceback' not in output and 'RCLError' not in output, output
