<?xml version="1.0"?>
<!-- monoquad airframe: 250 mm motor-to-motor (diagonal), 0.6 kg take-off mass with battery,
     sensors and the Odroid-class computer (thesis 5.1.2). Cross ("x") configuration with the
     rotor numbering of thesis figure 3.3 / matrix C (3.24):
       rotor_1 front-left, rotor_2 front-right, rotor_3 rear-right, rotor_4 rear-left.
     This file is the single source of truth for mass, inertia and geometry: the simulator and
     the controller read it through monoquad::common::loadAirframe(). Spin directions and the
     propulsion constants are properties of the motor/propeller set: config/propulsion.yaml. -->
<robot name="monoquad">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <!-- 4 motor+prop sets (35 g) at 88 mm from each horizontal axis: 1.1e-3 kg m^2;
           battery, boards and frame (460 g, about 100 x 60 x 50 mm): 0.3e-3 to 0.6e-3 -->
      <inertia ixx="1.5e-3" ixy="0" ixz="0" iyy="1.7e-3" iyz="0" izz="2.6e-3"/>
    </inertial>
    <visual>
      <geometry><box size="0.10 0.06 0.04"/></geometry>
    </visual>
    <collision>
      <geometry><box size="0.18 0.18 0.05"/></geometry>
    </collision>
  </link>

  <!-- Rotor hubs on the diagonals: l = 0.125 m from the centre, so each coordinate is
       l * sqrt(2)/2 = 0.088388 m (thesis (3.23) uses sqrt(2)/2 l as the moment arm). -->
  <link name="rotor_1"><visual><geometry><cylinder radius="0.0635" length="0.005"/></geometry></visual></link>
  <link name="rotor_2"><visual><geometry><cylinder radius="0.0635" length="0.005"/></geometry></visual></link>
  <link name="rotor_3"><visual><geometry><cylinder radius="0.0635" length="0.005"/></geometry></visual></link>
  <link name="rotor_4"><visual><geometry><cylinder radius="0.0635" length="0.005"/></geometry></visual></link>
  <joint name="rotor_1_joint" type="fixed">
    <parent link="base_link"/><child link="rotor_1"/>
    <origin xyz="0.088388 0.088388 0.02" rpy="0 0 0"/>
  </joint>
  <joint name="rotor_2_joint" type="fixed">
    <parent link="base_link"/><child link="rotor_2"/>
    <origin xyz="0.088388 -0.088388 0.02" rpy="0 0 0"/>
  </joint>
  <joint name="rotor_3_joint" type="fixed">
    <parent link="base_link"/><child link="rotor_3"/>
    <origin xyz="-0.088388 -0.088388 0.02" rpy="0 0 0"/>
  </joint>
  <joint name="rotor_4_joint" type="fixed">
    <parent link="base_link"/><child link="rotor_4"/>
    <origin xyz="-0.088388 0.088388 0.02" rpy="0 0 0"/>
  </joint>

  <!-- MPU6050-class IMU at the centre of mass, axes as base_link. -->
  <link name="imu"/>
  <joint name="imu_joint" type="fixed">
    <parent link="base_link"/><child link="imu"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- Downward camera, 30 mm below the centre. Optical frame: z out of the lens (down),
       x right in the image (= -y of base_link), y down in the image (= -x of base_link),
       so the vehicle's forward direction is up in the image. -->
  <link name="camera">
    <visual><geometry><box size="0.02 0.02 0.02"/></geometry></visual>
  </link>
  <joint name="camera_joint" type="fixed">
    <parent link="base_link"/><child link="camera"/>
    <origin xyz="0 0 -0.03" rpy="3.14159265358979 0 -1.57079632679490"/>
  </joint>
</robot>
