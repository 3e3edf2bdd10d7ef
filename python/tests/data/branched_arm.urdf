<?xml version="1.0"?>
<!-- A branched test arm: a yaw-pitch-pitch chain (revolute, revolute, continuous) ending in a
     massless tip, a prismatic rail on the vehicle, fixed joints carrying mass (sensor, camera)
     and rotated inertial frames everywhere. Bodies in depth-first order:
     1 turret (yaw), 2 upper (shoulder, + sensor), 3 fore (elbow), 4 rail (slide). -->
<robot name="branched">
  <link name="body">
    <inertial>
      <origin xyz="0 0 0.01"/>
      <mass value="0.5"/>
      <inertia ixx="2e-3" ixy="0" ixz="0" iyy="2e-3" iyz="0" izz="3e-3"/>
    </inertial>
  </link>
  <joint name="camera_mount" type="fixed">
    <parent link="body"/>
    <child link="camera"/>
    <origin xyz="0.1 0 -0.02" rpy="0 0.3 0"/>
  </joint>
  <link name="camera">
    <inertial>
      <origin xyz="0.01 0 0" rpy="0 0 0.2"/>
      <mass value="0.05"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="2e-5"/>
    </inertial>
  </link>
  <joint name="yaw" type="revolute">
    <parent link="body"/>
    <child link="turret"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="5"/>
  </joint>
  <link name="turret">
    <inertial>
      <origin xyz="0.01 0 -0.02" rpy="0.1 0.2 0.3"/>
      <mass value="0.08"/>
      <inertia ixx="1e-4" ixy="1e-5" ixz="-2e-6" iyy="2e-4" iyz="3e-6" izz="1.5e-4"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/>
    <child link="upper"/>
    <origin xyz="0.02 0 -0.03" rpy="0.2 -0.1 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0.5"/>
      <mass value="0.12"/>
      <inertia ixx="4e-4" ixy="0" ixz="0" iyy="4e-4" iyz="0" izz="2e-5"/>
    </inertial>
  </link>
  <joint name="sensor_mount" type="fixed">
    <parent link="upper"/>
    <child link="sensor"/>
    <origin xyz="0.03 0 -0.15" rpy="0.5 0 1.0"/>
  </joint>
  <link name="sensor">
    <inertial>
      <origin xyz="0.01 0.02 0" rpy="0.3 0.2 0.1"/>
      <mass value="0.04"/>
      <inertia ixx="3e-5" ixy="1e-6" ixz="0" iyy="2e-5" iyz="0" izz="2.5e-5"/>
    </inertial>
  </link>
  <joint name="elbow" type="continuous">
    <parent link="upper"/>
    <child link="fore"/>
    <origin xyz="0 0 -0.2"/>
    <axis xyz="0 0.6 0.8"/>
  </joint>
  <link name="fore">
    <inertial>
      <origin xyz="0 0 -0.08"/>
      <mass value="0.07"/>
      <inertia ixx="1.5e-4" ixy="0" ixz="0" iyy="1.5e-4" iyz="0" izz="1e-5"/>
    </inertial>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="fore"/>
    <child link="tip"/>
    <origin xyz="0 0 -0.16"/>
  </joint>
  <link name="tip"/>
  <joint name="slide" type="prismatic">
    <parent link="body"/>
    <child link="rail"/>
    <origin xyz="-0.05 0 -0.04"/>
    <axis xyz="1 0 0"/>
  </joint>
  <link name="rail">
    <inertial>
      <mass value="0.03"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/>
    </inertial>
  </link>
</robot>
