<!-- A test MJCF part in MuJoCo's default angle unit, degrees: a box whose lid
     hinges open by 90 degrees about the box's back top edge. Its first keyframe
     (the lid ajar by 0.3 rad; keyframe qpos is in radians) is its initial state. -->
<mujoco model="lidbox">
  <worldbody>
    <body name="box" pos="0 0 0.15">
      <geom name="shell" type="box" size="0.2 0.15 0.15" rgba="0.3 0.5 0.3 1"/>
      <body name="lid" pos="0 0.15 0.153">
        <joint name="hinge" type="hinge" axis="-1 0 0" range="0 90" damping="0.05" frictionloss="0.3"/>
        <geom name="lid" type="box" size="0.2 0.15 0.003" pos="0 -0.15 0" mass="0.5"/>
      </body>
    </body>
  </worldbody>
  <keyframe>
    <key name="ajar" qpos="0.3"/>
    <key name="open" qpos="1.5"/>
  </keyframe>
</mujoco>
