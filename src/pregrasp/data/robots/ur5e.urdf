<?xml version="1.0"?>
<!-- A Universal Robots UR5e (6 DOF) on a 0.74 m pedestal with a two-finger parallel gripper whose
     fingers slide closed from an open preshape (prismatic, 24 mm each, 0.1 m/s, 100 N: stated
     approximations of a 2F-85-like gripper). Joint frames from UR's published DH parameters (standard DH: d1 0.1625, a2 -0.425,
     a3 -0.3922, d4 0.1333, d5 0.0997, d6 0.0996, alpha 90/0/0/90/-90/0 deg), joint limits and speeds
     from the UR5e technical specification; collision geometry primitive and conservative (see README). -->
<robot name="ur5e">
  <link name="world"/>
  <joint name="pedestal_mount" type="fixed"><parent link="world"/><child link="pedestal"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="pedestal">
    <collision><origin xyz="0 0 0.36" rpy="0 0 0"/><geometry><box size="0.20 0.20 0.72"/></geometry></collision>
  </link>
  <joint name="base_mount" type="fixed"><parent link="pedestal"/><child link="base_link"/><origin xyz="0 0 0.74" rpy="0 0 0"/></joint>
  <link name="base_link">
    <inertial><origin xyz="0 0 0.03"/><mass value="4.0"/><inertia ixx="0.0044" ixy="0" ixz="0" iyy="0.0044" iyz="0" izz="0.0072"/></inertial>
    <collision><origin xyz="0 0 0.045" rpy="0 0 0"/><geometry><cylinder radius="0.076" length="0.09"/></geometry></collision>
  </link>
  <joint name="shoulder_pan_joint" type="revolute"><parent link="base_link"/><child link="shoulder_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.141592653589793" upper="3.141592653589793" velocity="3.141592653589793" effort="150"/></joint>
  <link name="shoulder_link">
    <inertial><origin xyz="0 -0.02561 0.1625"/><mass value="3.761"/><inertia ixx="0.0103" ixy="0" ixz="0" iyy="0.0103" iyz="0" izz="0.0067"/></inertial>
    <collision><origin xyz="0 0 0.12" rpy="0 0 0"/><geometry><cylinder radius="0.064" length="0.08"/></geometry></collision>
    <collision><origin xyz="0 0 0.1625" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.064" length="0.15"/></geometry></collision>
  </link>
  <joint name="shoulder_lift_joint" type="revolute"><parent link="shoulder_link"/><child link="upper_arm_link"/><origin xyz="0 0 0.1625" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-3.141592653589793" upper="0.0" velocity="3.141592653589793" effort="150"/></joint>
  <link name="upper_arm_link">
    <inertial><origin xyz="-0.2125 0 0.138"/><mass value="8.058"/><inertia ixx="0.0151" ixy="0" ixz="0" iyy="0.1338" iyz="0" izz="0.1338"/></inertial>
    <collision><origin xyz="-0.2125 0 0.138" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.055" length="0.34"/></geometry></collision>
    <collision><origin xyz="0 0 0.085" rpy="0 0 0"/><geometry><cylinder radius="0.064" length="0.13"/></geometry></collision>
    <collision><origin xyz="-0.425 0 0.085" rpy="0 0 0"/><geometry><cylinder radius="0.058" length="0.13"/></geometry></collision>
  </link>
  <joint name="elbow_joint" type="revolute"><parent link="upper_arm_link"/><child link="forearm_link"/><origin xyz="-0.425 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.141592653589793" upper="3.141592653589793" velocity="3.141592653589793" effort="150"/></joint>
  <link name="forearm_link">
    <inertial><origin xyz="-0.2422 0 0.007"/><mass value="2.846"/><inertia ixx="0.0040" ixy="0" ixz="0" iyy="0.0383" iyz="0" izz="0.0383"/></inertial>
    <collision><origin xyz="-0.196 0 0.007" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.045" length="0.30"/></geometry></collision>
    <collision><origin xyz="-0.3922 0 0.07" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.14"/></geometry></collision>
  </link>
  <joint name="wrist_1_joint" type="revolute"><parent link="forearm_link"/><child link="wrist_1_link"/><origin xyz="-0.3922 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/></joint>
  <link name="wrist_1_link">
    <inertial><origin xyz="0 0 0.1333"/><mass value="1.37"/><inertia ixx="0.0019" ixy="0" ixz="0" iyy="0.0019" iyz="0" izz="0.0014"/></inertial>
    <collision><origin xyz="0 0 0.1333" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.045" length="0.12"/></geometry></collision>
  </link>
  <joint name="wrist_2_joint" type="revolute"><parent link="wrist_1_link"/><child link="wrist_2_link"/><origin xyz="0 0 0.1333" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/></joint>
  <link name="wrist_2_link">
    <inertial><origin xyz="0 0 0.0997"/><mass value="1.3"/><inertia ixx="0.0018" ixy="0" ixz="0" iyy="0.0018" iyz="0" izz="0.0013"/></inertial>
    <collision><origin xyz="0 0 0.0997" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.045" length="0.11"/></geometry></collision>
  </link>
  <joint name="wrist_3_joint" type="revolute"><parent link="wrist_2_link"/><child link="wrist_3_link"/><origin xyz="0 0 0.0997" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/></joint>
  <link name="wrist_3_link">
    <inertial><origin xyz="0 0 0.0771"/><mass value="0.365"/><inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0003"/></inertial>
    <collision><origin xyz="0 0 0.083" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.033"/></geometry></collision>
  </link>
  <joint name="flange_mount" type="fixed"><parent link="wrist_3_link"/><child link="gripper"/><origin xyz="0 0 0.0996" rpy="0 0 0"/></joint>
  <link name="gripper">
    <inertial><origin xyz="0 0 0.04"/><mass value="0.9"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision><origin xyz="0 0 0.035" rpy="0 0 0"/><geometry><box size="0.07 0.11 0.07"/></geometry></collision>
  </link>
  <joint name="left_finger_joint" type="prismatic"><parent link="gripper"/><child link="left_finger"/><origin xyz="0 0.03 0.10" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-0.005" upper="0.024" velocity="0.1" effort="100"/></joint>
  <link name="left_finger">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.022 0.012 0.06"/></geometry></collision>
  </link>
  <joint name="right_finger_joint" type="prismatic"><parent link="gripper"/><child link="right_finger"/><origin xyz="0 -0.03 0.10" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.005" upper="0.024" velocity="0.1" effort="100"/></joint>
  <link name="right_finger">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.022 0.012 0.06"/></geometry></collision>
  </link>
  <joint name="tool_mount" type="fixed"><parent link="gripper"/><child link="tool"/><origin xyz="0 0 0.13" rpy="0 0 0"/></joint>
  <link name="tool"/>
</robot>
