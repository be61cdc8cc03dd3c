"""Fixed-base serial arms from a URDF (Pinocchio's parser), and the built-in arms' limits.

An arm is described by :class:`ArmDescription`: the unloaded Pinocchio model,
joint names, effort / velocity / position limits, viscous damping and
Coulomb friction (URDF ``<limit>`` and ``<dynamics damping friction>``), and
where the payload sits.  Rules for a URDF:

* fixed base (no root joint); the gravity is Pinocchio's (9.81 m/s^2 along -z);
* every joint that is not revolute (prismatic fingers, as the Panda's) or is
  named in ``locked_joints`` is locked at its neutral position clipped into
  its limits (:func:`pinocchio.buildReducedModel`); the joints left must form
  one serial chain of one-degree-of-freedom joints, else ValueError;
* a ``continuous`` joint is simulated as a revolute one without position
  limits (``inf``; Pinocchio would give it nq = 2, cos and sin), its effort and
  velocity limits as the URDF gives them;
* the payload is a point mass at the origin of ``payload_link``; by default the
  link fixed to the last joint by the URDF's fixed joints (not locked ones)
  whose origin is farthest from the joint's (the flange or tool frame:
  ``tool0`` of a UR, ``panda_hand_tcp``).

Robots by name (``arm_model: ur5``, ``panda``, ...): the URDFs of the
``example-robot-data`` wheel (optional, ``requirements/arms.txt``), found with
:func:`example_robot_urdf`.
"""

from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin

#: Robots of ``example-robot-data`` by name: URDF path under its ``robots`` folder.
EXAMPLE_ROBOTS = {
    'ur3': 'ur_description/urdf/ur3_robot.urdf',
    'ur5': 'ur_description/urdf/ur5_robot.urdf',
    'ur10': 'ur_description/urdf/ur10_robot.urdf',
    'panda': 'panda_description/urdf/panda.urdf',
    'xarm7': 'xarm_description/urdf/xarm7.urdf',
    'z1': 'z1_description/urdf/z1.urdf',
    'kinova': 'kinova_description/robots/kinova.urdf',
}

#: Joints of an example robot locked besides its non-revolute ones (revolute grippers).
EXAMPLE_LOCKED = {'z1': ('jointGripper',)}

#: Rated payloads [kg] from the makers' data sheets (not in a URDF); the
#: thesis's 2.3 kg (7.4.2) for the PUMAs.
RATED_PAYLOAD = {'puma3': 2.3, 'puma600': 2.3, 'ur3': 3.0, 'ur5': 5.0, 'ur10': 10.0,
                 'panda': 3.0, 'xarm7': 3.5, 'z1': 2.0, 'kinova': 2.6}


def example_robot_urdf(name):
    """Path of robot ``name``'s URDF in the installed ``example-robot-data`` wheel.

    Raises
    ------
    LookupError
        ``name`` unknown, or the wheel not installed (``pip install -r
        requirements/arms.txt``).
    """
    if name not in EXAMPLE_ROBOTS:
        raise LookupError(f"arm_model '{name}': not one of {sorted(EXAMPLE_ROBOTS)}")
    try:
        dist = metadata.distribution('example-robot-data')
    except metadata.PackageNotFoundError:
        raise LookupError(f"arm_model '{name}' needs the example-robot-data wheel: "
                          'pip install -r requirements/arms.txt') from None
    path = Path(dist.locate_file('cmeel.prefix/share/example-robot-data/robots')) / \
        EXAMPLE_ROBOTS[name]
    if not path.is_file():
        raise LookupError(f"arm_model '{name}': {path} not found in example-robot-data "
                          f'{dist.version}')
    return path


def example_robots_installed():
    """True if the ``example-robot-data`` wheel is installed."""
    try:
        metadata.distribution('example-robot-data')
    except metadata.PackageNotFoundError:
        return False
    return True


@dataclass(frozen=True, eq=False)
class ArmDescription:
    """What the simulator needs to know of an arm (arrays of shape (n,)).

    ``model`` is the unloaded Pinocchio model (copy it before changing
    inertias: :meth:`fresh_model`); ``payload_joint`` the joint id whose body
    carries the payload, at ``payload_placement`` (SE3 in that joint's frame).
    Limits the source does not give are ``inf``.
    """

    name: str
    model: object
    joint_names: tuple
    effort_limit: np.ndarray
    velocity_limit: np.ndarray
    lower_position_limit: np.ndarray
    upper_position_limit: np.ndarray
    damping: np.ndarray
    friction: np.ndarray
    payload_joint: int
    payload_placement: object

    @property
    def n(self):
        """Number of joints."""
        return len(self.joint_names)

    def fresh_model(self):
        """A copy of the unloaded model (its inertias may be changed)."""
        return self.model.copy()


def _lock_configuration(model, joint_ids):
    q = pin.neutral(model)
    for jid in joint_ids:
        j = model.joints[jid]
        lo = model.lowerPositionLimit[j.idx_q:j.idx_q + j.nq]
        hi = model.upperPositionLimit[j.idx_q:j.idx_q + j.nq]
        q[j.idx_q:j.idx_q + j.nq] = np.clip(q[j.idx_q:j.idx_q + j.nq], lo, hi)
    return q


def _payload_frame(model, payload_link, candidates):
    last = model.njoints - 1
    if payload_link:
        if not model.existFrame(payload_link):
            raise ValueError(f"payload_link '{payload_link}': no such link in the URDF")
        frame = model.frames[model.getFrameId(payload_link)]
        if frame.parentJoint != last:
            raise ValueError(f"payload_link '{payload_link}' is not rigidly attached to the "
                             f"last joint '{model.names[last]}'")
        return frame
    bodies = [f for f in model.frames if f.type == pin.FrameType.BODY and f.name in candidates]
    return max(bodies, key=lambda f: np.linalg.norm(f.placement.translation))


#: Position limit written for a continuous joint (urdfdom reads no 'inf'); read back as inf.
_NO_LIMIT = 1e300


def _continuous_as_revolute(urdf_xml):
    """The URDF with each ``continuous`` joint made ``revolute`` with limits +-_NO_LIMIT."""
    try:
        root = ElementTree.fromstring(urdf_xml)
    except ElementTree.ParseError:
        return urdf_xml                         # Pinocchio's parser reports it
    changed = False
    for joint in root.iter('joint'):
        if joint.get('type') == 'continuous':
            limit = joint.find('limit')
            if limit is None:
                limit = ElementTree.SubElement(joint, 'limit', effort='0', velocity='0')
            joint.set('type', 'revolute')
            limit.set('lower', repr(-_NO_LIMIT))
            limit.set('upper', repr(_NO_LIMIT))
            changed = True
    return ElementTree.tostring(root, encoding='unicode') if changed else urdf_xml


def _unlimited(limits):
    limits = np.array(limits, dtype=float)
    written = np.abs(limits) >= _NO_LIMIT
    limits[written] = np.copysign(np.inf, limits[written])
    return limits


def load_urdf_arm(urdf_xml, name='urdf', locked_joints=(), payload_link=''):
    """An :class:`ArmDescription` from URDF XML.

    Parameters
    ----------
    urdf_xml : str
        The URDF document (the ``robot_description`` parameter's content).
    name : str
    locked_joints : sequence of str
        Joints to lock besides the non-revolute ones.
    payload_link : str
        Link carrying the payload at its origin ('' = the flange, see module docstring).

    Raises
    ------
    ValueError
        unparsable URDF, unknown joint names, or not a serial chain of 1-dof joints.
    """
    try:
        full = pin.buildModelFromXML(_continuous_as_revolute(urdf_xml))
    except (RuntimeError, ValueError) as error:
        raise ValueError(f'robot_description: not a URDF Pinocchio can read ({error})') from None
    unknown = sorted(set(locked_joints) - set(full.names))
    if unknown:
        raise ValueError(f'locked_joints: no such joint(s) {unknown} in the URDF')
    lock = [jid for jid in range(1, full.njoints)
            if full.names[jid] in locked_joints
            or not full.joints[jid].shortname().startswith(('JointModelR', 'JointModelRevolute'))]
    kept = [jid for jid in range(1, full.njoints) if jid not in lock]
    # links fixed to the last kept joint by the URDF's own fixed joints (not locked ones)
    candidates = {f.name for f in full.frames
                  if f.type == pin.FrameType.BODY and kept and f.parentJoint == kept[-1]}
    model = pin.buildReducedModel(full, lock, _lock_configuration(full, lock)) if lock else full
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        if joint.nq != 1 or joint.nv != 1:
            raise ValueError(f"joint '{model.names[jid]}' ({joint.shortname()}) has nq = "
                             f'{joint.nq}: only 1-dof revolute joints are simulated')
        if model.parents[jid] != jid - 1:
            raise ValueError(f"joint '{model.names[jid]}' is not the child of joint "
                             f"'{model.names[jid - 1]}': not a serial chain (lock a branch "
                             'with locked_joints)')
    if model.nv == 0:
        raise ValueError('robot_description: no revolute joint left to simulate')
    frame = _payload_frame(model, payload_link, candidates)
    model.name = name
    return ArmDescription(
        name=name, model=model, joint_names=tuple(model.names[1:]),
        effort_limit=np.array(model.effortLimit, dtype=float),
        velocity_limit=np.array(model.velocityLimit, dtype=float),
        lower_position_limit=_unlimited(model.lowerPositionLimit),
        upper_position_limit=_unlimited(model.upperPositionLimit),
        damping=np.array(model.damping, dtype=float),
        friction=np.array(model.friction, dtype=float),
        payload_joint=model.njoints - 1, payload_placement=pin.SE3(frame.placement))
