"""A cheap checkpoint of a network's state: copy into reused buffers, not a deepcopy.

:meth:`Checkpoint.save` walks the network's attributes (and those of the
objects it holds: layers, estimators, activation) and copies every numpy
array into a buffer kept from the last save (``np.copyto``: no allocation
while the shapes stay), other values by reference (ints, floats, strings,
``None`` and tuples are immutable).  Configuration objects (``cfg``) are
shared, never copied.  :meth:`Checkpoint.restore` puts exactly the saved
state back (arrays copied out of the buffers, aliasing kept), so that a
restored network continues bit for bit as the saved one would have; same
result as :meth:`state_dict` / :meth:`load_state_dict`, at a fraction of the
cost (``sernn-bench`` measures the step).
"""

import numpy as np

_SHARED = ('cfg',)


class Checkpoint:
    """The state of one object graph at the last :meth:`save`."""

    def __init__(self):
        self._objects = {}     # id(obj) -> (obj, {attr: saved value})
        self._buffers = {}     # (id(obj), attr) -> ndarray buffer

    def save(self, root):
        """Remember the state of ``root`` (and the objects it holds)."""
        self._objects = {}
        self._walk(root, {})

    def _walk(self, obj, arrays):
        if id(obj) in self._objects:
            return
        saved = {}
        self._objects[id(obj)] = (obj, saved)
        for attr, value in vars(obj).items():
            if attr in _SHARED:
                saved[attr] = value
            elif isinstance(value, np.ndarray):
                saved[attr] = self._copy(obj, attr, value, arrays)
            elif isinstance(value, dict):
                saved[attr] = {k: v.copy() if isinstance(v, np.ndarray) else v
                               for k, v in value.items()}
            elif isinstance(value, tuple):
                saved[attr] = tuple(v.copy() if isinstance(v, np.ndarray) else v
                                    for v in value)
            elif hasattr(value, '__dict__') and not isinstance(value, type):
                saved[attr] = value
                self._walk(value, arrays)
            else:
                saved[attr] = value

    def _copy(self, obj, attr, value, arrays):
        if id(value) in arrays:                  # the same array under two names
            return arrays[id(value)]
        key = (id(obj), attr)
        buffer = self._buffers.get(key)
        if buffer is None or buffer.shape != value.shape or buffer.dtype != value.dtype:
            buffer = self._buffers[key] = value.copy()
        else:
            np.copyto(buffer, value)
        arrays[id(value)] = buffer
        return buffer

    def restore(self):
        """Put the saved state back into the objects it was taken from."""
        copies = {}
        for obj, saved in self._objects.values():
            for attr in [a for a in vars(obj) if a not in saved]:
                delattr(obj, attr)               # created after the save
            for attr, value in saved.items():
                if isinstance(value, np.ndarray):
                    if id(value) not in copies:
                        copies[id(value)] = value.copy()
                    value = copies[id(value)]
                elif isinstance(value, dict):
                    value = {k: v.copy() if isinstance(v, np.ndarray) else v
                             for k, v in value.items()}
                elif isinstance(value, tuple):
                    value = tuple(v.copy() if isinstance(v, np.ndarray) else v for v in value)
                setattr(obj, attr, value)
