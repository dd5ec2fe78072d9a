<?xml version="1.0"?>
<!--
  The planar 3R arm of Palejiya & Tanner, Sec. 6.2 (Table 3, nominal values): links 0.4, 0.3
  and 0.1 m, 1 kg each, uniform thin rods (centre of mass at mid-link, izz = m l^2 / 12 about
  the centre of mass), joints about +z, base at the origin, moving in the horizontal plane.

  forcenav-sim's urdf loader reads a serial chain of revolute joints about z: each joint sits
  at (previous link length, 0, 0) in its parent's frame, and a fixed joint to the tip link
  gives the last link's length. Only the inertial x offset (the centre of mass along the
  link), the mass and izz are used; ixx/iyy belong to the out-of-plane motion that a planar
  model does not have. The visuals are for viewers only.
-->
<robot name="paper-3r">
  <link name="base_link"/>

  <link name="link1">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0000666666666666667" ixy="0" ixz="0" iyy="0.013333333333333336" iyz="0" izz="0.013333333333333336"/>
    </inertial>
    <visual>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.4 0.02 0.02"/>
      </geometry>
    </visual>
  </link>

  <link name="link2">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0000666666666666667" ixy="0" ixz="0" iyy="0.0075" iyz="0" izz="0.0075"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.3 0.02 0.02"/>
      </geometry>
    </visual>
  </link>

  <link name="link3">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0000666666666666667" ixy="0" ixz="0" iyy="0.0008333333333333335" iyz="0" izz="0.0008333333333333335"/>
    </inertial>
    <visual>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.1 0.02 0.02"/>
      </geometry>
    </visual>
  </link>

  <!-- The end effector: the force sensor's point. Massless. -->
  <link name="tip"/>

  <joint name="joint1" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265358979" upper="3.14159265358979" effort="100" velocity="10"/>
  </joint>

  <joint name="joint2" type="revolute">
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265358979" upper="3.14159265358979" effort="100" velocity="10"/>
  </joint>

  <joint name="joint3" type="revolute">
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <parent link="link2"/>
    <child link="link3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265358979" upper="3.14159265358979" effort="100" velocity="10"/>
  </joint>

  <joint name="tip_joint" type="fixed">
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <parent link="link3"/>
    <child link="tip"/>
  </joint>
</robot>
