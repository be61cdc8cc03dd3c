"""Which closed loop of a bag to read: the loop's namespace, given or detected.

A loop recorded under a namespace has its topics there
(``/arm1/joint_states``, ``/arm1/puma/ground_truth``, ``/arm1/clock``, ...;
``closed_loop.launch.py``); a loop in the root namespace has
``/joint_states``, .... A loop is recognised by its ``puma/ground_truth``
topic. ``/diagnostics`` is absolute in every namespace and belongs to no loop.

Namespaces are written ``/`` (the root) or ``/a/b`` (no trailing slash).
"""

__all__ = ['ANCHOR', 'LOOP_TOPICS', 'choose_namespace', 'loop_namespaces', 'loop_topic',
           'normalize_namespace', 'relative_name']

#: The topics of one loop, relative to its namespace.
LOOP_TOPICS = ('joint_states', 'puma/ground_truth', 'clock', 'effort_controller/commands',
               'sernn/weights', 'sernn/prediction', 'loq_controller/reference',
               'loq_controller/state_estimate')

#: The topic whose presence makes a namespace a loop of the bag.
ANCHOR = 'puma/ground_truth'


def normalize_namespace(namespace, option='--namespace'):
    """``'arm1'``, ``'/arm1/'`` -> ``'/arm1'``; ``''``, ``'/'`` -> ``'/'``.

    Raises ``ValueError`` for a name ROS does not allow (empty parts, characters
    other than letters, digits and ``_``, a part starting with a digit).
    """
    parts = [p for p in str(namespace).strip().split('/')]
    inner = parts[1:-1] if len(parts) > 2 else []
    parts = [p for p in parts if p]
    if any(not p for p in inner) or any(
            not (p.replace('_', 'a').isalnum() and p.isascii()) or p[0].isdigit()
            for p in parts):
        raise ValueError(f'{option} {namespace!r} is not allowed; expected a ROS '
                         'namespace such as /arm1 (or / for the root)')
    return '/' + '/'.join(parts)


def loop_topic(namespace, relative):
    """The absolute name of loop topic ``relative`` under ``namespace``."""
    namespace = normalize_namespace(namespace)
    return f'/{relative}' if namespace == '/' else f'{namespace}/{relative}'


def relative_name(topic, namespace):
    """``topic`` relative to ``namespace`` if it is one of the loop's topics there, else None."""
    for relative in LOOP_TOPICS:
        if topic == loop_topic(namespace, relative):
            return relative
    return None


def loop_namespaces(topics):
    """Sorted namespaces of the loops among ``topics`` (names of a bag's topics)."""
    suffix = '/' + ANCHOR
    return sorted(normalize_namespace(t[:-len(suffix)]) for t in topics
                  if t == suffix or t.endswith(suffix))


def choose_namespace(topics, namespace=None, bag=''):
    """The namespace of the loop to read, and whether it was detected.

    Parameters
    ----------
    topics : iterable of str
        The bag's topics.
    namespace : str, optional
        Given by the user (``--namespace``); must be a loop of the bag.
    bag : str, optional
        Named in the error messages.

    Returns
    -------
    (str, bool)
        The namespace, and True where a namespace other than the root was
        detected (no ``namespace`` given).
        With no loop in the bag and none given: ``('/', False)``, so that the
        caller's "no /puma/ground_truth" error applies.

    Raises
    ------
    ValueError
        ``namespace`` is not a loop of the bag, or none is given and the bag
        holds several loops (the message lists them).
    """
    found = loop_namespaces(topics)
    listed = ', '.join(found)
    if namespace is not None:
        namespace = normalize_namespace(namespace)
        if namespace not in found:
            raise ValueError(f'--namespace {namespace}: no loop there in the bag {bag} (no '
                             f'{loop_topic(namespace, ANCHOR)}); expected one of '
                             f'{listed or "(none: the bag has no loop)"}')
        return namespace, False
    if len(found) > 1:
        raise ValueError(f'{bag}: holds the loops of several namespaces ({listed}); choose '
                         'one with --namespace NS')
    if not found:
        return '/', False
    return found[0], found[0] != '/'
