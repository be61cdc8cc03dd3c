"""Physical parameters of the simulated PUMA arms, with their thesis sources.

SI units throughout (kg, m, m^2, m/s^2).  Two parameter sets:

* :class:`AppendixAParameters`: the 3-joint arm of the MATLAB listing in the
  thesis's Appendix A (the plant of chapters 5 and 7).
* :data:`PUMA600_DH`, :data:`PUMA600_COM`, :data:`PUMA600_RELATIVE_MASS`,
  :data:`PUMA600_RADII_SQ`: the six-joint PUMA 600 of chapter 2
  (tables 2.2, 2.3, 2.4).

Conventions
-----------
The squared radii of gyration ``k`` (Appendix A writes ``k1xx`` for
``k1xx^2``) define the diagonal pseudo-inertia of section 2.7.2::

    Jxx = m (-kxx + kyy + kzz) / 2,  Jyy = m (kxx - kyy + kzz) / 2,
    Jzz = m (kxx + kyy - kzz) / 2

i.e. ``Jxx = int x^2 dm`` etc.  ``m * k`` is then the diagonal rotational
inertia about the axes through the point the pseudo-inertia refers to.
"""

from dataclasses import dataclass

import numpy as np

# --- Appendix A (MATLAB listing dof3pu_nm) ----------------------------------

#: Mass of link 6 [kg]; every link mass is a multiple of it (Appendix A, table 2.3).
M6 = 0.17047


@dataclass(frozen=True)
class AppendixAParameters:
    """Constants of the 3-joint closed form (thesis Appendix A).

    Attributes
    ----------
    m1, m2, m3 : float
        Link masses [kg]: 33.5, 77.3, 36.3 times ``m6 = 0.17047`` kg.
    a2, a3 : float
        Link lengths [m] (0.382, 0.039).
    d2, d3 : float
        Link offsets [m] (0.1375, 0.1235).
    r2x, r3x : float
        Centre of mass of links 2 and 3 along their x axis [m] (0.05, 0.03).
    k1, k2, k3 : tuple of 3 float
        Squared radii of gyration (xx, yy, zz) [m^2].
    gravity : float
        ``GR`` [m/s^2] (9.80 in the listing; chapter 2 uses 9.8062).
    """

    m1: float = 33.5 * M6
    m2: float = 77.3 * M6
    m3: float = 36.3 * M6
    a2: float = 0.382
    a3: float = 0.039
    d2: float = 0.1375
    d3: float = 0.1235
    r2x: float = 0.05
    r3x: float = 0.03
    k1: tuple = (0.0451, 0.0451, 0.00579)
    k2: tuple = (0.05657, 0.18470, 0.1408)
    k3: tuple = (0.06728, 0.06791, 0.0036)
    gravity: float = 9.80

    @property
    def M2x(self):
        """First moment of link 2 along x2, ``m2 r2x`` [kg m]."""
        return self.m2 * self.r2x

    @property
    def M3x(self):
        """First moment of link 3 along x3, ``m3 r3x`` [kg m] (unloaded m3)."""
        return self.m3 * self.r3x

    def pseudo_inertia(self, link):
        """Diagonal pseudo-inertia ``(Jxx, Jyy, Jzz)`` of ``link`` (1..3) [kg m^2].

        Uses the unloaded masses, as the MATLAB listing does.
        """
        m = (self.m1, self.m2, self.m3)[link - 1]
        kxx, kyy, kzz = (self.k1, self.k2, self.k3)[link - 1]
        # section 2.7.2: J_ixx = m_i (-S_xx^2 + S_yy^2 + S_zz^2) / 2, ...
        return (0.5 * m * (-kxx + kyy + kzz),
                0.5 * m * (kxx - kyy + kzz),
                0.5 * m * (kxx + kyy - kzz))


APPENDIX_A = AppendixAParameters()

# --- Six-joint PUMA 600, chapter 2 ------------------------------------------

#: Gravitational acceleration of chapter 2 [m/s^2] (section 2.6.3, 2.7.2).
PUMA600_GRAVITY = 9.8062

#: DH parameters (alpha [rad], d [m], a [m]) per joint, table 2.2, in the
#: thesis convention A_{i-1}^i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i) (eq. 2.2).
PUMA600_DH = (
    (-np.pi / 2, 0.0, 0.0),
    (0.0, 0.0, 0.432),
    (np.pi / 2, 0.125, 0.019),
    (-np.pi / 2, 0.432, 0.0),
    (np.pi / 2, 0.0, 0.0),
    (0.0, 0.0, 0.0),
)

#: Centre of mass of link i in link frame i [m], table 2.3 (printed in cm).
PUMA600_COM = tuple(tuple(c / 100.0 for c in row) for row in (
    (0.0, 0.0, 8.0),
    (-21.6, 0.0, 21.75),
    (0.0, 0.0, 21.6),
    (0.0, 2.0, 0.0),
    (0.0, 0.0, 2.0),
    (0.0, 0.0, 1.0),
))

#: Relative link masses m_i / m6, table 2.3; m6 = 0.17047 kg (Appendix A),
#: about 60 lb in total (section 2.7.2).
PUMA600_RELATIVE_MASS = (33.5, 77.3, 36.3, 8.95, 2.39, 1.0)

#: Squared radii of gyration (xx, yy, zz) [m^2], table 2.4 (printed in cm^2).
PUMA600_RADII_SQ = tuple(tuple(k / 1e4 for k in row) for row in (
    (451.0, 451.0, 57.9),
    (565.7, 1847.0, 1408.0),
    (672.8, 679.1, 36.0),
    (31.6, 21.1, 31.6),
    (6.9, 11.2, 6.9),
    (33.8, 33.8, 0.911),
))


#: Actuator torque limits [N m] per joint (the thesis gives none): the peak
#: joint torques commonly quoted for the PUMA 560, of the order of 100-200 N m
#: for joints 1-3 (docs/arm_model.md, section 3).  Not a thesis value.
DEFAULT_EFFORT_LIMIT = (97.6, 186.4, 89.4, 24.2, 20.1, 21.3)
