<?xml version="1.0"?>
<!-- Test robot (issue 15): thighs whose CAD inertia is not positive definite. -->
<robot name="non_pd_link">
  <link name="trunk">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="6"/>
      <inertia ixx="0.05625" ixy="0" ixz="0" iyy="0.13625" iyz="0" izz="0.17"/>
    </inertial>
  </link>
  <joint name="LF_HAA" type="revolute">
    <parent link="trunk"/><child link="LF_hip"/>
    <origin xyz="0.2 0.15 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="30" velocity="20"/>
  </joint>
  <link name="LF_hip">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="LF_HFE" type="revolute">
    <parent link="LF_hip"/><child link="LF_thigh"/>
    <origin xyz="0 0.05 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="30" velocity="20"/>
  </joint>
  <link name="LF_thigh">
    <inertial>
      <origin xyz="0 0 -0.1"/>
      <mass value="1"/>
      <inertia ixx="0.00048" ixy="0.0005" ixz="0" iyy="0.00048" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="LF_KFE" type="revolute">
    <parent link="LF_thigh"/><child link="LF_shank"/>
    <origin xyz="0 0 -0.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7" upper="-0.3" effort="40" velocity="20"/>
  </joint>
  <link name="LF_shank">
    <inertial>
      <origin xyz="0 0 -0.1"/>
      <mass value="0.25"/>
      <inertia ixx="0.0009" ixy="0" ixz="0" iyy="0.0009" iyz="0" izz="5e-05"/>
    </inertial>
  </link>
  <joint name="LF_ankle" type="fixed">
    <parent link="LF_shank"/><child link="LF_foot"/>
    <origin xyz="0 0 -0.2"/>
  </joint>
  <link name="LF_foot">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="8e-06" ixy="0" ixz="0" iyy="8e-06" iyz="0" izz="8e-06"/>
    </inertial>
    <collision><origin xyz="0 0 0"/><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <joint name="RF_HAA" type="revolute">
    <parent link="trunk"/><child link="RF_hip"/>
    <origin xyz="0.2 -0.15 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="30" velocity="20"/>
  </joint>
  <link name="RF_hip">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="RF_HFE" type="revolute">
    <parent link="RF_hip"/><child link="RF_thigh"/>
    <origin xyz="0 -0.05 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="30" velocity="20"/>
  </joint>
  <link name="RF_thigh">
    <inertial>
      <origin xyz="0 0 -0.1"/>
      <mass value="1"/>
      <inertia ixx="0.00048" ixy="0.0005" ixz="0" iyy="0.00048" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="RF_KFE" type="revolute">
    <parent link="RF_thigh"/><child link="RF_shank"/>
    <origin xyz="0 0 -0.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7" upper="-0.3" effort="40" velocity="20"/>
  </joint>
  <link name="RF_shank">
    <inertial>
      <origin xyz="0 0 -0.1"/>
      <mass value="0.25"/>
      <inertia ixx="0.0009" ixy="0" ixz="0" iyy="0.0009" iyz="0" izz="5e-05"/>
    </inertial>
  </link>
  <joint name="RF_ankle" type="fixed">
    <parent link="RF_shank"/><child link="RF_foot"/>
    <origin xyz="0 0 -0.2"/>
  </joint>
  <link name="RF_foot">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="8e-06" ixy="0" ixz="0" iyy="8e-06" iyz="0" izz="8e-06"/>
    </inertial>
    <collision><origin xyz="0 0 0"/><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <joint name="LH_HAA" type="revolute">
    <parent link="trunk"/><child link="LH_hip"/>
    <origin xyz="-0.2 0.15 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="30" velocity="20"/>
  </joint>
  <link name="LH_hip">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="LH_HFE" type="revolute">
    <parent link="LH_hip"/><child link="LH_thigh"/>
    <origin xyz="0 0.05 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="30" velocity="20"/>
  </joint>
  <link name="LH_thigh">
    <inertial>
      <origin xyz="0 0 -0.1"/>
      <mass value="1"/>
      <inertia ixx="0.00048" ixy="0.0005" ixz="0" iyy="0.00048" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="LH_KFE" type="revolute">
    <parent link="LH_thigh"/><child link="LH_shank"/>
    <origin xyz="0 0 -0.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7" upper="-0.3" effort="40" velocity="20"/>
  </joint>
  <link name="LH_shank">
    <inertial>
      <origin xyz="0 0 -0.1"/>
      <mass value="0.25"/>
      <inertia ixx="0.0009" ixy="0" ixz="0" iyy="0.0009" iyz="0" izz="5e-05"/>
    </inertial>
  </link>
  <joint name="LH_ankle" type="fixed">
    <parent link="LH_shank"/><child link="LH_foot"/>
    <origin xyz="0 0 -0.2"/>
  </joint>
  <link name="LH_foot">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="8e-06" ixy="0" ixz="0" iyy="8e-06" iyz="0" izz="8e-06"/>
    </inertial>
    <collision><origin xyz="0 0 0"/><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <joint name="RH_HAA" type="revolute">
    <parent link="trunk"/><child link="RH_hip"/>
    <origin xyz="-0.2 -0.15 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.8" effort="30" velocity="20"/>
  </joint>
  <link name="RH_hip">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="RH_HFE" type="revolute">
    <parent link="RH_hip"/><child link="RH_thigh"/>
    <origin xyz="0 -0.05 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="30" velocity="20"/>
  </joint>
  <link name="RH_thigh">
    <inertial>
      <origin xyz="0 0 -0.1"/>
      <mass value="1"/>
      <inertia ixx="0.00048" ixy="0.0005" ixz="0" iyy="0.00048" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="RH_KFE" type="revolute">
    <parent link="RH_thigh"/><child link="RH_shank"/>
    <origin xyz="0 0 -0.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7" upper="-0.3" effort="40" velocity="20"/>
  </joint>
  <link name="RH_shank">
    <inertial>
      <origin xyz="0 0 -0.1"/>
      <mass value="0.25"/>
      <inertia ixx="0.0009" ixy="0" ixz="0" iyy="0.0009" iyz="0" izz="5e-05"/>
    </inertial>
  </link>
  <joint name="RH_ankle" type="fixed">
    <parent link="RH_shank"/><child link="RH_foot"/>
    <origin xyz="0 0 -0.2"/>
  </joint>
  <link name="RH_foot">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="8e-06" ixy="0" ixz="0" iyy="8e-06" iyz="0" izz="8e-06"/>
    </inertial>
    <collision><origin xyz="0 0 0"/><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
</robot>
