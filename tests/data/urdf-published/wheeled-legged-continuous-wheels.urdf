<?xml version="1.0" ?>
<!-- B2W/Go2W-like wheeled-legged robot: a continuous wheel joint without limits at each foot, fixed joints with zero axes; X forward, Z up. -->
<robot name="wheeled_legged">
  <gazebo><plugin filename="libgazebo_ros_control.so" name="gazebo_ros_control"><robotNamespace>/robot</robotNamespace></plugin></gazebo>
  <link name="base"/>
  <link name="trunk">
    <visual>
      <geometry><mesh filename="package://go1_description/meshes/trunk.dae" scale="1 1 1"/></geometry>
    </visual>
  </link>
  <joint name="floating_base" type="fixed">
    <parent link="base"/>
    <child link="trunk"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 0 0"/>
  </joint>
  <link name="imu_link"/>
  <joint name="imu_joint" type="fixed">
    <parent link="trunk"/>
    <child link="imu_link"/>
    <origin xyz="-0.01592 -0.06659 -0.00617" rpy="0 0 0"/>
    <axis xyz="0 0 0"/>
  </joint>
  <link name="FL_hip"/>
  <link name="FL_thigh"/>
  <link name="FL_calf"/>
  <link name="FL_foot"/>
  <joint name="FL_hip_joint" type="revolute">
    <parent link="trunk"/>
    <child link="FL_hip"/>
    <origin xyz="0.1881 0.04675 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" lower="-0.863" upper="0.863" velocity="7.5"/>
  </joint>
  <joint name="FL_thigh_joint" type="revolute">
    <parent link="FL_hip"/>
    <child link="FL_thigh"/>
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="80" lower="-0.686" upper="4.501" velocity="7.5"/>
  </joint>
  <joint name="FL_calf_joint" type="revolute">
    <parent link="FL_thigh"/>
    <child link="FL_calf"/>
    <origin xyz="0 0 -0.35" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="80" lower="-2.818" upper="-0.888" velocity="7.5"/>
  </joint>
  <joint name="FL_foot_joint" type="continuous">
    <parent link="FL_calf"/>
    <child link="FL_foot"/>
    <origin xyz="0 0.0355 -0.35" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="FL_calf_protector"/>
  <joint name="FL_calf_protector_joint" type="fixed">
    <parent link="FL_calf"/>
    <child link="FL_calf_protector"/>
    <origin xyz="0.02 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 0 0"/>
  </joint>
  <transmission name="FL_calf_tran">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="FL_calf_joint"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="FL_calf_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="FL_calf"><mu1>0.2</mu1><mu2>0.2</mu2></gazebo>
  <link name="FR_hip"/>
  <link name="FR_thigh"/>
  <link name="FR_calf"/>
  <link name="FR_foot"/>
  <joint name="FR_hip_joint" type="revolute">
    <parent link="trunk"/>
    <child link="FR_hip"/>
    <origin xyz="0.1881 -0.04675 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" lower="-0.863" upper="0.863" velocity="7.5"/>
  </joint>
  <joint name="FR_thigh_joint" type="revolute">
    <parent link="FR_hip"/>
    <child link="FR_thigh"/>
    <origin xyz="0 -0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="80" lower="-0.686" upper="4.501" velocity="7.5"/>
  </joint>
  <joint name="FR_calf_joint" type="revolute">
    <parent link="FR_thigh"/>
    <child link="FR_calf"/>
    <origin xyz="0 0 -0.35" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="80" lower="-2.818" upper="-0.888" velocity="7.5"/>
  </joint>
  <joint name="FR_foot_joint" type="continuous">
    <parent link="FR_calf"/>
    <child link="FR_foot"/>
    <origin xyz="0 -0.0355 -0.35" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="FR_calf_protector"/>
  <joint name="FR_calf_protector_joint" type="fixed">
    <parent link="FR_calf"/>
    <child link="FR_calf_protector"/>
    <origin xyz="0.02 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 0 0"/>
  </joint>
  <transmission name="FR_calf_tran">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="FR_calf_joint"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="FR_calf_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="FR_calf"><mu1>0.2</mu1><mu2>0.2</mu2></gazebo>
  <link name="RL_hip"/>
  <link name="RL_thigh"/>
  <link name="RL_calf"/>
  <link name="RL_foot"/>
  <joint name="RL_hip_joint" type="revolute">
    <parent link="trunk"/>
    <child link="RL_hip"/>
    <origin xyz="-0.1881 0.04675 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" lower="-0.863" upper="0.863" velocity="7.5"/>
  </joint>
  <joint name="RL_thigh_joint" type="revolute">
    <parent link="RL_hip"/>
    <child link="RL_thigh"/>
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="80" lower="-0.686" upper="4.501" velocity="7.5"/>
  </joint>
  <joint name="RL_calf_joint" type="revolute">
    <parent link="RL_thigh"/>
    <child link="RL_calf"/>
    <origin xyz="0 0 -0.35" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="80" lower="-2.818" upper="-0.888" velocity="7.5"/>
  </joint>
  <joint name="RL_foot_joint" type="continuous">
    <parent link="RL_calf"/>
    <child link="RL_foot"/>
    <origin xyz="0 0.0355 -0.35" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="RL_calf_protector"/>
  <joint name="RL_calf_protector_joint" type="fixed">
    <parent link="RL_calf"/>
    <child link="RL_calf_protector"/>
    <origin xyz="0.02 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 0 0"/>
  </joint>
  <transmission name="RL_calf_tran">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="RL_calf_joint"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="RL_calf_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="RL_calf"><mu1>0.2</mu1><mu2>0.2</mu2></gazebo>
  <link name="RR_hip"/>
  <link name="RR_thigh"/>
  <link name="RR_calf"/>
  <link name="RR_foot"/>
  <joint name="RR_hip_joint" type="revolute">
    <parent link="trunk"/>
    <child link="RR_hip"/>
    <origin xyz="-0.1881 -0.04675 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" lower="-0.863" upper="0.863" velocity="7.5"/>
  </joint>
  <joint name="RR_thigh_joint" type="revolute">
    <parent link="RR_hip"/>
    <child link="RR_thigh"/>
    <origin xyz="0 -0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="80" lower="-0.686" upper="4.501" velocity="7.5"/>
  </joint>
  <joint name="RR_calf_joint" type="revolute">
    <parent link="RR_thigh"/>
    <child link="RR_calf"/>
    <origin xyz="0 0 -0.35" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="80" lower="-2.818" upper="-0.888" velocity="7.5"/>
  </joint>
  <joint name="RR_foot_joint" type="continuous">
    <parent link="RR_calf"/>
    <child link="RR_foot"/>
    <origin xyz="0 -0.0355 -0.35" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="RR_calf_protector"/>
  <joint name="RR_calf_protector_joint" type="fixed">
    <parent link="RR_calf"/>
    <child link="RR_calf_protector"/>
    <origin xyz="0.02 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 0 0"/>
  </joint>
  <transmission name="RR_calf_tran">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="RR_calf_joint"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="RR_calf_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="RR_calf"><mu1>0.2</mu1><mu2>0.2</mu2></gazebo>
</robot>
