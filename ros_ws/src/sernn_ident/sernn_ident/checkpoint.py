"""A cheap checkpoint of a network's state: copy into reused buffers, not a deepcopy.

:meth:`Checkpoint.save` walks the network's attributes (and those of the
objects it holds: layers, estimators, activation) and copies every numpy
array into a buffer kept from the last save (``np.copyto``: no allocation
while the shapes stay), other values by reference (ints, floats, strings,
``None`` and tuples are immutable).  Configuration objects (``cfg``) and a
network's ``_initial_weights`` (set once, then only read) are shared, never
copied.  :meth:`Checkpoint.restore` puts exactly the saved
state back (arrays copied out of the buffers, aliasing kept), so that a
restored network continues bit for bit as the saved one would have: the
result of ``state_dict`` / ``load_state_dict`` without a deep copy per save.
After the first save, a save follows the plan of the last walk (flat lists
of the arrays and values) and only walks again when the structure changed.
"""

import numpy as np

#: Shared, never copied: configurations and the networks' initial weights (set once at
#: construction, only read afterwards: by ``reset``).
_SHARED = ('cfg', '_initial_weights')
_IMMUTABLE = (int, float, bool, str, type(None), np.float64, np.int64)


class Checkpoint:
    """The state of one object graph at the last :meth:`save`."""

    def __init__(self):
        self._objects = {}     # id(obj) -> (obj, {attr: saved value})
        self._buffers = {}     # (id(obj), attr) -> ndarray buffer
        self._plan = None      # [(vars(obj), saved, [(attr, buffer)], [attr])] of the last walk

    def save(self, root):
        """Remember the state of ``root`` (and the objects it holds)."""
        if self._plan is not None and self._refresh():
            return
        self._objects = {}
        self._walk(root, {})
        self._plan = self._make_plan()

    def _make_plan(self):
        """The last walk as flat lists, for :meth:`_refresh`; None if not flat.

        Per object: its ``vars``, the saved values, the array attributes
        ``(attr, buffer, first)`` (``first``: ``(vars, attr)`` of the name an
        aliased array was first seen under, else None) and the other attributes.
        """
        plan, first_seen = [], {}
        for obj, saved in self._objects.values():
            state = vars(obj)
            arrays, others = [], []
            for attr, value in saved.items():
                if (isinstance(value, tuple) and value and all(
                        type(v) is np.ndarray for v in value)) or (
                        isinstance(value, dict) and all(
                            type(v) in _IMMUTABLE or type(v) is np.ndarray
                            for v in value.values())):
                    others.append(attr)                # copied by _refresh
                elif isinstance(value, np.ndarray):
                    first = first_seen.get(id(value))
                    if first is None:
                        first_seen[id(value)] = (state, attr)
                    arrays.append((attr, value, first))
                elif type(value) in _IMMUTABLE or attr in _SHARED or hasattr(value, '__dict__'):
                    others.append(attr)
                else:
                    return None                        # walk each time
            plan.append((state, saved, arrays, others))
        self._unique_arrays = len(first_seen)
        return plan

    def _refresh(self):
        """Save along the last walk's plan, in one pass; False if the state's
        structure differs from it (an attribute added, an array resized or
        re-aliased, ...): the caller then walks afresh, which overwrites what
        this pass had copied so far."""
        ids = set()
        ndarray, immutable, copyto = np.ndarray, _IMMUTABLE, np.copyto
        for state, saved, arrays, others in self._plan:
            if len(state) != len(saved):
                return False
            for attr, buffer, first in arrays:
                value = state.get(attr)
                if type(value) is not ndarray or value.shape != buffer.shape \
                        or value.dtype != buffer.dtype:
                    return False
                if first is None:
                    ids.add(id(value))
                    copyto(buffer, value)
                elif value is not first[0][first[1]]:
                    return False
            for attr in others:
                value, old = state.get(attr), saved[attr]
                if attr in _SHARED:
                    pass
                elif type(old) is tuple:
                    if type(value) is not tuple or len(value) != len(old) or any(
                            type(v) is not ndarray for v in value):
                        return False
                    value = tuple(v.copy() for v in value)
                elif type(old) is dict:
                    if type(value) is not dict or any(
                            type(v) not in immutable and type(v) is not ndarray
                            for v in value.values()):
                        return False
                    value = {k: v.copy() if type(v) is ndarray else v
                             for k, v in value.items()}
                elif not (type(value) in immutable or value is old):
                    return False
                saved[attr] = value
        return len(ids) == self._unique_arrays     # else two names now share an array

    def _walk(self, obj, arrays):
        if id(obj) in self._objects:
            return
        saved = {}
        self._objects[id(obj)] = (obj, saved)
        for attr, value in vars(obj).items():
            if type(value) in _IMMUTABLE or attr in _SHARED:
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
