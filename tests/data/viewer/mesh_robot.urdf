<?xml version="1.0"?>
<!-- A two-link arm drawn from meshes of the package viewer_test_pkg (a binary STL cube and a
     COLLADA plate), for tests/viewer: `opspace view ... --package-path tests/data/viewer`. -->
<robot name="mesh_robot">
  <link name="base">
    <visual><origin xyz="-0.05 -0.05 0"/><geometry><mesh filename="package://viewer_test_pkg/meshes/cube.stl" scale="1 1 1"/></geometry>
      <material name="steel"><color rgba="0.6 0.6 0.65 1"/></material></visual>
  </link>
  <link name="arm">
    <inertial><origin xyz="0 0 0.2"/><mass value="2"/>
      <inertia ixx="0.03" iyy="0.03" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.025" length="0.4"/></geometry></visual>
  </link>
  <link name="tool">
    <inertial><mass value="0.5"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><mesh filename="package://viewer_test_pkg/meshes/plate.dae" scale="1.5 1.5 1"/></geometry></visual>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="50" velocity="2"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="arm"/><child link="tool"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="30" velocity="2"/>
  </joint>
</robot>
