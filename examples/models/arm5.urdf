<?xml version="1.0"?>
<!-- A five-joint arm under the vehicle: a yaw turret, shoulder and elbow pitch, a forearm
     roll and a wrist pitch, uniform rods of 0.5 kg/m hanging along -z at zero (3, 10, 8, 6
     and 5 cm; 0.16 kg in all). The tip is the end of the last rod. -->
<robot name="arm5">
  <link name="vehicle"/>
  <joint name="yaw" type="revolute">
    <parent link="vehicle"/><child link="turret"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <link name="turret">
    <inertial><origin xyz="0 0 -0.015"/><mass value="0.015"/>
      <inertia ixx="1.125e-06" ixy="0" ixz="0" iyy="1.125e-06" iyz="0" izz="7.5e-07"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/><child link="upper"/>
    <origin xyz="0 0 -0.03"/><axis xyz="0 -1 0"/>
  </joint>
  <link name="upper">
    <inertial><origin xyz="0 0 -0.05"/><mass value="0.05"/>
      <inertia ixx="4.16667e-05" ixy="0" ixz="0" iyy="4.16667e-05" iyz="0" izz="2.5e-06"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="middle"/>
    <origin xyz="0 0 -0.1"/><axis xyz="0 -1 0"/>
  </joint>
  <link name="middle">
    <inertial><origin xyz="0 0 -0.04"/><mass value="0.04"/>
      <inertia ixx="2.13333e-05" ixy="0" ixz="0" iyy="2.13333e-05" iyz="0" izz="2e-06"/></inertial>
  </link>
  <joint name="roll" type="revolute">
    <parent link="middle"/><child link="fore"/>
    <origin xyz="0 0 -0.08"/><axis xyz="1 0 0"/>
  </joint>
  <link name="fore">
    <inertial><origin xyz="0 0 -0.03"/><mass value="0.03"/>
      <inertia ixx="9e-06" ixy="0" ixz="0" iyy="9e-06" iyz="0" izz="1.5e-06"/></inertial>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="fore"/><child link="hand"/>
    <origin xyz="0 0 -0.06"/><axis xyz="0 -1 0"/>
  </joint>
  <link name="hand">
    <inertial><origin xyz="0 0 -0.025"/><mass value="0.025"/>
      <inertia ixx="5.20833e-06" ixy="0" ixz="0" iyy="5.20833e-06" iyz="0" izz="1.25e-06"/></inertial>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="hand"/><child link="tip"/><origin xyz="0 0 -0.05"/>
  </joint>
  <link name="tip"/>
</robot>
