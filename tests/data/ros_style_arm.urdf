<?xml version="1.0" ?>
<!-- A 4-DOF arm written in the style of ROS description packages (xacro output): a world
     link, a massless base_footprint, visuals and collisions with package:// meshes, materials,
     a transmission, gazebo tags, a dummy joint with no origin, and an end-effector chain of
     fixed joints. Written for the opspace tests to exercise everything a foreign URDF carries
     that the model must ignore or handle. -->
<robot name="ros_style_arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <material name="grey"><color rgba="0.5 0.5 0.5 1.0"/></material>
  <link name="world"/>
  <joint name="world_joint" type="fixed">
    <parent link="world"/>
    <child link="base_footprint"/>
    <origin xyz="0.1 -0.2 0.05" rpy="0 0 0.785398"/>
  </joint>
  <link name="base_footprint"/>
  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
  </joint>
  <link name="base_link">
    <visual><geometry><mesh filename="package://arm_description/meshes/base.dae"/></geometry><material name="grey"/></visual>
    <collision><geometry><cylinder radius="0.1" length="0.1"/></geometry></collision>
    <inertial><origin xyz="0 0 0.05"/><mass value="4.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="150" velocity="3.15"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="shoulder_link">
    <visual><geometry><mesh filename="package://arm_description/meshes/shoulder.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="3.7"/><inertia ixx="0.0102675" ixy="0" ixz="0" iyy="0.0102675" iyz="0" izz="0.00666"/></inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0.13585 0" rpy="0 1.570796325 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="150" velocity="3.15"/>
    <safety_controller k_position="20" k_velocity="15" soft_lower_limit="-6" soft_upper_limit="6"/>
  </joint>
  <link name="upper_arm_link">
    <inertial><origin xyz="0 0 0.28" rpy="0 0 0"/><mass value="8.393"/><inertia ixx="0.2269" ixy="0" ixz="0" iyy="0.2269" iyz="0" izz="0.0151"/></inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0 -0.1197 0.425" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="150" velocity="3.15"/>
  </joint>
  <link name="forearm_link">
    <inertial><origin xyz="0 0 0.25" rpy="0.1 0 0"/><mass value="2.275"/><inertia ixx="0.0494" ixy="0" ixz="0" iyy="0.0494" iyz="0" izz="0.004095"/></inertial>
  </link>
  <joint name="wrist_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_link"/>
    <origin xyz="0 0 0.39225" rpy="0 1.570796325 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="28" velocity="3.2"/>
  </joint>
  <link name="wrist_link">
    <inertial><origin xyz="0 0.093 0" rpy="0 0 0"/><mass value="1.219"/><inertia ixx="0.0025" ixy="0.0001" ixz="0" iyy="0.0021" iyz="0" izz="0.0025"/></inertial>
  </link>
  <joint name="ee_fixed_joint" type="fixed">
    <parent link="wrist_link"/>
    <child link="ee_link"/>
    <origin xyz="0 0.0823 0" rpy="0 0 1.570796325"/>
  </joint>
  <link name="ee_link"><collision><geometry><box size="0.01 0.01 0.01"/></geometry></collision></link>
  <joint name="tool0_fixed_joint" type="fixed">
    <parent link="ee_link"/>
    <child link="tool0"/>
    <origin xyz="0.05 0 0" rpy="-1.570796325 0 -1.570796325"/>
  </joint>
  <link name="tool0"/>
  <transmission name="shoulder_pan_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="shoulder_pan_joint"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="shoulder_pan_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="shoulder_link"><selfCollide>true</selfCollide></gazebo>
  <gazebo><plugin name="ros_control" filename="libgazebo_ros_control.so"/></gazebo>
</robot>
