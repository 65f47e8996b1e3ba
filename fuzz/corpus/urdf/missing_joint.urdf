<?xml version="1.0"?>
<robot name="exo_skeleton">
  <link name="torso"><inertial><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="l_hip_frontal" type="revolute"><parent link="torso"/><child link="l_hip_frontal_link"/><origin xyz="0 0.1 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-1.5" upper="1.5" effort="200" velocity="5"/></joint>
  <link name="l_hip_frontal_link"><inertial><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="l_hip_transverse" type="revolute"><parent link="l_hip_frontal_link"/><child link="l_hip_transverse_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" effort="200" velocity="5"/></joint>
  <link name="l_hip_transverse_link"><inertial><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="l_hip_sagittal" type="revolute"><parent link="l_hip_transverse_link"/><child link="l_hip_sagittal_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="200" velocity="5"/></joint>
  <link name="l_hip_sagittal_link"><inertial><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="l_ankle_sagittal" type="revolute"><parent link="l_hip_sagittal_link"/><child link="l_ankle_sagittal_link"/><origin xyz="0 0 -0.45" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="200" velocity="5"/></joint>
  <link name="l_ankle_sagittal_link"><inertial><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="l_ankle_henke" type="revolute"><parent link="l_ankle_sagittal_link"/><child link="l_ankle_henke_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0.788 0 0.616"/><limit lower="-1.5" upper="1.5" effort="200" velocity="5"/></joint>
  <link name="l_ankle_henke_link"><inertial><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="r_hip_frontal" type="revolute"><parent link="torso"/><child link="r_hip_frontal_link"/><origin xyz="0 -0.1 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-1.5" upper="1.5" effort="200" velocity="5"/></joint>
  <link name="r_hip_frontal_link"><inertial><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="r_hip_transverse" type="revolute"><parent link="r_hip_frontal_link"/><child link="r_hip_transverse_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" effort="200" velocity="5"/></joint>
  <link name="r_hip_transverse_link"><inertial><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="r_hip_sagittal" type="revolute"><parent link="r_hip_transverse_link"/><child link="r_hip_sagittal_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="200" velocity="5"/></joint>
  <link name="r_hip_sagittal_link"><inertial><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="r_knee" type="revolute"><parent link="r_hip_sagittal_link"/><child link="r_knee_link"/><origin xyz="0 0 -0.45" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="200" velocity="5"/></joint>
  <link name="r_knee_link"><inertial><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="r_ankle_sagittal" type="revolute"><parent link="r_knee_link"/><child link="r_ankle_sagittal_link"/><origin xyz="0 0 -0.45" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="200" velocity="5"/></joint>
  <link name="r_ankle_sagittal_link"><inertial><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="r_ankle_henke" type="revolute"><parent link="r_ankle_sagittal_link"/><child link="r_ankle_henke_link"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0.788 0 0.616"/><limit lower="-1.5" upper="1.5" effort="200" velocity="5"/></joint>
  <link name="r_ankle_henke_link"><inertial><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>
