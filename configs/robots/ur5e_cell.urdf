<?xml version="1.0"?>
<!--
  The rfgrasp cell's arm: a UR5e with a Robotiq 2F-85-sized gripper and a RealSense D415-sized
  wrist camera. Written for this project from Universal Robots' published UR5e data:
    standard DH  d1 0.1625, a2 -0.425, a3 -0.3922, d4 0.1333, d5 0.0997, d6 0.0996 m,
                 alpha = (pi/2, 0, 0, pi/2, -pi/2, 0);
    joint ranges +-360 deg (the elbow limited to +-180 deg, as UR's ROS driver configures it to
    avoid self-collision), speeds 180 deg/s, torques 150 N m (base, shoulder, elbow) and
    28 N m (wrists).
  Link frames follow the DH convention (as the controller reports poses), not the rotated
  base_link of other UR descriptions: each joint's origin is T_x(a_{i-1}) R_x(alpha_{i-1}) T_z(d_i),
  so the chain base_link -> tool0 equals the DH product for the same joint angles.
  Collision geometry is primitives only (cylinders and boxes), sized a little larger than the
  real links so that clearance queries stay conservative.
-->
<robot name="ur5e_cell">
  <material name="ur_grey"><color rgba="0.7 0.7 0.7 1"/></material>
  <material name="ur_blue"><color rgba="0.3 0.5 0.7 1"/></material>
  <material name="black"><color rgba="0.1 0.1 0.1 1"/></material>

  <link name="base_link">
    <visual><origin xyz="0 0 0.045"/><geometry><cylinder radius="0.075" length="0.09"/></geometry><material name="ur_grey"/></visual>
    <collision><origin xyz="0 0 0.045"/><geometry><cylinder radius="0.08" length="0.09"/></geometry></collision>
    <inertial><mass value="4.0"/><inertia ixx="0.0044" ixy="0" ixz="0" iyy="0.0044" iyz="0" izz="0.0072"/></inertial>
  </link>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.1625" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <link name="shoulder_link">
    <!-- in this frame z is the pan axis; the shoulder housing sits around the lift axis (y) -->
    <visual><origin xyz="0 0 -0.02"/><geometry><cylinder radius="0.06" length="0.12"/></geometry><material name="ur_blue"/></visual>
    <collision><origin xyz="0 0 -0.02"/><geometry><cylinder radius="0.065" length="0.13"/></geometry></collision>
    <inertial><mass value="3.761"/><inertia ixx="0.0103" ixy="0" ixz="0" iyy="0.0103" iyz="0" izz="0.0067"/></inertial>
  </link>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <link name="upper_arm_link">
    <!-- the upper arm runs along -x of this frame, offset along the lift axis (z) -->
    <visual><origin xyz="-0.2125 0 0.138" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.054" length="0.425"/></geometry><material name="ur_grey"/></visual>
    <collision><origin xyz="-0.2125 0 0.138" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.06" length="0.50"/></geometry></collision>
    <inertial><origin xyz="-0.2125 0 0.138"/><mass value="8.058"/><inertia ixx="0.0151" ixy="0" ixz="0" iyy="0.1338" iyz="0" izz="0.1338"/></inertial>
  </link>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="3.141592653589793" effort="150"/>
  </joint>
  <link name="forearm_link">
    <visual><origin xyz="-0.1961 0 0.007" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.043" length="0.3922"/></geometry><material name="ur_grey"/></visual>
    <collision><origin xyz="-0.1961 0 0.007" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.05" length="0.44"/></geometry></collision>
    <inertial><origin xyz="-0.1961 0 0.007"/><mass value="2.846"/><inertia ixx="0.0025" ixy="0" ixz="0" iyy="0.0380" iyz="0" izz="0.0380"/></inertial>
  </link>

  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0.1333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <link name="wrist_1_link">
    <visual><origin xyz="0 0 -0.01"/><geometry><cylinder radius="0.04" length="0.11"/></geometry><material name="ur_blue"/></visual>
    <collision><origin xyz="0 0 -0.01"/><geometry><cylinder radius="0.045" length="0.12"/></geometry></collision>
    <inertial><mass value="1.37"/><inertia ixx="0.0021" ixy="0" ixz="0" iyy="0.0021" iyz="0" izz="0.0021"/></inertial>
  </link>

  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 -0.0997 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <link name="wrist_2_link">
    <visual><origin xyz="0 0 -0.01"/><geometry><cylinder radius="0.04" length="0.10"/></geometry><material name="ur_blue"/></visual>
    <collision><origin xyz="0 0 -0.01"/><geometry><cylinder radius="0.045" length="0.11"/></geometry></collision>
    <inertial><mass value="1.3"/><inertia ixx="0.0020" ixy="0" ixz="0" iyy="0.0020" iyz="0" izz="0.0020"/></inertial>
  </link>

  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0.0996 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <link name="wrist_3_link">
    <visual><origin xyz="0 0 -0.02"/><geometry><cylinder radius="0.04" length="0.04"/></geometry><material name="ur_grey"/></visual>
    <collision><origin xyz="0 0 -0.02"/><geometry><cylinder radius="0.045" length="0.045"/></geometry></collision>
    <inertial><mass value="0.365"/><inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/></inertial>
  </link>

  <!-- The tool flange: z out of the flange, as the controller's tool frame with zero TCP. -->
  <joint name="flange_joint" type="fixed">
    <parent link="wrist_3_link"/><child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>

  <!-- Robotiq 2F-85-sized gripper: 85 mm stroke, 5 cm finger pads below a 9 cm body, fingertips
       0.155 m from the flange. -->
  <joint name="gripper_mount_joint" type="fixed">
    <parent link="tool0"/><child link="gripper_base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="gripper_base">
    <visual><origin xyz="0 0 0.045"/><geometry><box size="0.085 0.07 0.09"/></geometry><material name="black"/></visual>
    <collision><origin xyz="0 0 0.045"/><geometry><box size="0.09 0.075 0.09"/></geometry></collision>
    <inertial><origin xyz="0 0 0.045"/><mass value="0.925"/><inertia ixx="0.0011" ixy="0" ixz="0" iyy="0.0011" iyz="0" izz="0.0008"/></inertial>
  </link>
  <!-- Fingers close along the gripper's y axis; each joint's position is its travel (0 = open). -->
  <joint name="finger_left_joint" type="prismatic">
    <parent link="gripper_base"/><child link="finger_left"/>
    <origin xyz="0 0.0425 0.13" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.0425" velocity="0.15" effort="235"/>
  </joint>
  <link name="finger_left">
    <visual><origin xyz="0 0.005 0"/><geometry><box size="0.022 0.01 0.05"/></geometry><material name="ur_grey"/></visual>
    <collision><origin xyz="0 0.005 0"/><geometry><box size="0.022 0.01 0.05"/></geometry></collision>
    <inertial><mass value="0.05"/><inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/></inertial>
  </link>
  <joint name="finger_right_joint" type="prismatic">
    <parent link="gripper_base"/><child link="finger_right"/>
    <origin xyz="0 -0.0425 0.13" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.0425" velocity="0.15" effort="235"/>
    <mimic joint="finger_left_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="finger_right">
    <visual><origin xyz="0 -0.005 0"/><geometry><box size="0.022 0.01 0.05"/></geometry><material name="ur_grey"/></visual>
    <collision><origin xyz="0 -0.005 0"/><geometry><box size="0.022 0.01 0.05"/></geometry></collision>
    <inertial><mass value="0.05"/><inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/></inertial>
  </link>
  <!-- Tool centre point: between the fingertips, z along the approach direction. -->
  <joint name="tcp_joint" type="fixed">
    <parent link="tool0"/><child link="tcp"/>
    <origin xyz="0 0 0.155" rpy="0 0 0"/>
  </joint>
  <link name="tcp"/>

  <!-- RealSense D415-sized camera (99 x 23 x 20 mm) on the wrist, looking along the tool's z,
       offset 8 cm from the gripper axis along the tool's -y. camera_link uses the usual
       x-forward convention; the optical frame is z forward, x right, y down. -->
  <joint name="camera_mount_joint" type="fixed">
    <parent link="tool0"/><child link="camera_link"/>
    <origin xyz="0 -0.08 0.03" rpy="0 -1.5707963267948966 0"/>
  </joint>
  <link name="camera_link">
    <visual><origin xyz="-0.01 0 0"/><geometry><box size="0.02 0.099 0.023"/></geometry><material name="black"/></visual>
    <collision><origin xyz="-0.01 0 0"/><geometry><box size="0.025 0.105 0.03"/></geometry></collision>
    <inertial><mass value="0.072"/><inertia ixx="0.00006" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00006"/></inertial>
  </link>
  <joint name="camera_color_optical_joint" type="fixed">
    <parent link="camera_link"/><child link="camera_color_optical_frame"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
  <link name="camera_color_optical_frame"/>
</robot>
