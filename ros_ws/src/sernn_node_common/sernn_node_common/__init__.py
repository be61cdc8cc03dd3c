"""What the four sernn_ros packages share (no numerics of their own).

* :mod:`.weight_snapshot`: the ``/sernn/weights`` message layout (encode, decode);
* :mod:`.parameter_table`: one parameter table per node or config: type,
  description, range or choices, run-time changeability, validation (plain
  Python/numpy, also used by the numerical cores' configs);
* :mod:`.ros_parameters`: that table declared on an rclpy node (descriptors,
  start-up and on-set validation, undeclared names);
* :mod:`.lifecycle`: spin and shutdown, exit code 2 on a bad parameter,
  publication counters;
* :mod:`.stamps`: ``builtin_interfaces/Time`` <-> integer nanoseconds.
"""
