"""Write config/arms/puma3.urdf: the 3-joint arm of thesis Appendix A as a URDF.

URDF link i is Pinocchio joint frame i of :func:`puma_sim.arm_model.build_arm_model`
(DH frame i-1 turned by q_i); its joint origin is the joint placement, its
inertial the link's inertia (mass, centre of mass, inertia about the centre of
mass) in that frame; a fixed joint puts link ``flange`` at DH frame 3 (where
the payload sits).  Limits: effort = the simulator's PUMA 560 peak torques;
position +-pi and velocity 3 rad/s are nominal (the thesis gives none).
tests/test_urdf_arm.py checks the file equals the built-in model and the
closed form of Appendix A.
Run: source scripts/ros_env.sh && python scripts/write_puma3_urdf.py
"""

from pathlib import Path

import numpy as np
import pinocchio as pin
from puma_sim.arm_model import appendix_a_dh, build_arm_model, dh_placement
from puma_sim.arm_parameters import DEFAULT_EFFORT_LIMIT

TARGET = Path(__file__).resolve().parents[1] / 'config' / 'arms' / 'puma3.urdf'


def _origin(placement):
    rpy = pin.rpy.matrixToRpy(placement.rotation)
    xyz = ' '.join(f'{x:.17g}' for x in placement.translation)
    return f'<origin xyz="{xyz}" rpy="{" ".join(f"{r:.17g}" for r in rpy)}"/>'


def puma3_urdf():
    """The URDF text."""
    model = build_arm_model(0.0)
    lines = ['<?xml version="1.0"?>',
             '<!-- Written by scripts/write_puma3_urdf.py: the 3-joint arm of thesis '
             'Appendix A. -->',
             '<robot name="puma3">', '  <link name="base_link"/>']
    parent = 'base_link'
    for i in range(1, 4):
        inertia = model.inertias[i]
        rot = inertia.inertia
        link = f'link_{i}'
        lines += [
            f'  <joint name="joint_{i}" type="revolute">',
            f'    <parent link="{parent}"/>', f'    <child link="{link}"/>',
            f'    {_origin(model.jointPlacements[i])}', '    <axis xyz="0 0 1"/>',
            f'    <limit effort="{DEFAULT_EFFORT_LIMIT[i - 1]}" lower="{-np.pi:.17g}" '
            f'upper="{np.pi:.17g}" velocity="3.0"/>',
            '  </joint>',
            f'  <link name="{link}">', '    <inertial>',
            f'      {_origin(pin.SE3(np.eye(3), inertia.lever))}',
            f'      <mass value="{inertia.mass:.17g}"/>',
            f'      <inertia ixx="{rot[0, 0]:.17g}" ixy="{rot[0, 1]:.17g}" ixz="{rot[0, 2]:.17g}" '
            f'iyy="{rot[1, 1]:.17g}" iyz="{rot[1, 2]:.17g}" izz="{rot[2, 2]:.17g}"/>',
            '    </inertial>', '  </link>']
        parent = link
    lines += ['  <joint name="flange_joint" type="fixed">',
              '    <parent link="link_3"/>', '    <child link="flange"/>',
              f'    {_origin(dh_placement(*appendix_a_dh()[2]))}', '  </joint>',
              '  <link name="flange"/>', '</robot>', '']
    return '\n'.join(lines)


if __name__ == '__main__':
    TARGET.write_text(puma3_urdf())
    print(f'wrote {TARGET}')
