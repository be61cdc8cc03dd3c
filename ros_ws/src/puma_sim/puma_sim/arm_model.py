"""Pinocchio model of the 3-joint arm of Appendix A, and the model wrapper.

Kinematic chain (thesis convention, eq. 2.2):
``A_{i-1}^i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``.  Pinocchio joint i is a
revolute-Z joint whose frame is DH frame i-1 turned by q_i; the rest of
``A_{i-1}^i`` (``Tz(d_i) Tx(a_i) Rx(alpha_i)``) is the placement of link frame
i in joint frame i (``jMl``), which is also the placement of joint i+1.

The 3-joint closed form of Appendix A is reproduced by the DH rows

    joint  alpha  d    a
    1      -90    0    0
    2      0      d2   a2
    3      0      d3   a3

(derived from the listing's D and G: the d2, d3 offsets are along the
parallel axes of joints 2 and 3, and joint 3's axis is parallel to joint 2's;
chapter 2's alpha3 = 90 belongs to the wrist frame of the six-joint arm).
Link inertias are the listing's diagonal pseudo-inertias ``J_i`` *about the
origin of link frame i*, with centres of mass at (0,0,0), (r2x,0,0),
(r3x,0,0); the payload is a point mass at the origin of link frame 3 (the
listing adds it to the bare ``m3`` only).  Gravity is ``-GR`` along z0.

Inertia convention: :func:`inertia_from_pseudo_inertia` turns
``(m, c, Sigma = int r r' dm)`` about the link-frame origin into Pinocchio's
``Inertia(m, c, I_c)`` with ``I_c`` about the centre of mass.
"""

import functools
from pathlib import Path

import numpy as np
import pinocchio as pin

from .arm_parameters import APPENDIX_A


def dh_placement(alpha, d, a):
    """SE3 ``Tz(d) Tx(a) Rx(alpha)`` (the q-independent part of eq. 2.2)."""
    ca, sa = np.cos(alpha), np.sin(alpha)
    rotation = np.array([[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]])
    return pin.SE3(rotation, np.array([a, 0.0, d]))


def inertia_from_pseudo_inertia(mass, com, second_moments):
    """Spatial inertia from a diagonal pseudo-inertia about the frame origin.

    Parameters
    ----------
    mass : float
        Link mass m [kg].
    com : array_like, shape (3,)
        Centre of mass c in the link frame [m].
    second_moments : array_like, shape (3,)
        ``(Jxx, Jyy, Jzz) = (int x^2 dm, int y^2 dm, int z^2 dm)`` about the
        link-frame origin [kg m^2] (section 2.6.2; products of inertia zero).

    Returns
    -------
    pinocchio.Inertia
        With rotational inertia about the centre of mass.
    """
    com = np.asarray(com, dtype=float)
    sigma = np.diag(np.asarray(second_moments, dtype=float))
    # rotational inertia about the origin: I_o = tr(Sigma) 1 - Sigma
    inertia_origin = np.trace(sigma) * np.eye(3) - sigma
    # parallel-axis theorem: I_c = I_o - m (|c|^2 1 - c c')
    inertia_com = inertia_origin - mass * (com @ com * np.eye(3) - np.outer(com, com))
    return pin.Inertia(mass, com, inertia_com)


def build_chain(dh_rows, link_inertias, gravity, joint_names, name):
    """A serial chain of revolute-Z joints in the thesis DH convention.

    Parameters
    ----------
    dh_rows : sequence of (alpha [rad], d [m], a [m])
    link_inertias : sequence of pinocchio.Inertia
        Inertia of link i expressed in DH link frame i.
    gravity : float
        g [m/s^2], acting along -z0.
    joint_names : sequence of str
    name : str

    Returns
    -------
    pinocchio.Model
    """
    model = pin.Model()
    model.name = name
    parent = 0
    placement = pin.SE3.Identity()          # joint i frame in joint i-1 frame
    for (alpha, d, a), inertia, joint_name in zip(dh_rows, link_inertias, joint_names):
        joint_id = model.addJoint(parent, pin.JointModelRZ(), placement, joint_name)
        jMl = dh_placement(alpha, d, a)     # link frame i in joint frame i
        model.appendBodyToJoint(joint_id, jMl.act(inertia), pin.SE3.Identity())
        parent, placement = joint_id, jMl
    model.gravity = pin.Motion(np.array([0.0, 0.0, -gravity]), np.zeros(3))
    return model


def appendix_a_link_inertias(params=APPENDIX_A):
    """Link inertias (link frames) of the listing, unloaded; list of 3 pinocchio.Inertia."""
    coms = ((0.0, 0.0, 0.0), (params.r2x, 0.0, 0.0), (params.r3x, 0.0, 0.0))
    masses = (params.m1, params.m2, params.m3)
    return [inertia_from_pseudo_inertia(m, c, params.pseudo_inertia(i + 1))
            for i, (m, c) in enumerate(zip(masses, coms))]


def appendix_a_dh(params=APPENDIX_A):
    """DH rows (alpha, d, a) that reproduce the Appendix A closed form."""
    return ((-np.pi / 2, 0.0, 0.0), (0.0, params.d2, params.a2), (0.0, params.d3, params.a3))


def build_arm_model(payload=0.0, params=APPENDIX_A):
    """Pinocchio model of the 3-joint arm of Appendix A.

    Parameters
    ----------
    payload : float
        Payload mass [kg], a point mass at the origin of link frame 3.
    params : AppendixAParameters

    Returns
    -------
    pinocchio.Model
        nq = nv = 3; CRBA and generalized gravity equal the closed form
        (:mod:`puma_sim.closed_form`).
    """
    inertias = appendix_a_link_inertias(params)
    inertias[2] = inertias[2] + pin.Inertia(payload, np.zeros(3), np.zeros((3, 3)))
    names = [f'joint_{i + 1}' for i in range(3)]
    return build_chain(appendix_a_dh(params), inertias, params.gravity, names, 'puma3_appendix_a')


class ArmModel:
    """A Pinocchio arm model with a switchable payload: the oracle interface.

    Parameters
    ----------
    model : pinocchio.Model
        Unloaded model.
    payload_joint : int
        Joint id whose body carries the payload.
    payload_placement : pinocchio.SE3
        Payload point in that joint's frame.
    payload : float
        Initial payload mass [kg].

    Notes
    -----
    ``data`` is created once; every method returns fresh arrays (copies).
    """

    def __init__(self, model, payload_joint, payload_placement, payload=0.0):
        self.model = model
        self.data = model.createData()
        self._payload_joint = payload_joint
        self._payload_placement = payload_placement
        self._unloaded = pin.Inertia(model.inertias[payload_joint])
        self._payload = None
        self.set_payload(payload)

    @property
    def nv(self):
        """Number of joints."""
        return self.model.nv

    @property
    def joint_names(self):
        """Joint names in q order, list of str."""
        return list(self.model.names)[1:]

    @property
    def payload(self):
        """Current payload mass [kg]."""
        return self._payload

    def set_payload(self, mass):
        """Set the payload point mass [kg] (0 removes it)."""
        mass = float(mass)
        if mass == self._payload:
            return
        point = pin.Inertia(mass, np.zeros(3), np.zeros((3, 3)))
        self.model.inertias[self._payload_joint] = (
            self._unloaded + self._payload_placement.act(point))
        self._payload = mass

    def inertia(self, q):
        """Joint-space inertia D(q) (CRBA, symmetrised), shape (n, n) [kg m^2]."""
        M = pin.crba(self.model, self.data, np.asarray(q, dtype=float))
        return np.triu(M) + np.triu(M, 1).T

    def nonlinear_effects(self, q, v):
        """C(q, v) + G(q), shape (n,) [N m]."""
        return pin.nonLinearEffects(self.model, self.data, np.asarray(q, float),
                                    np.asarray(v, float)).copy()

    def gravity(self, q):
        """G(q), shape (n,) [N m]."""
        return pin.computeGeneralizedGravity(self.model, self.data,
                                             np.asarray(q, float)).copy()

    def coriolis(self, q, v):
        """C(q, v) = nonlinear effects - gravity, shape (n,) [N m]."""
        return self.nonlinear_effects(q, v) - self.gravity(q)

    def forward_dynamics(self, q, v, tau):
        """Joint acceleration a = D^-1 (tau - C - G) (eq. 2.44, ABA), shape (n,) [rad/s^2]."""
        return pin.aba(self.model, self.data, q, v, tau).copy()

    def energy(self, q, v):
        """Total mechanical energy, kinetic + potential [J] (zero: q at the frame origins)."""
        kinetic = pin.computeKineticEnergy(self.model, self.data, q, v)
        potential = pin.computePotentialEnergy(self.model, self.data, q)
        return kinetic + potential


#: Arms built into the simulator (no URDF needed).
BUILT_IN_ARMS = ('puma3', 'puma600')


def built_in_arm(name):
    """:class:`~puma_sim.urdf_arm.ArmDescription` of a built-in arm.

    Effort limits: the PUMA 560 peak torques (:data:`DEFAULT_EFFORT_LIMIT`,
    not thesis values); position limits +-pi, nominal (the thesis gives none;
    as config/arms/puma3.urdf); no velocity limits (inf); no friction.
    """
    from .arm_parameters import DEFAULT_EFFORT_LIMIT
    from .urdf_arm import ArmDescription
    if name == 'puma3':
        model = build_arm_model(0.0)
        joint_id, lMp = 3, dh_placement(*appendix_a_dh()[2])
    elif name == 'puma600':
        from .puma600 import build_puma600_model, PAYLOAD_JOINT, payload_placement
        model = build_puma600_model(0.0)
        joint_id, lMp = PAYLOAD_JOINT, payload_placement()
    else:
        raise ValueError(f"arm_model: '{name}' is not one of {list(BUILT_IN_ARMS)}")
    n = model.nv
    inf = np.full(n, np.inf)
    return ArmDescription(
        name=name, model=model, joint_names=tuple(model.names[1:]),
        effort_limit=np.array(DEFAULT_EFFORT_LIMIT[:n], dtype=float), velocity_limit=inf,
        lower_position_limit=np.full(n, -np.pi), upper_position_limit=np.full(n, np.pi),
        damping=np.zeros(n),
        friction=np.zeros(n), payload_joint=joint_id, payload_placement=lMp)


@functools.lru_cache(maxsize=16)
def describe_arm(arm_model='puma3', robot_description='', urdf_path='', locked_joints=(),
                 payload_link=''):
    """The :class:`~puma_sim.urdf_arm.ArmDescription` an arm's parameters name.

    Parameters
    ----------
    arm_model : str
        'puma3' or 'puma600' (built in); 'urdf' = the URDF of
        ``robot_description`` (XML) or else ``urdf_path`` (file); or a robot
        of ``example-robot-data`` by name (:data:`puma_sim.urdf_arm.EXAMPLE_ROBOTS`).
    locked_joints, payload_link
        See :func:`puma_sim.urdf_arm.load_urdf_arm` (URDF arms only).

    Raises
    ------
    ValueError
        unknown arm, missing or unreadable URDF, robot package not installed.
    """
    from .urdf_arm import EXAMPLE_LOCKED, EXAMPLE_ROBOTS, example_robot_urdf, load_urdf_arm
    if arm_model in BUILT_IN_ARMS:
        return built_in_arm(arm_model)
    if arm_model == 'urdf':
        if robot_description:
            xml, name = robot_description, 'robot_description'
        elif urdf_path:
            try:
                xml, name = Path(urdf_path).read_text(), Path(urdf_path).stem
            except OSError as error:
                raise ValueError(f"urdf_path '{urdf_path}': cannot read it ({error})") from None
        else:
            raise ValueError("arm_model 'urdf' needs robot_description (URDF XML) or urdf_path")
    elif arm_model in EXAMPLE_ROBOTS:
        try:
            xml, name = example_robot_urdf(arm_model).read_text(), arm_model
            locked_joints = (*locked_joints, *EXAMPLE_LOCKED.get(arm_model, ()))
        except LookupError as error:
            raise ValueError(str(error)) from None
    else:
        raise ValueError(f"arm_model: '{arm_model}' is not one of "
                         f"{[*BUILT_IN_ARMS, 'urdf', *EXAMPLE_ROBOTS]}")
    return load_urdf_arm(xml, name, tuple(locked_joints), payload_link)


describe_arm.__doc__ += '''
    Cached (arguments hashable: ``locked_joints`` a tuple); the description is
    shared, so copy its model (``fresh_model``) before changing it.
'''


def make_arm(name='puma3', payload=0.0, description=None):
    """Factory: an :class:`ArmModel` by name, or of ``description``.

    Parameters
    ----------
    name : str
        'puma3': Appendix A (payload at link frame 3 origin); 'puma600': the
        six-joint arm of chapter 2 (payload at link frame 6 origin); a robot
        of ``example-robot-data`` (:func:`describe_arm`).
    description : puma_sim.urdf_arm.ArmDescription, optional
        Used instead of ``name`` (a URDF arm).
    """
    arm = description if description is not None else describe_arm(name)
    return ArmModel(arm.fresh_model(), arm.payload_joint, arm.payload_placement, payload)
