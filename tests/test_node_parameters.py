"""Every node checks its params file against its table before it starts.

A wrong type or value (``max_abs_velocity: fast``, ``pd_kp: high``), or a
``statistics_file`` in a folder that does not exist, stops the node with exit
code 2 and one line naming the parameter, the value and what is allowed, no
traceback; a parameter the node does not declare is named in a warning.
"""

import pytest

from ros_harness import wait_for

STARTUP = 30.0          # discovery and process start on a loaded machine [s]


@pytest.mark.parametrize('package, name, value, allowed', [
    ('sernn_ident', 'max_abs_velocity', 'fast', 'a finite number in [0.0, 1000000.0]'),
    ('loq_controller', 'pd_kp', 'high', '1 or 3 finite numbers'),
    ('loq_controller', 'mode', 'mpc', "one of ['loq', 'pd', 'computed_torque']"),
    ('puma_sim', 'sample_time', 'fast', 'a finite number in [0.0001, 1.0]'),
    ('sernn_ident', 'statistics_file', '/no/such/folder/stats.json', 'an existing folder'),
], ids=lambda x: x if isinstance(x, str) and '/' not in x else None)
def test_bad_parameter_stops_the_node_with_one_line(launch, package, name, value, allowed):
    process = launch(package, package, params={name: value})
    assert process.wait(timeout=STARTUP) == 2
    output = process.output()
    assert 'Traceback' not in output, output
    fatal = [line for line in output.splitlines() if '[FATAL]' in line]
    assert len(fatal) == 1, output
    assert f"parameter '{name}' = {value!r} is not allowed" in fatal[0], fatal[0]
    assert allowed in fatal[0], fatal[0]


def test_undeclared_parameter_is_named_at_start_up(launch):
    process = launch('sernn_ident', 'sernn_ident', params={'max_abs_velocty': 10.0})
    wait_for(lambda: 'max_abs_velocty' in process.output(), STARTUP, what='the warning')
    warning = [line for line in process.output().splitlines() if 'max_abs_velocty' in line]
    assert 'WARN' in warning[0] and 'not parameters of this node' in warning[0]
    assert process.running()


@pytest.mark.parametrize('key, applies', [('loq_controller', False), ('/arm1/sernn_ident', False),
                                          ('sernn_ident', True), ('/**', True)])
def test_a_params_file_for_another_node_is_named_at_start_up(launch, tmp_path, key, applies):
    """A file keyed for another node name (or namespace) would be ignored silently."""
    path = tmp_path / 'other.yaml'
    path.write_text(f"'{key}':\n  ros__parameters:\n    error_window: 7\n")
    process = launch('sernn_ident', 'sernn_ident', params_file=path)
    wait_for(lambda: 'waiting for /joint_states' in process.output(), STARTUP,
             what='the start-up line')
    warnings = [line for line in process.output().splitlines() if 'has no section' in line]
    assert process.running()
    if applies:
        assert warnings == []
    else:
        assert len(warnings) == 1 and str(path) in warnings[0] and key in warnings[0], warnings


def test_a_missing_oracle_params_file_stops_the_controller_with_one_line(launch):
    process = launch('loq_controller', 'loq_controller',
                     params={'mode': 'computed_torque',
                             'oracle_sim_params_file': '/no/such/puma_sim.yaml'})
    assert process.wait(timeout=STARTUP) == 2
    output = process.output()
    assert 'Traceback' not in output, output
    fatal = [line for line in output.splitlines() if '[FATAL]' in line]
    assert len(fatal) == 1 and "'oracle_sim_params_file' = '/no/such/puma_sim.yaml'" in fatal[0]
    assert 'No such file' in fatal[0], fatal[0]
