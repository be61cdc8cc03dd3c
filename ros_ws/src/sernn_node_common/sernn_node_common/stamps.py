"""Header stamps as integer nanoseconds (exact: no float rounding of k Ts)."""

NS_PER_S = 1_000_000_000


def stamp_to_ns(stamp):
    """``builtin_interfaces/Time`` -> integer nanoseconds."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def ns_to_stamp(t_ns):
    """Integer nanoseconds -> ``builtin_interfaces/Time``."""
    from builtin_interfaces.msg import Time
    sec, nanosec = divmod(int(t_ns), NS_PER_S)
    return Time(sec=sec, nanosec=nanosec)


def sample_stamp_ns(k, sample_time):
    """Stamp of sample k, ``k * round(Ts * 1e9)`` ns (the simulator's clock)."""
    return k * int(round(sample_time * 1e9))


def source_time_ns(info, default_ns):
    """The publication time of a received message [ns, the publisher's system clock].

    ``info`` is the message info rclpy hands a two-argument subscription
    callback (``source_timestamp``); ``default_ns`` where it has none (0).
    Used to judge whether a stream has been quiet (:class:`StampOrder`): a
    backlog in the receiving node is not a quiet source.
    """
    stamp = (info or {}).get('source_timestamp', 0) if isinstance(info, dict) else 0
    return int(stamp) if stamp else int(default_ns)
