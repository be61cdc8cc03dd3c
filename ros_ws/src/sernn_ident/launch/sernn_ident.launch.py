"""``sernn_ident`` alone, under a namespace if given::

    ros2 launch sernn_ident sernn_ident.launch.py [namespace:=/arm1] [params_file:=F] [clock:=T]

Topics follow the namespace (``/diagnostics`` stays absolute); the params
file (default: the installed ``config/sernn_ident.yaml``, keyed ``/**``) applies
under any namespace. ``clock`` names the sim-time topic (default ``/clock``).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    """The node with its params file, in ``namespace``."""
    shipped = os.path.join(get_package_share_directory('sernn_ident'), 'config',
                           'sernn_ident.yaml')
    return LaunchDescription([
        DeclareLaunchArgument('namespace', default_value='', description='namespace of the node'),
        DeclareLaunchArgument('params_file', default_value=shipped, description='params file'),
        DeclareLaunchArgument('clock', default_value='/clock', description='sim-time topic'),
        Node(package='sernn_ident', executable='sernn_ident',
             namespace=LaunchConfiguration('namespace'),
             parameters=[LaunchConfiguration('params_file')],
             remappings=[('/clock', LaunchConfiguration('clock'))], output='screen'),
    ])
