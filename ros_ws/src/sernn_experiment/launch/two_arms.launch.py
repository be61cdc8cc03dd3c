"""Two closed loops in one ROS domain, in namespaces ``/arm1`` and ``/arm2``.

    ros2 launch sernn_experiment two_arms.launch.py
        [arm1_scenario:=thesis_7_4_2] [arm2_scenario:=thesis_7_4_1] [duration:=S] [mode:=...]

Each loop is ``closed_loop.launch.py`` with its own namespace and params
(a scenario per arm; empty: the installed ``config/<node>.yaml``); their
topics and sim clocks (``/arm1/clock``, ``/arm2/clock``) are separate, and
both publish on ``/diagnostics`` under their node names (``arm1/sernn_ident: ...``).
The launch ends when both sims have run their duration.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource
from launch.substitutions import LaunchConfiguration


def generate_launch_description():
    """``closed_loop.launch.py`` twice, in ``/arm1`` and ``/arm2``."""
    loop = os.path.join(get_package_share_directory('sernn_experiment'), 'launch',
                        'closed_loop.launch.py')
    actions = [
        DeclareLaunchArgument('arm1_scenario', default_value='thesis_7_4_2',
                              description='scenario of /arm1 (empty: the shipped params files)'),
        DeclareLaunchArgument('arm2_scenario', default_value='thesis_7_4_1',
                              description='scenario of /arm2 (empty: the shipped params files)'),
        DeclareLaunchArgument('duration', default_value='',
                              description="the sims' duration [s] (default: the scenarios')"),
        DeclareLaunchArgument('mode', default_value='lockstep',
                              description='lockstep or realtime'),
    ]
    for arm in ('arm1', 'arm2'):
        actions.append(IncludeLaunchDescription(
            PythonLaunchDescriptionSource(loop),
            launch_arguments={'namespace': f'/{arm}',
                              'scenario': LaunchConfiguration(f'{arm}_scenario'),
                              'duration': LaunchConfiguration('duration'),
                              'mode': LaunchConfiguration('mode')}.items()))
    return LaunchDescription(actions)
