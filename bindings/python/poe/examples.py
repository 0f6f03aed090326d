"""Small models to try poe with (and that the docstrings' examples use).

>>> import poe
>>> arm = poe.Model.from_urdf_string(poe.examples.TWO_LINK_URDF)
>>> arm.joint_names
('shoulder', 'elbow')
"""
from __future__ import annotations

__all__ = ["TWO_LINK_URDF"]

#: A planar 2R arm hanging in the x-z plane: two 1 kg rods of 0.5 m, joints
#: about y, and a tool frame fixed at the tip (link "tool").
TWO_LINK_URDF = """<?xml version="1.0"?>
<robot name="two_link">
  <link name="base"/>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.25 0 0"/>
      <mass value="1"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0208" iyz="0" izz="0.0208"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0.25 0 0"/>
      <mass value="1"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0208" iyz="0" izz="0.0208"/>
    </inertial>
  </link>
  <link name="tool"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper_arm"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" velocity="4" effort="40"/>
    <dynamics damping="0.1" friction="0.2"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.5 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" velocity="6" effort="20"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="forearm"/>
    <child link="tool"/>
    <origin xyz="0.5 0 0"/>
  </joint>
</robot>
"""
