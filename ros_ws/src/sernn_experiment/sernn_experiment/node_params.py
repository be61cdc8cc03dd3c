"""A scenario as the three nodes' params files: one translation, used everywhere.

The runner, the DDS tests and a user who wants to start the nodes by hand
all get the same files from :func:`write_node_params`, so that the
three-node lockstep loop runs exactly the configuration that
:mod:`sernn_experiment.closed_loop` runs in process.
"""

import dataclasses
from pathlib import Path

import yaml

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


def _as_ros_value(value, like):
    """``value`` with the ROS parameter type of ``like`` (floats stay floats)."""
    if isinstance(like, bool) or like is None:
        return value
    if isinstance(like, float) and isinstance(value, (int, float)):
        return float(value)
    if isinstance(like, (list, tuple)) and isinstance(value, (list, tuple)):
        if like and isinstance(like[0], float):
            return [float(v) for v in value]
        return list(value)
    return value


def sim_parameters(scenario, state_readers=2, mode='lockstep'):
    """``puma_sim`` parameters of ``scenario`` (noise seed, duration, lockstep)."""
    from puma_sim.config import SimulatorConfig
    defaults = SimulatorConfig().to_dict() if hasattr(SimulatorConfig, 'to_dict') \
        else {f.name: getattr(SimulatorConfig(), f.name)
              for f in dataclasses.fields(SimulatorConfig)}
    params = {}
    for key, value in scenario.sim.items():
        params[key] = _as_ros_value(value, defaults.get(key))
    params.update(duration=float(scenario.duration), mode=mode,
                  min_state_subscribers=int(state_readers))
    return params


def identifier_parameters(scenario):
    """``sernn_ident`` parameters of ``scenario``."""
    ident = scenario.identifier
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
    from loq_controller.controller import ControllerConfig
    ctrl = dict(scenario.controller)
    preset = ctrl.pop('preset', 'default')
    defaults = ControllerConfig.from_dict({}, preset=preset).to_dict()
    params = {key: _as_ros_value(value, defaults.get(key)) for key, value in ctrl.items()}
    params.update(preset=preset, reference_file=str(reference_file))
    if sim_params_file is not None:
        params['oracle_sim_params_file'] = str(sim_params_file)
    return params


def write_node_params(scenario, directory, state_readers=2, statistics_dir=None):
    """Write ``puma_sim.yaml``, ``sernn_ident.yaml``, ``loq_controller.yaml`` and
    ``reference.yaml`` for ``scenario`` into ``directory``; return their paths.

    Parameters
    ----------
    state_readers : int
        Subscribers of ``/joint_states`` the sim waits for before state 0
        (identifier + controller, + recorder, + test node).
    statistics_dir : path, optional
        If given, each node writes its publication counts there at exit.
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = {name: directory / f'{name}.yaml'
             for name in ('puma_sim', 'sernn_ident', 'loq_controller', 'reference')}
    paths['reference'].write_text(yaml.safe_dump({'reference': scenario.reference}))
    params = {
        'puma_sim': sim_parameters(scenario, state_readers),
        'sernn_ident': identifier_parameters(scenario),
        'loq_controller': controller_parameters(scenario, paths['reference'].resolve(),
                                                paths['puma_sim'].resolve()),
    }
    params['sernn_ident']['use_sim_time'] = True
    params['loq_controller']['use_sim_time'] = True
    if statistics_dir is not None:
        for node in params:
            params[node]['statistics_file'] = str(Path(statistics_dir).resolve() / f'{node}.json')
    for node, values in params.items():
        paths[node].write_text(yaml.safe_dump({node: {'ros__parameters': values}}))
    return paths
