"""The ``offered_qos_profiles`` channel metadata of a rosbag2 bag (metadata version 9).

:func:`qos_profile_to_dict` turns an rclpy QoS profile (duck-typed: rclpy is
not imported here) into the mapping rosbag2 writes, :func:`offered_qos_yaml`
a list of them into the YAML string stored with each channel.
"""

import yaml

__all__ = ['DEFAULT_OFFERED_QOS', 'INFINITE_DURATION', 'offered_qos_yaml', 'qos_profile_to_dict']

#: rmw's "infinite" duration, as rosbag2 writes it.
INFINITE_DURATION = {'sec': 9223372036, 'nsec': 854775807}
#: What a default rclpy/rclcpp publisher offers, as seen through the graph in
#: Jazzy with Fast DDS (history and depth are not propagated: ``unknown``, 0).
DEFAULT_OFFERED_QOS = {
    'history': 'unknown',
    'depth': 0,
    'reliability': 'reliable',
    'durability': 'volatile',
    'deadline': dict(INFINITE_DURATION),
    'lifespan': dict(INFINITE_DURATION),
    'liveliness': 'automatic',
    'liveliness_lease_duration': dict(INFINITE_DURATION),
    'avoid_ros_namespace_conventions': False,
}


def _duration_to_dict(duration):
    nanoseconds = int(getattr(duration, 'nanoseconds', duration))
    return {'sec': nanoseconds // 1_000_000_000, 'nsec': nanoseconds % 1_000_000_000}


def _policy_name(policy):
    name = getattr(policy, 'name', None)
    return name.lower() if name else str(policy).lower()


def qos_profile_to_dict(profile):
    """A QoS profile as rosbag2 (metadata version 9) writes it.

    Parameters
    ----------
    profile : rclpy.qos.QoSProfile or mapping
        An rclpy QoS profile (duck-typed, rclpy is not imported here), for
        example ``TopicEndpointInfo.qos_profile``; a mapping is returned as a
        copy, completed with :data:`DEFAULT_OFFERED_QOS` values.

    Returns
    -------
    dict
        Keys ``history``, ``depth``, ``reliability``, ``durability``,
        ``deadline``, ``lifespan``, ``liveliness``,
        ``liveliness_lease_duration`` (``{sec, nsec}``) and
        ``avoid_ros_namespace_conventions``.
    """
    if isinstance(profile, dict):
        return {**DEFAULT_OFFERED_QOS, **profile}
    return {
        'history': _policy_name(profile.history),
        'depth': int(profile.depth),
        'reliability': _policy_name(profile.reliability),
        'durability': _policy_name(profile.durability),
        'deadline': _duration_to_dict(profile.deadline),
        'lifespan': _duration_to_dict(profile.lifespan),
        'liveliness': _policy_name(profile.liveliness),
        'liveliness_lease_duration': _duration_to_dict(profile.liveliness_lease_duration),
        'avoid_ros_namespace_conventions': bool(profile.avoid_ros_namespace_conventions),
    }


def offered_qos_yaml(profiles):
    """The ``offered_qos_profiles`` channel metadata string (a YAML sequence).

    Parameters
    ----------
    profiles : sequence of dict or rclpy.qos.QoSProfile

    Returns
    -------
    str
        Block-style YAML without a trailing newline, as yaml-cpp dumps it.
    """
    dicts = [qos_profile_to_dict(p) for p in profiles]
    return yaml.safe_dump(dicts, sort_keys=False, default_flow_style=False).strip()
