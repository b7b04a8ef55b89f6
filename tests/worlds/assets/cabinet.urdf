<?xml version="1.0"?>
<!-- A test cabinet, 0.6 x 0.5 x 0.8 m, its origin on the floor under its centre,
     its front at y = -0.25: a left-hinged door over a shelf (opens with +q about -z),
     a drawer below (slides out along -y; no <dynamics>, so it gets the scene's
     defaults). Panels 2 cm thick; 3 mm clearance around door and drawer. -->
<robot name="cabinet">
  <link name="carcass">
    <collision name="back"><origin xyz="0 0.24 0.4"/><geometry><box size="0.6 0.02 0.8"/></geometry></collision>
    <collision name="side_left"><origin xyz="-0.29 0 0.4"/><geometry><box size="0.02 0.5 0.8"/></geometry></collision>
    <collision name="side_right"><origin xyz="0.29 0 0.4"/><geometry><box size="0.02 0.5 0.8"/></geometry></collision>
    <collision name="top"><origin xyz="0 0 0.79"/><geometry><box size="0.56 0.5 0.02"/></geometry></collision>
    <collision name="bottom"><origin xyz="0 0 0.01"/><geometry><box size="0.56 0.5 0.02"/></geometry></collision>
    <collision name="shelf"><origin xyz="0 0 0.4"/><geometry><box size="0.56 0.5 0.04"/></geometry></collision>
  </link>
  <link name="door">
    <inertial>
      <origin xyz="0.277 0.01 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.0524" iyy="0.180" izz="0.128" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision name="panel"><origin xyz="0.277 0.01 0"/><geometry><box size="0.554 0.02 0.354"/></geometry></collision>
    <collision name="door_handle"><origin xyz="0.5 -0.012 0"/><geometry><box size="0.02 0.024 0.12"/></geometry></collision>
    <collision name="knob"><origin xyz="0.4 0 -0.1"/><geometry><mesh filename="meshes/knob.obj"/></geometry></collision>
  </link>
  <joint name="door_hinge" type="revolute">
    <parent link="carcass"/>
    <child link="door"/>
    <origin xyz="-0.277 -0.25 0.6"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="1.6" effort="10" velocity="3"/>
    <dynamics damping="0.2" friction="1.5"/>
  </joint>
  <link name="drawer">
    <inertial>
      <origin xyz="0 0.225 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.08" iyy="0.105" izz="0.128" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision name="box"><origin xyz="0 0.225 0"/><geometry><box size="0.554 0.45 0.334"/></geometry></collision>
    <collision name="drawer_handle"><origin xyz="0 -0.012 0"/><geometry><box size="0.16 0.024 0.02"/></geometry></collision>
  </link>
  <joint name="drawer_slide" type="prismatic">
    <parent link="carcass"/>
    <child link="drawer"/>
    <origin xyz="0 -0.25 0.2"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.35" effort="10" velocity="1"/>
  </joint>
</robot>
