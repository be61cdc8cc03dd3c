"""The ``/effort_controller/commands`` message: torques u(k), the sample they answer, the sender.

Still a plain ros2_control forward command: ``data`` is exactly the n joint
torques [N m] in joint order, ``layout.data_offset`` = 0, so a
``forward_command_controller`` reads it as is.  The lockstep protocol adds
labels to ``layout.dim`` (a forward controller ignores the layout)::

    dim[0].label = 'torque'                   size = stride = n
    dim[1].label = 'stamp_ns=<int>'           size = stride = 0
                   the header stamp of the /joint_states sample k answered,
                   written with 20 digits (leading zeros): every command of
                   a run has the same layout, so its CDR alignment padding
                   falls on the same bytes (the serializer does not clear
                   padding; with a growing label equal runs gave unequal
                   bytes)
    dim[2].label = 'source=<text>'            size = stride = 0
                   the sender: its fully qualified node name (ROS node
                   names are unique in a graph; a restarted controller
                   keeps its name, so equal runs give equal bytes)

A command without the stamp label is *unstamped*: the simulator does not
step on it (see ``puma_sim.node``).
"""

import array

from std_msgs.msg import Float64MultiArray, MultiArrayDimension

STAMP_PREFIX = 'stamp_ns='
SOURCE_PREFIX = 'source='


def encode_command(torques, stamp_ns, source):
    """The command answering the state stamped ``stamp_ns``, sent by ``source``."""
    # array('d'): the message takes it as it is (a list is type-checked value by value)
    data = array.array('d', [float(x) for x in torques])
    msg = Float64MultiArray(data=data)
    msg.layout.dim = [
        MultiArrayDimension(label='torque', size=len(data), stride=len(data)),
        MultiArrayDimension(label=f'{STAMP_PREFIX}{int(stamp_ns):020d}', size=0,
                            stride=0),
        MultiArrayDimension(label=f'{SOURCE_PREFIX}{source}', size=0, stride=0)]
    return msg


def command_header(msg):
    """``(stamp_ns or None, source or None)`` of a command; None where a label is
    missing or does not parse (also for any data_offset but 0)."""
    stamp = source = None
    if msg.layout.data_offset != 0:
        return None, None
    for dim in msg.layout.dim:
        label = dim.label
        if label.startswith(STAMP_PREFIX) and stamp is None:
            text = label[len(STAMP_PREFIX):]
            if text.isdigit() and len(text) <= 20:
                stamp = int(text)
        elif label.startswith(SOURCE_PREFIX) and source is None:
            source = label[len(SOURCE_PREFIX):] or None
    return stamp, source
