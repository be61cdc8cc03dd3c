<?xml version="1.0"?>
<!-- Written by scripts/write_puma3_urdf.py: the 3-joint arm of thesis Appendix A. -->
<robot name="puma3">
  <link name="base_link"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="97.6" lower="-3.1415926535897931" upper="3.1415926535897931" velocity="3.0"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 -0 0"/>
      <mass value="5.7107450000000002"/>
      <inertia ixx="0.25755459949999998" ixy="0" ixz="0" iyy="0.03306521355" iyz="-1.3746010397311114e-17" izz="0.25755459949999998"/>
    </inertial>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="186.4" lower="-3.1415926535897931" upper="3.1415926535897931" velocity="3.0"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0.432 0 0.13750000000000001" rpy="0 -0 0"/>
      <mass value="13.177331000000001"/>
      <inertia ixx="0.74544161467000025" ixy="0" ixz="0" iyy="2.4009097082000004" iyz="0" izz="1.8224248773000002"/>
    </inertial>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.38200000000000001 0 0.13750000000000001" rpy="0 -0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="89.4" lower="-3.1415926535897931" upper="3.1415926535897931" velocity="3.0"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0.069000000000000006 0 0.1235" rpy="0 -0 0"/>
      <mass value="6.1880610000000003"/>
      <inertia ixx="0.41633274408000009" ixy="0" ixz="0" iyy="0.41466196761000007" iyz="0" izz="0.016707764700000002"/>
    </inertial>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="link_3"/>
    <child link="flange"/>
    <origin xyz="0.039 0 0.1235" rpy="0 -0 0"/>
  </joint>
  <link name="flange"/>
</robot>
