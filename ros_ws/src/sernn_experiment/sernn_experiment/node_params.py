"""A scenario as the three nodes' params files: one translation, used everywhere.

The runner, the DDS tests and a user who wants to start the nodes by hand
all get the same files from :func:`write_node_params`, so that the
three-node lockstep loop runs exactly the configuration that
:mod:`sernn_experiment.closed_loop` runs in process.
"""

from pathlib import Path

import numpy as np
import yaml
from sernn_node_common.parameter_table import check_value

#: Topics of an experiment, with their types (what the recorder records).
EXPERIMENT_TOPICS = {
    '/joint_states': 'sensor_msgs/msg/JointState',
    '/puma/ground_truth': 'sensor_msgs/msg/JointState',
    '/clock': 'rosgraph_msgs/msg/Clock',
    '/effort_controller/commands': 'std_msgs/msg/Float64MultiArray',
    '/sernn/weights': 'std_msgs/msg/Float64MultiArray',
    '/sernn/prediction': 'sensor_msgs/msg/JointState',
    '/loq_controller/reference': 'sensor_msgs/msg/JointState',
    '/loq_controller/state_estimate': 'sensor_msgs/msg/JointState',
    '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
}


def _as_ros_values(specs, values, n):
    """``values`` validated by their rows of a node's table, as ROS parameter values."""
    by_name = {spec.name: spec for spec in specs}
    ros = {}
    for key, value in values.items():
        value = check_value(by_name[key], value, n)
        ros[key] = value.tolist() if isinstance(value, np.ndarray) else value
    return ros


def sim_parameters(scenario, state_readers=2, truth_readers=0):
    """``puma_sim`` parameters of ``scenario`` (noise seed, duration; its ``sim.mode``,
    lockstep unless the scenario says realtime)."""
    from puma_sim.config import arm_of, parameter_specs
    arm = arm_of(scenario.sim)
    params = _as_ros_values(parameter_specs(scenario.sim.get('arm_model', 'puma3'), arm),
                            scenario.sim, arm.n)
    params.update(duration=float(scenario.duration), mode=params.get('mode', 'lockstep'),
                  min_state_subscribers=int(state_readers),
                  min_truth_subscribers=int(truth_readers))
    if 'joint_names' not in params:
        params['joint_names'] = list(arm.joint_names)
    return params


def identifier_parameters(scenario):
    """``sernn_ident`` parameters of ``scenario``."""
    ident = scenario.identifier
    if ident.get('input_signal', 'applied') != 'applied':
        raise ValueError(f"identifier.input_signal={ident['input_signal']!r} is not allowed "
                         'with the nodes (the sernn_ident node reads /joint_states effort); '
                         'expected applied, or run the scenario in process')
    overrides = dict(ident.get('overrides') or {})
    params = {
        'preset': ident['preset'],
        'preset_overrides': yaml.safe_dump(overrides, default_flow_style=True).strip(),
        'initial_weights': ident['initial_weights'],
        'initial_weights_seed': int(scenario.seed),
        'initial_weights_scale': float(ident['initial_weights_scale']),
        'weight_limit': float(ident['weight_limit']),
        'covariance_trace_limit': float(ident['covariance_trace_limit']),
    }
    return params


def controller_parameters(scenario, reference_file, sim_params_file=None):
    """``loq_controller`` parameters of ``scenario``."""
    from loq_controller.parameters import config_specs
    ctrl = dict(scenario.controller)
    preset = ctrl.pop('preset', 'default')
    params = _as_ros_values(config_specs(preset), ctrl, ctrl['n_joints'])
    params.update(preset=preset, reference_file=str(reference_file))
    if sim_params_file is not None:
        params['oracle_sim_params_file'] = str(sim_params_file)
    return params


def write_node_params(scenario, directory, state_readers=2, statistics_dir=None,
                      truth_readers=0, overrides=None):
    """Write ``puma_sim.yaml``, ``sernn_ident.yaml``, ``loq_controller.yaml`` and
    ``reference.yaml`` for ``scenario`` into ``directory``; return their paths.

    Parameters
    ----------
    state_readers : int
        Subscribers of ``/joint_states`` the sim waits for before state 0
        (identifier + controller, + recorder, + test node).
    truth_readers : int
        Subscribers of ``/puma/ground_truth`` and ``/clock`` it waits for as well
        (1: a recorder).
    statistics_dir : path, optional
        If given, each node writes its publication counts there at exit.
    overrides : dict, optional
        ``{node: {parameter: value}}`` set last (a node name not written here
        is refused).
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = {name: directory / f'{name}.yaml'
             for name in ('puma_sim', 'sernn_ident', 'loq_controller', 'reference')}
    paths['reference'].write_text(yaml.safe_dump({'reference': scenario.absolute_reference()}))
    params = {
        'puma_sim': sim_parameters(scenario, state_readers, truth_readers),
        'sernn_ident': identifier_parameters(scenario),
        'loq_controller': controller_parameters(scenario, paths['reference'].resolve(),
                                                paths['puma_sim'].resolve()),
    }
    # one joint set for all three nodes: the sim's (every message is checked against it)
    joint_names = list(params['puma_sim']['joint_names'])
    params['sernn_ident']['joint_names'] = joint_names
    params['loq_controller']['joint_names'] = joint_names
    # the controller's loop mode follows the sim's (realtime: no waiting, one sample ahead)
    params['loq_controller']['loop_mode'] = params['puma_sim']['mode']
    params['sernn_ident']['use_sim_time'] = True
    params['loq_controller']['use_sim_time'] = True
    if statistics_dir is not None:
        for node in params:
            params[node]['statistics_file'] = str(Path(statistics_dir).resolve() / f'{node}.json')
    for node, values in (overrides or {}).items():
        if node not in params:
            raise ValueError(f'node parameters for {node!r}: expected one of {sorted(params)}')
        params[node].update(values)
    for node, values in params.items():
        # '/**': the file applies to the node under any namespace (launch files, ns:=/arm1)
        paths[node].write_text(yaml.safe_dump({'/**': {'ros__parameters': values}}))
    return paths
