<?xml version="1.0"?>
<!-- Amble smart walker: a rollator-style walker with two rear hub-motor drive
     wheels and two front casters, written for Amble (devices/README.md).
     Footprint about 0.65 m x 0.6 m, 12 kg. Plain URDF, no xacro. -->
<robot name="amble_walker">
  <material name="frame"><color rgba="0.75 0.75 0.78 1"/></material>
  <material name="dark"><color rgba="0.15 0.15 0.15 1"/></material>
  <material name="grip"><color rgba="0.1 0.3 0.6 1"/></material>
  <material name="tyre"><color rgba="0.05 0.05 0.05 1"/></material>
  <!-- Reference frame on the floor under the midpoint of the drive-wheel axle (x forward, y left). Battery and electronics box. -->
  <link name="base_link">
    <inertial>
      <origin xyz="0.15 0 0.25" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0161" ixy="0" ixz="0" iyy="0.00773" iyz="0" izz="0.0217"/>
    </inertial>
    <visual>
      <origin xyz="0.15 0 0.25" rpy="0 0 0"/>
      <geometry>
        <box size="0.2 0.3 0.08"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0.15 0 0.25" rpy="0 0 0"/>
      <geometry>
        <box size="0.2 0.3 0.08"/>
      </geometry>
    </collision>
  </link>

  <!-- left side frame: lower tube and rear post -->
  <link name="left_side_frame">
    <inertial>
      <origin xyz="0.1 0 0.35" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0451" ixy="0" ixz="0" iyy="0.0931" iyz="0" izz="0.0482"/>
    </inertial>
    <visual>
      <origin xyz="0.215 0 0.25" rpy="0 0 0"/>
      <geometry>
        <box size="0.6 0.03 0.03"/>
      </geometry>
      <material name="frame"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.03 0.6"/>
      </geometry>
      <material name="frame"/>
    </visual>
    <collision>
      <origin xyz="0.215 0 0.25" rpy="0 0 0"/>
      <geometry>
        <box size="0.6 0.03 0.03"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.03 0.6"/>
      </geometry>
    </collision>
  </link>

  <!-- right side frame: lower tube and rear post -->
  <link name="right_side_frame">
    <inertial>
      <origin xyz="0.1 0 0.35" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0451" ixy="0" ixz="0" iyy="0.0931" iyz="0" izz="0.0482"/>
    </inertial>
    <visual>
      <origin xyz="0.215 0 0.25" rpy="0 0 0"/>
      <geometry>
        <box size="0.6 0.03 0.03"/>
      </geometry>
      <material name="frame"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.03 0.6"/>
      </geometry>
      <material name="frame"/>
    </visual>
    <collision>
      <origin xyz="0.215 0 0.25" rpy="0 0 0"/>
      <geometry>
        <box size="0.6 0.03 0.03"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.03 0.6"/>
      </geometry>
    </collision>
  </link>

  <!-- front cross tube -->
  <link name="front_crossbar">
    <inertial>
      <origin xyz="0.5 0 0.25" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0136" ixy="0" ixz="0" iyy="9e-05" iyz="0" izz="0.0136"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 0.25" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.52 0.03"/>
      </geometry>
      <material name="frame"/>
    </visual>
    <collision>
      <origin xyz="0.5 0 0.25" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.52 0.03"/>
      </geometry>
    </collision>
  </link>

  <!-- folding seat / basket lid -->
  <link name="seat">
    <inertial>
      <origin xyz="0.22 0 0.55" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0169" ixy="0" ixz="0" iyy="0.00753" iyz="0" izz="0.0244"/>
    </inertial>
    <visual>
      <origin xyz="0.22 0 0.55" rpy="0 0 0"/>
      <geometry>
        <box size="0.3 0.45 0.02"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0.22 0 0.55" rpy="0 0 0"/>
      <geometry>
        <box size="0.3 0.45 0.02"/>
      </geometry>
    </collision>
  </link>

  <!-- left handle: post and grip (grip points backwards, the user walks behind) -->
  <link name="left_handle">
    <inertial>
      <origin xyz="-0.03 0 0.09" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000637" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.000637"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.03 0.12"/>
      </geometry>
      <material name="frame"/>
    </visual>
    <visual>
      <origin xyz="-0.06 0 0.12" rpy="0 1.5707963268 0"/>
      <geometry>
        <cylinder radius="0.015" length="0.12"/>
      </geometry>
      <material name="grip"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.03 0.12"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="-0.06 0 0.12" rpy="0 1.5707963268 0"/>
      <geometry>
        <cylinder radius="0.015" length="0.12"/>
      </geometry>
    </collision>
  </link>

  <!-- right handle: post and grip (grip points backwards, the user walks behind) -->
  <link name="right_handle">
    <inertial>
      <origin xyz="-0.03 0 0.09" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000637" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.000637"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.03 0.12"/>
      </geometry>
      <material name="frame"/>
    </visual>
    <visual>
      <origin xyz="-0.06 0 0.12" rpy="0 1.5707963268 0"/>
      <geometry>
        <cylinder radius="0.015" length="0.12"/>
      </geometry>
      <material name="grip"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.03 0.12"/>
      </geometry>
    </collision>
    <collision>
      <origin xyz="-0.06 0 0.12" rpy="0 1.5707963268 0"/>
      <geometry>
        <cylinder radius="0.015" length="0.12"/>
      </geometry>
    </collision>
  </link>

  <!-- left rear drive wheel with hub motor, r = 0.1 m -->
  <link name="left_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.00433" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.00433"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.05"/>
      </geometry>
      <material name="tyre"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.05"/>
      </geometry>
    </collision>
  </link>

  <!-- right rear drive wheel with hub motor, r = 0.1 m -->
  <link name="right_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.00433" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.00433"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.05"/>
      </geometry>
      <material name="tyre"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.05"/>
      </geometry>
    </collision>
  </link>

  <!-- left front caster fork (swivels about z) -->
  <link name="left_caster_fork">
    <inertial>
      <origin xyz="-0.015 0 -0.06" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000382" ixy="0" ixz="0" iyy="0.000382" iyz="0" izz="4.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="-0.015 0 -0.06" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.03 0.12"/>
      </geometry>
      <material name="frame"/>
    </visual>
    <collision>
      <origin xyz="-0.015 0 -0.06" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.03 0.12"/>
      </geometry>
    </collision>
  </link>

  <!-- left front caster wheel, r = 0.0625 m -->
  <link name="left_caster_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000315" ixy="0" ixz="0" iyy="0.000586" iyz="0" izz="0.000315"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry>
        <cylinder radius="0.0625" length="0.03"/>
      </geometry>
      <material name="tyre"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry>
        <cylinder radius="0.0625" length="0.03"/>
      </geometry>
    </collision>
  </link>

  <!-- right front caster fork (swivels about z) -->
  <link name="right_caster_fork">
    <inertial>
      <origin xyz="-0.015 0 -0.06" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000382" ixy="0" ixz="0" iyy="0.000382" iyz="0" izz="4.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="-0.015 0 -0.06" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.03 0.12"/>
      </geometry>
      <material name="frame"/>
    </visual>
    <collision>
      <origin xyz="-0.015 0 -0.06" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.03 0.12"/>
      </geometry>
    </collision>
  </link>

  <!-- right front caster wheel, r = 0.0625 m -->
  <link name="right_caster_wheel">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000315" ixy="0" ixz="0" iyy="0.000586" iyz="0" izz="0.000315"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry>
        <cylinder radius="0.0625" length="0.03"/>
      </geometry>
      <material name="tyre"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963268 0 0"/>
      <geometry>
        <cylinder radius="0.0625" length="0.03"/>
      </geometry>
    </collision>
  </link>

  <joint name="left_side_frame_joint" type="fixed">
    <parent link="base_link"/>
    <child link="left_side_frame"/>
    <origin xyz="0 0.26 0" rpy="0 0 0"/>
  </joint>

  <joint name="right_side_frame_joint" type="fixed">
    <parent link="base_link"/>
    <child link="right_side_frame"/>
    <origin xyz="0 -0.26 0" rpy="0 0 0"/>
  </joint>

  <joint name="front_crossbar_joint" type="fixed">
    <parent link="base_link"/>
    <child link="front_crossbar"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="seat_joint" type="fixed">
    <parent link="base_link"/>
    <child link="seat"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <joint name="left_handle_joint" type="fixed">
    <parent link="left_side_frame"/>
    <child link="left_handle"/>
    <origin xyz="0 0 0.8" rpy="0 0 0"/>
  </joint>

  <joint name="right_handle_joint" type="fixed">
    <parent link="right_side_frame"/>
    <child link="right_handle"/>
    <origin xyz="0 0 0.8" rpy="0 0 0"/>
  </joint>

  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0 0.275 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="10" velocity="15"/>
  </joint>

  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0 -0.275 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="10" velocity="15"/>
  </joint>

  <joint name="left_caster_swivel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_caster_fork"/>
    <origin xyz="0.5 0.25 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>

  <joint name="left_caster_wheel_joint" type="continuous">
    <parent link="left_caster_fork"/>
    <child link="left_caster_wheel"/>
    <origin xyz="-0.03 0 -0.1375" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>

  <joint name="right_caster_swivel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_caster_fork"/>
    <origin xyz="0.5 -0.25 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>

  <joint name="right_caster_wheel_joint" type="continuous">
    <parent link="right_caster_fork"/>
    <child link="right_caster_wheel"/>
    <origin xyz="-0.03 0 -0.1375" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
</robot>
