<?xml version="1.0" encoding="utf-8"?>
<!-- ANYmal-like quadruped: X forward, Z up; each actuator frame turned by rpy on fixed joints so that its axis is x; hip offsets along y and x. -->
<robot name="quadruped_hip_offsets">
  <link name="base">
    <visual>
      <geometry><mesh filename="package://anymal_c_simple_description/meshes/base.dae" scale="1 1 1"/></geometry>
    </visual>
  </link>
  <link name="base_inertia"/>
  <joint name="base_to_base_inertia" type="fixed">
    <parent link="base"/>
    <child link="base_inertia"/>
    <origin xyz="0 0 0"/>
  </joint>
  <link name="LF_HIP"/>
  <link name="LF_hip_fixed"/>
  <link name="LF_HFE_frame"/>
  <link name="LF_THIGH"/>
  <link name="LF_thigh_fixed"/>
  <link name="LF_KFE_frame"/>
  <link name="LF_SHANK"/>
  <link name="LF_shank_fixed"/>
  <link name="LF_FOOT"/>
  <!-- LF leg -->
  <joint name="LF_HAA" type="revolute">
    <parent link="base"/>
    <child link="LF_HIP"/>
    <origin xyz="0.2999 0.104 0.0" rpy="2.61799387799 0 0.0"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" lower="-0.72" upper="0.49" velocity="7.5"/>
  </joint>
  <joint name="LF_HIP_LF_hip_fixed" type="fixed">
    <parent link="LF_HIP"/>
    <child link="LF_hip_fixed"/>
    <origin xyz="0 0 0" rpy="-2.61799387799 0 0.0"/>
  </joint>
  <joint name="LF_hip_fixed_LF_HFE" type="fixed">
    <parent link="LF_hip_fixed"/>
    <child link="LF_HFE_frame"/>
    <origin xyz="0.0599 0.08381 0.0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="LF_HFE" type="revolute">
    <parent link="LF_HFE_frame"/>
    <child link="LF_THIGH"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" lower="-9.42" upper="9.42" velocity="7.5"/>
  </joint>
  <joint name="LF_THIGH_LF_thigh_fixed" type="fixed">
    <parent link="LF_THIGH"/>
    <child link="LF_thigh_fixed"/>
    <origin xyz="0 0 0" rpy="0 0 -1.5707963267948966"/>
  </joint>
  <joint name="LF_thigh_fixed_LF_KFE" type="fixed">
    <parent link="LF_thigh_fixed"/>
    <child link="LF_KFE_frame"/>
    <origin xyz="0.0 0.1003 -0.285" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="LF_KFE" type="revolute">
    <parent link="LF_KFE_frame"/>
    <child link="LF_SHANK"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" lower="-9.42" upper="9.42" velocity="7.5"/>
  </joint>
  <joint name="LF_SHANK_LF_shank_fixed" type="fixed">
    <parent link="LF_SHANK"/>
    <child link="LF_shank_fixed"/>
    <origin xyz="0 0 0" rpy="0 0 -1.5707963267948966"/>
  </joint>
  <joint name="LF_shank_fixed_LF_FOOT" type="fixed">
    <parent link="LF_shank_fixed"/>
    <child link="LF_FOOT"/>
    <origin xyz="0.08795 0.01305 -0.33797"/>
  </joint>
  <link name="RF_HIP"/>
  <link name="RF_hip_fixed"/>
  <link name="RF_HFE_frame"/>
  <link name="RF_THIGH"/>
  <link name="RF_thigh_fixed"/>
  <link name="RF_KFE_frame"/>
  <link name="RF_SHANK"/>
  <link name="RF_shank_fixed"/>
  <link name="RF_FOOT"/>
  <!-- RF leg -->
  <joint name="RF_HAA" type="revolute">
    <parent link="base"/>
    <child link="RF_HIP"/>
    <origin xyz="0.2999 -0.104 0.0" rpy="2.61799387799 0 0.0"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" lower="-0.72" upper="0.49" velocity="7.5"/>
  </joint>
  <joint name="RF_HIP_RF_hip_fixed" type="fixed">
    <parent link="RF_HIP"/>
    <child link="RF_hip_fixed"/>
    <origin xyz="0 0 0" rpy="-2.61799387799 0 0.0"/>
  </joint>
  <joint name="RF_hip_fixed_RF_HFE" type="fixed">
    <parent link="RF_hip_fixed"/>
    <child link="RF_HFE_frame"/>
    <origin xyz="0.0599 -0.08381 0.0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="RF_HFE" type="revolute">
    <parent link="RF_HFE_frame"/>
    <child link="RF_THIGH"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" lower="-9.42" upper="9.42" velocity="7.5"/>
  </joint>
  <joint name="RF_THIGH_RF_thigh_fixed" type="fixed">
    <parent link="RF_THIGH"/>
    <child link="RF_thigh_fixed"/>
    <origin xyz="0 0 0" rpy="0 0 -1.5707963267948966"/>
  </joint>
  <joint name="RF_thigh_fixed_RF_KFE" type="fixed">
    <parent link="RF_thigh_fixed"/>
    <child link="RF_KFE_frame"/>
    <origin xyz="0.0 -0.1003 -0.285" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="RF_KFE" type="revolute">
    <parent link="RF_KFE_frame"/>
    <child link="RF_SHANK"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" lower="-9.42" upper="9.42" velocity="7.5"/>
  </joint>
  <joint name="RF_SHANK_RF_shank_fixed" type="fixed">
    <parent link="RF_SHANK"/>
    <child link="RF_shank_fixed"/>
    <origin xyz="0 0 0" rpy="0 0 -1.5707963267948966"/>
  </joint>
  <joint name="RF_shank_fixed_RF_FOOT" type="fixed">
    <parent link="RF_shank_fixed"/>
    <child link="RF_FOOT"/>
    <origin xyz="0.08795 -0.01305 -0.33797"/>
  </joint>
  <link name="LH_HIP"/>
  <link name="LH_hip_fixed"/>
  <link name="LH_HFE_frame"/>
  <link name="LH_THIGH"/>
  <link name="LH_thigh_fixed"/>
  <link name="LH_KFE_frame"/>
  <link name="LH_SHANK"/>
  <link name="LH_shank_fixed"/>
  <link name="LH_FOOT"/>
  <!-- LH leg -->
  <joint name="LH_HAA" type="revolute">
    <parent link="base"/>
    <child link="LH_HIP"/>
    <origin xyz="-0.2999 0.104 0.0" rpy="-2.61799387799 0 -3.14159265359"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" lower="-0.72" upper="0.49" velocity="7.5"/>
  </joint>
  <joint name="LH_HIP_LH_hip_fixed" type="fixed">
    <parent link="LH_HIP"/>
    <child link="LH_hip_fixed"/>
    <origin xyz="0 0 0" rpy="-2.61799387799 0 -3.14159265359"/>
  </joint>
  <joint name="LH_hip_fixed_LH_HFE" type="fixed">
    <parent link="LH_hip_fixed"/>
    <child link="LH_HFE_frame"/>
    <origin xyz="-0.0599 0.08381 0.0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="LH_HFE" type="revolute">
    <parent link="LH_HFE_frame"/>
    <child link="LH_THIGH"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" lower="-9.42" upper="9.42" velocity="7.5"/>
  </joint>
  <joint name="LH_THIGH_LH_thigh_fixed" type="fixed">
    <parent link="LH_THIGH"/>
    <child link="LH_thigh_fixed"/>
    <origin xyz="0 0 0" rpy="0 0 -1.5707963267948966"/>
  </joint>
  <joint name="LH_thigh_fixed_LH_KFE" type="fixed">
    <parent link="LH_thigh_fixed"/>
    <child link="LH_KFE_frame"/>
    <origin xyz="0.0 0.1003 -0.285" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="LH_KFE" type="revolute">
    <parent link="LH_KFE_frame"/>
    <child link="LH_SHANK"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" lower="-9.42" upper="9.42" velocity="7.5"/>
  </joint>
  <joint name="LH_SHANK_LH_shank_fixed" type="fixed">
    <parent link="LH_SHANK"/>
    <child link="LH_shank_fixed"/>
    <origin xyz="0 0 0" rpy="0 0 -1.5707963267948966"/>
  </joint>
  <joint name="LH_shank_fixed_LH_FOOT" type="fixed">
    <parent link="LH_shank_fixed"/>
    <child link="LH_FOOT"/>
    <origin xyz="-0.08795 0.01305 -0.33797"/>
  </joint>
  <link name="RH_HIP"/>
  <link name="RH_hip_fixed"/>
  <link name="RH_HFE_frame"/>
  <link name="RH_THIGH"/>
  <link name="RH_thigh_fixed"/>
  <link name="RH_KFE_frame"/>
  <link name="RH_SHANK"/>
  <link name="RH_shank_fixed"/>
  <link name="RH_FOOT"/>
  <!-- RH leg -->
  <joint name="RH_HAA" type="revolute">
    <parent link="base"/>
    <child link="RH_HIP"/>
    <origin xyz="-0.2999 -0.104 0.0" rpy="-2.61799387799 0 -3.14159265359"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" lower="-0.72" upper="0.49" velocity="7.5"/>
  </joint>
  <joint name="RH_HIP_RH_hip_fixed" type="fixed">
    <parent link="RH_HIP"/>
    <child link="RH_hip_fixed"/>
    <origin xyz="0 0 0" rpy="-2.61799387799 0 -3.14159265359"/>
  </joint>
  <joint name="RH_hip_fixed_RH_HFE" type="fixed">
    <parent link="RH_hip_fixed"/>
    <child link="RH_HFE_frame"/>
    <origin xyz="-0.0599 -0.08381 0.0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="RH_HFE" type="revolute">
    <parent link="RH_HFE_frame"/>
    <child link="RH_THIGH"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" lower="-9.42" upper="9.42" velocity="7.5"/>
  </joint>
  <joint name="RH_THIGH_RH_thigh_fixed" type="fixed">
    <parent link="RH_THIGH"/>
    <child link="RH_thigh_fixed"/>
    <origin xyz="0 0 0" rpy="0 0 -1.5707963267948966"/>
  </joint>
  <joint name="RH_thigh_fixed_RH_KFE" type="fixed">
    <parent link="RH_thigh_fixed"/>
    <child link="RH_KFE_frame"/>
    <origin xyz="0.0 -0.1003 -0.285" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="RH_KFE" type="revolute">
    <parent link="RH_KFE_frame"/>
    <child link="RH_SHANK"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" lower="-9.42" upper="9.42" velocity="7.5"/>
  </joint>
  <joint name="RH_SHANK_RH_shank_fixed" type="fixed">
    <parent link="RH_SHANK"/>
    <child link="RH_shank_fixed"/>
    <origin xyz="0 0 0" rpy="0 0 -1.5707963267948966"/>
  </joint>
  <joint name="RH_shank_fixed_RH_FOOT" type="fixed">
    <parent link="RH_shank_fixed"/>
    <child link="RH_FOOT"/>
    <origin xyz="-0.08795 -0.01305 -0.33797"/>
  </joint>
</robot>
