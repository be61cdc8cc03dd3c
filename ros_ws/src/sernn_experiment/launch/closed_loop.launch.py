"""The closed loop: ``puma_sim``, ``sernn_ident``, ``loq_controller`` (+ the recorder).

    ros2 launch sernn_experiment closed_loop.launch.py [namespace:=/arm1]
        [scenario:=thesis_7_4_2 | sim_params:=F ident_params:=F controller_params:=F]
        [mode:=lockstep|realtime] [duration:=S] [record:=true bag:=DIR]

Arguments:

``namespace``
    every node and topic of the loop under it (``/arm1/joint_states``, ...);
    ``/diagnostics`` stays absolute, and the loop's sim time is
    ``<namespace>/clock`` so that two simulated arms in one domain do not
    drive each other's clock (``/clock`` without a namespace).
``scenario``
    a scenario name (``config/scenarios``) or YAML path: the three params
    files are written from it (:func:`sernn_experiment.node_params.write_node_params`)
    into ``params_dir`` (default: a new temporary folder), as the runner does;
    otherwise ``sim_params``, ``ident_params``, ``controller_params`` (default:
    the installed ``config/<node>.yaml``). The params files are keyed ``/**``,
    so they apply under any namespace.
``mode``
    the sim's ``mode``: ``lockstep`` (default) or ``realtime``.
``duration``
    the sim's ``duration`` [s] (default: the params file's; 0 runs until stopped).
``record``
    ``true``: also start ``sernn_recorder`` on the loop's topics into ``bag``
    (the sim then waits for it among the /joint_states subscribers). For a
    complete, reproducible bag use ``sernn-experiment run``, which also waits
    until the recorder has matched every publisher.
``exit_with_sim``
    ``true`` (default): the launch ends when the sim has run its duration
    (every sim of the launch, when it is included more than once).
"""

import os
import tempfile
import time

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import (DeclareLaunchArgument, LogInfo, OpaqueFunction,
                            RegisterEventHandler, Shutdown)
from launch.event_handlers import OnProcessExit
from launch_ros.actions import Node

#: Topics of the loop, relative to its namespace (what ``record`` records).
LOOP_TOPICS = ('joint_states', 'puma/ground_truth', 'clock', 'effort_controller/commands',
               'sernn/weights', 'sernn/prediction', 'loq_controller/reference',
               'loq_controller/state_estimate')


def _shipped(package):
    return os.path.join(get_package_share_directory(package), 'config', f'{package}.yaml')


def _namespace(text):
    text = text.strip().rstrip('/')
    return '' if not text else '/' + text.lstrip('/')


def _truthy(text):
    return text.strip().lower() in ('1', 'true', 'yes', 'on')


def _params_files(context, arg):
    """The three params files: from the scenario, else from the arguments."""
    scenario = arg('scenario')
    if not scenario:
        return {'puma_sim': arg('sim_params'), 'sernn_ident': arg('ident_params'),
                'loq_controller': arg('controller_params')}, []
    from sernn_experiment.node_params import write_node_params
    from sernn_experiment.scenario import load_scenario
    loaded = load_scenario(scenario)
    directory = arg('params_dir') or tempfile.mkdtemp(prefix=f'sernn_{loaded.name}_')
    paths = write_node_params(loaded, directory)
    return ({node: str(paths[node]) for node in ('puma_sim', 'sernn_ident', 'loq_controller')},
            [LogInfo(msg=f'scenario {loaded.name!r}: params files in {directory}')])


def _sim_finished(context, running, name):
    """Shut the launch down once the last sim of the launch has finished."""
    running.discard(name)
    if running:
        return [LogInfo(msg=f'{name} finished; waiting for {sorted(running)}')]
    return [Shutdown(reason=f'{name} finished, the last sim of the launch')]


def _loop(context):
    def arg(name):
        return context.launch_configurations.get(name, '')

    ns = _namespace(arg('namespace'))
    files, actions = _params_files(context, arg)
    remappings = [('/clock', f'{ns}/clock')] if ns else []
    record = _truthy(arg('record'))
    sim_overrides = {'mode': arg('mode'), 'min_state_subscribers': 3 if record else 2,
                     'min_truth_subscribers': 1 if record else 0}
    if arg('duration'):
        sim_overrides['duration'] = float(arg('duration'))

    def node(package, executable, params, **kwargs):
        return Node(package=package, executable=executable, namespace=ns or None,
                    parameters=params, remappings=remappings, output='screen',
                    emulate_tty=True, **kwargs)

    sim = node('puma_sim', 'puma_sim', [files['puma_sim'], sim_overrides])
    actions += [
        node('sernn_ident', 'sernn_ident', [files['sernn_ident']]),
        node('loq_controller', 'loq_controller', [files['loq_controller']]),
        sim,
    ]
    if _truthy(arg('exit_with_sim')):
        # shared by every loop of the launch (two_arms.launch.py includes this file twice)
        running = context.get_locals_as_dict().get('sernn_running_sims')
        if running is None:
            running = set()
            context.extend_globals({'sernn_running_sims': running})
        running.add(f'{ns}/puma_sim')
        actions.append(RegisterEventHandler(OnProcessExit(
            target_action=sim, on_exit=[OpaqueFunction(
                function=_sim_finished, args=[running, f'{ns}/puma_sim'])])))
    if record:
        bag = arg('bag') or time.strftime('closed_loop_%Y%m%d_%H%M%S')
        topics = [f'{ns}/{topic}' for topic in LOOP_TOPICS] + ['/diagnostics']
        actions.append(node('sernn_experiment', 'sernn_recorder', [],
                            arguments=['-o', bag, *topics]))
        actions.append(LogInfo(msg=f'recording {len(topics)} topics into {bag}'))
    return actions


def generate_launch_description():
    """The arguments (see the module docstring) and the loop."""
    arguments = [
        ('namespace', '', 'namespace of the loop (e.g. /arm1); empty: the root'),
        ('scenario', '', 'scenario name or YAML path (replaces the three params files)'),
        ('params_dir', '', 'where the scenario\'s params files are written (default: a temp dir)'),
        ('sim_params', _shipped('puma_sim'), 'puma_sim params file'),
        ('ident_params', _shipped('sernn_ident'), 'sernn_ident params file'),
        ('controller_params', _shipped('loq_controller'), 'loq_controller params file'),
        ('mode', 'lockstep', 'the sim\'s timing: lockstep or realtime'),
        ('duration', '', 'the sim\'s duration [s] (default: the params file\'s)'),
        ('record', 'false', 'true: record the loop\'s topics with sernn_recorder'),
        ('bag', '', 'bag folder of record:=true (default: closed_loop_<date>_<time>)'),
        ('exit_with_sim', 'true', 'true: stop everything once the sim has run its duration'),
    ]
    return LaunchDescription([
        *(DeclareLaunchArgument(name, default_value=default, description=description)
          for name, default, description in arguments),
        OpaqueFunction(function=_loop),
    ])
