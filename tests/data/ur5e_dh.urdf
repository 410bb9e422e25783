<?xml version="1.0"?>
<!-- The UR5e of REFERENCE §3 (Universal Robots' DH table and masses, the CAD
     inertias of UR's ROS 2 physical_parameters.yaml) written as a URDF whose link
     frames are the DH joint frames J_i = {i-1}·Rz(q_i); see tests/data/README.md.
     Written for gic's tests; not UR's ur_description (which has other frames). -->
<robot name="ur5e_dh">
  <link name="base"/>
  <link name="link1">
    <!-- DH frame {1} is this frame moved by Tz(0.1625) Tx(0) Rx(pi/2); COM and inertia axes are given here in this frame. -->
    <inertial>
      <origin xyz="0 -0.00193 0.13689" rpy="0 0 0"/>
      <mass value="3.761"/>
      <inertia ixx="0.0070021" ixy="1.053e-05" ixz="7.3e-07" iyy="0.00657286" iyz="-0.00049994" izz="0.00648091"/>
    </inertial>
  </link>
  <link name="link2">
    <!-- DH frame {2} is this frame moved by Tz(0) Tx(-0.425) Rx(0); COM and inertia axes are given here in this frame. -->
    <inertial>
      <origin xyz="-0.2125 0 0.11336" rpy="0 0 0"/>
      <mass value="8.058"/>
      <inertia ixx="0.01505885" ixy="-5.4e-05" ixz="5.63e-06" iyy="0.33388086" iyz="-1.81e-06" izz="0.33247207"/>
    </inertial>
  </link>
  <link name="link3">
    <!-- DH frame {3} is this frame moved by Tz(0) Tx(-0.3922) Rx(0); COM and inertia axes are given here in this frame. -->
    <inertial>
      <origin xyz="-0.2422 0 0.0265" rpy="0 0 0"/>
      <mass value="2.846"/>
      <inertia ixx="0.00399632" ixy="-1.365e-05" ixz="0.00137272" iyy="0.07879254" iyz="-6.6e-06" izz="0.0784851"/>
    </inertial>
  </link>
  <link name="link4">
    <!-- DH frame {4} is this frame moved by Tz(0.1333) Tx(0) Rx(pi/2); COM and inertia axes are given here in this frame. -->
    <inertial>
      <origin xyz="0 -0.01634 0.1315" rpy="0 0 0"/>
      <mass value="1.37"/>
      <inertia ixx="0.00165491" ixy="4.38e-06" ixz="-2.82e-06" iyy="0.00126279" iyz="-0.00010157" izz="0.00135962"/>
    </inertial>
  </link>
  <link name="link5">
    <!-- DH frame {5} is this frame moved by Tz(0.0997) Tx(0) Rx(-pi/2); COM and inertia axes are given here in this frame. -->
    <inertial>
      <origin xyz="0 0.01634 0.0979" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.00135617" ixy="4.44e-06" ixz="2.74e-06" iyy="0.00096614" iyz="5.048e-05" izz="0.00127827"/>
    </inertial>
  </link>
  <link name="link6">
    <!-- DH frame {6} is this frame moved by Tz(0.0996) Tx(0) Rx(0); COM and inertia axes are given here in this frame. -->
    <inertial>
      <origin xyz="0 0 0.098441" rpy="0 0 0"/>
      <mass value="0.365"/>
      <inertia ixx="0.00018694" ixy="6e-08" ixz="-1.7e-07" iyy="0.00018908" iyz="-9.2e-07" izz="0.00025756"/>
    </inertial>
  </link>
  <link name="flange"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.1625" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="-0.3922 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.1333" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.0997" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <!-- The flange is DH frame {6}: the last DH step Tz(d6) Tx(a6) Rx(alpha6). -->
  <joint name="flange_joint" type="fixed">
    <parent link="link6"/>
    <child link="flange"/>
    <origin xyz="0 0 0.0996" rpy="0 0 0"/>
  </joint>
</robot>
