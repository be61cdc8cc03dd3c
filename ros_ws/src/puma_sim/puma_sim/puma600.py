"""Pinocchio model of the six-joint PUMA 600 of thesis chapter 2.

* kinematics: DH table 2.2, thesis convention ``A_{i-1}^i`` (eq. 2.2);
* masses: relative masses of table 2.3 times ``m6 = 0.17047`` kg (Appendix A),
  27.18 kg in all (the "about 60 lb" of section 2.7.2);
* centres of mass: table 2.3, in link frame i;
* inertia: squared radii of gyration of table 2.4, products of inertia zero
  (section 2.7.2), gravity 9.8062 m/s^2 along -z0 (section 2.6.3).

Which point do the radii of gyration refer to?  The thesis's pseudo-inertia
(section 2.6.2) is taken about the link-frame origin, but with table 2.3's
centres of mass that reading makes link 2's inertia about its centre of mass
indefinite (not a physical body), so by default (``radii_about='com'``) the
radii are taken about each link's centre of mass: ``I_c = m diag(k)``.
``radii_about='frame'`` gives the thesis-literal reading
(``I_origin = m diag(k)``), as the 3-joint Appendix A model does.

The payload is a point mass at the origin of link frame 6 (the flange).
"""

import numpy as np
import pinocchio as pin

from .arm_model import build_chain, dh_placement
from .arm_parameters import (M6, PUMA600_COM, PUMA600_DH, PUMA600_GRAVITY,
                             PUMA600_RADII_SQ, PUMA600_RELATIVE_MASS)

#: Joint id (1-based) carrying the payload.
PAYLOAD_JOINT = 6

#: Named poses [rad]: zero angles, and "ready" (upper arm horizontal, forearm up).
POSES = {'zero': np.zeros(6), 'ready': np.array([0.0, 0.0, np.pi / 2, 0.0, 0.0, 0.0])}


def link_masses():
    """Link masses [kg], shape (6,): table 2.3 relative masses times m6."""
    return M6 * np.asarray(PUMA600_RELATIVE_MASS)


def link_inertia(link, radii_about='com'):
    """Spatial inertia of ``link`` (1..6) in its DH link frame.

    Parameters
    ----------
    link : int
    radii_about : {'com', 'frame'}
        Point the squared radii of gyration refer to (see module docstring).

    Returns
    -------
    pinocchio.Inertia
    """
    mass = link_masses()[link - 1]
    com = np.asarray(PUMA600_COM[link - 1])
    k = np.asarray(PUMA600_RADII_SQ[link - 1])
    if radii_about == 'com':
        return pin.Inertia(mass, com, np.diag(mass * k))
    if radii_about == 'frame':
        # I_c = I_o - m (|c|^2 1 - c c')
        inertia_com = np.diag(mass * k) - mass * (com @ com * np.eye(3) - np.outer(com, com))
        return pin.Inertia(mass, com, inertia_com)
    raise ValueError(f"radii_about: '{radii_about}' is not one of 'com', 'frame'")


def build_puma600_model(payload=0.0, radii_about='com'):
    """Pinocchio model of the six-joint PUMA 600 (tables 2.2-2.4).

    Parameters
    ----------
    payload : float
        Payload mass [kg] at the origin of link frame 6.
    radii_about : {'com', 'frame'}

    Returns
    -------
    pinocchio.Model
        nq = nv = 6, joints 'joint_1'..'joint_6'.
    """
    inertias = [link_inertia(i + 1, radii_about) for i in range(6)]
    inertias[5] = inertias[5] + pin.Inertia(payload, np.zeros(3), np.zeros((3, 3)))
    names = [f'joint_{i + 1}' for i in range(6)]
    return build_chain(PUMA600_DH, inertias, PUMA600_GRAVITY, names, 'puma600')


def payload_placement():
    """Payload point (link frame 6 origin) in joint frame 6, pinocchio.SE3."""
    return dh_placement(*PUMA600_DH[PAYLOAD_JOINT - 1])
