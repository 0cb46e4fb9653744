<?xml version="1.0"?>
<!-- stance's own quadruped ("stance_quadruped"): 12 actuated joints, sphere feet,
     15.6 kg in all (base 8.0 kg, each leg 1.9 kg). Dimensions and masses are
     those of a small electric quadruped; see docs/stand-config.md.
     Joints per leg: HAA (hip abduction, x axis), HFE (hip flexion, y axis),
     KFE (knee, y axis); legs LF, RF, LH, RH. Knees point backwards. -->
<robot name="stance_quadruped">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="8.0"/>
      <inertia ixx="0.0619" ixy="0" ixz="0" iyy="0.1763" iyz="0" izz="0.2189"/>
    </inertial>
    <visual><geometry><box size="0.50 0.28 0.12"/></geometry></visual>
    <collision><geometry><box size="0.50 0.28 0.12"/></geometry></collision>
  </link>
  <joint name="imu_joint" type="fixed">
    <parent link="base"/>
    <child link="imu_link"/>
    <origin xyz="0 0 0.03" rpy="0 0 0"/>
  </joint>
  <link name="imu_link"/>
  <!-- LF leg -->
  <joint name="LF_HAA" type="revolute">
    <parent link="base"/>
    <child link="LF_hip"/>
    <origin xyz="0.22 0.09 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="25" velocity="20"/>
  </joint>
  <link name="LF_hip">
    <inertial>
      <origin xyz="0 0.04 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0006"/>
    </inertial>
    <visual><geometry><cylinder radius="0.04" length="0.06"/></geometry></visual>
  </link>
  <joint name="LF_HFE" type="revolute">
    <parent link="LF_hip"/>
    <child link="LF_thigh"/>
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="2.6" effort="25" velocity="20"/>
  </joint>
  <link name="LF_thigh">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0050" ixy="0" ixz="0" iyy="0.0050" iyz="0" izz="0.0008"/>
    </inertial>
    <visual><origin xyz="0 0 -0.11"/><geometry><box size="0.04 0.04 0.22"/></geometry></visual>
  </link>
  <joint name="LF_KFE" type="revolute">
    <parent link="LF_thigh"/>
    <child link="LF_shank"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7" upper="-0.3" effort="35" velocity="20"/>
  </joint>
  <link name="LF_shank">
    <inertial>
      <origin xyz="0 0 -0.10" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0010" ixy="0" ixz="0" iyy="0.0010" iyz="0" izz="0.0001"/>
    </inertial>
    <visual><origin xyz="0 0 -0.11"/><geometry><box size="0.025 0.025 0.22"/></geometry></visual>
  </link>
  <joint name="LF_foot_fixed" type="fixed">
    <parent link="LF_shank"/>
    <child link="LF_foot"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
  </joint>
  <link name="LF_foot">
    <inertial>
      <mass value="0.05"/>
      <inertia ixx="0.000008" ixy="0" ixz="0" iyy="0.000008" iyz="0" izz="0.000008"/>
    </inertial>
    <visual><geometry><sphere radius="0.02"/></geometry></visual>
    <collision><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <!-- RF leg -->
  <joint name="RF_HAA" type="revolute">
    <parent link="base"/>
    <child link="RF_hip"/>
    <origin xyz="0.22 -0.09 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="25" velocity="20"/>
  </joint>
  <link name="RF_hip">
    <inertial>
      <origin xyz="0 -0.04 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0006"/>
    </inertial>
    <visual><geometry><cylinder radius="0.04" length="0.06"/></geometry></visual>
  </link>
  <joint name="RF_HFE" type="revolute">
    <parent link="RF_hip"/>
    <child link="RF_thigh"/>
    <origin xyz="0 -0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="2.6" effort="25" velocity="20"/>
  </joint>
  <link name="RF_thigh">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0050" ixy="0" ixz="0" iyy="0.0050" iyz="0" izz="0.0008"/>
    </inertial>
    <visual><origin xyz="0 0 -0.11"/><geometry><box size="0.04 0.04 0.22"/></geometry></visual>
  </link>
  <joint name="RF_KFE" type="revolute">
    <parent link="RF_thigh"/>
    <child link="RF_shank"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7" upper="-0.3" effort="35" velocity="20"/>
  </joint>
  <link name="RF_shank">
    <inertial>
      <origin xyz="0 0 -0.10" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0010" ixy="0" ixz="0" iyy="0.0010" iyz="0" izz="0.0001"/>
    </inertial>
    <visual><origin xyz="0 0 -0.11"/><geometry><box size="0.025 0.025 0.22"/></geometry></visual>
  </link>
  <joint name="RF_foot_fixed" type="fixed">
    <parent link="RF_shank"/>
    <child link="RF_foot"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
  </joint>
  <link name="RF_foot">
    <inertial>
      <mass value="0.05"/>
      <inertia ixx="0.000008" ixy="0" ixz="0" iyy="0.000008" iyz="0" izz="0.000008"/>
    </inertial>
    <visual><geometry><sphere radius="0.02"/></geometry></visual>
    <collision><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <!-- LH leg -->
  <joint name="LH_HAA" type="revolute">
    <parent link="base"/>
    <child link="LH_hip"/>
    <origin xyz="-0.22 0.09 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="25" velocity="20"/>
  </joint>
  <link name="LH_hip">
    <inertial>
      <origin xyz="0 0.04 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0006"/>
    </inertial>
    <visual><geometry><cylinder radius="0.04" length="0.06"/></geometry></visual>
  </link>
  <joint name="LH_HFE" type="revolute">
    <parent link="LH_hip"/>
    <child link="LH_thigh"/>
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="2.6" effort="25" velocity="20"/>
  </joint>
  <link name="LH_thigh">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0050" ixy="0" ixz="0" iyy="0.0050" iyz="0" izz="0.0008"/>
    </inertial>
    <visual><origin xyz="0 0 -0.11"/><geometry><box size="0.04 0.04 0.22"/></geometry></visual>
  </link>
  <joint name="LH_KFE" type="revolute">
    <parent link="LH_thigh"/>
    <child link="LH_shank"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7" upper="-0.3" effort="35" velocity="20"/>
  </joint>
  <link name="LH_shank">
    <inertial>
      <origin xyz="0 0 -0.10" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0010" ixy="0" ixz="0" iyy="0.0010" iyz="0" izz="0.0001"/>
    </inertial>
    <visual><origin xyz="0 0 -0.11"/><geometry><box size="0.025 0.025 0.22"/></geometry></visual>
  </link>
  <joint name="LH_foot_fixed" type="fixed">
    <parent link="LH_shank"/>
    <child link="LH_foot"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
  </joint>
  <link name="LH_foot">
    <inertial>
      <mass value="0.05"/>
      <inertia ixx="0.000008" ixy="0" ixz="0" iyy="0.000008" iyz="0" izz="0.000008"/>
    </inertial>
    <visual><geometry><sphere radius="0.02"/></geometry></visual>
    <collision><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <!-- RH leg -->
  <joint name="RH_HAA" type="revolute">
    <parent link="base"/>
    <child link="RH_hip"/>
    <origin xyz="-0.22 -0.09 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="25" velocity="20"/>
  </joint>
  <link name="RH_hip">
    <inertial>
      <origin xyz="0 -0.04 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0006"/>
    </inertial>
    <visual><geometry><cylinder radius="0.04" length="0.06"/></geometry></visual>
  </link>
  <joint name="RH_HFE" type="revolute">
    <parent link="RH_hip"/>
    <child link="RH_thigh"/>
    <origin xyz="0 -0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="2.6" effort="25" velocity="20"/>
  </joint>
  <link name="RH_thigh">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0050" ixy="0" ixz="0" iyy="0.0050" iyz="0" izz="0.0008"/>
    </inertial>
    <visual><origin xyz="0 0 -0.11"/><geometry><box size="0.04 0.04 0.22"/></geometry></visual>
  </link>
  <joint name="RH_KFE" type="revolute">
    <parent link="RH_thigh"/>
    <child link="RH_shank"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7" upper="-0.3" effort="35" velocity="20"/>
  </joint>
  <link name="RH_shank">
    <inertial>
      <origin xyz="0 0 -0.10" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0010" ixy="0" ixz="0" iyy="0.0010" iyz="0" izz="0.0001"/>
    </inertial>
    <visual><origin xyz="0 0 -0.11"/><geometry><box size="0.025 0.025 0.22"/></geometry></visual>
  </link>
  <joint name="RH_foot_fixed" type="fixed">
    <parent link="RH_shank"/>
    <child link="RH_foot"/>
    <origin xyz="0 0 -0.22" rpy="0 0 0"/>
  </joint>
  <link name="RH_foot">
    <inertial>
      <mass value="0.05"/>
      <inertia ixx="0.000008" ixy="0" ixz="0" iyy="0.000008" iyz="0" izz="0.000008"/>
    </inertial>
    <visual><geometry><sphere radius="0.02"/></geometry></visual>
    <collision><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
</robot>
