<!-- afford bundled world: a two-leaf door (thesis Fig. 7.24). Robot at the origin facing +x.
     The left leaf (robot's left, +y) is locked: a body without a joint, part of the static
     world. The right leaf turns freely on its hinge (outer edge, y = -0.8) and opens away
     from the robot. -->
<mujoco model="door">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.002"/>
  <default>
    <geom friction="0.6 0.005 0.0001"/>
    <default class="wood"><geom density="550" rgba="0.6 0.42 0.25 1"/></default>
    <default class="metal"><geom density="2700" rgba="0.7 0.7 0.72 1"/></default>
  </default>
  <worldbody>
    <light pos="0 0 3" dir="0.3 0 -1"/>
    <geom name="floor" type="plane" size="0 0 0.1" rgba="0.55 0.52 0.5 1" friction="0.8 0.005 0.0001"/>
    <site name="robot_base" pos="0 0 0"/>
    <camera name="head_front" pos="0.05 0 1.55" xyaxes="0 -1 0 0.3420 0 0.9397"/>
    <camera name="head_down" pos="0.05 0 1.55" xyaxes="0 -1 0 0.5736 0 0.8192"/>
    <!-- wall with a 1.6 m × 2.05 m opening -->
    <body name="wall" pos="1.3 0 0">
      <geom name="wall_left" type="box" size="0.08 1.0 1.25" pos="0 1.81 1.25" rgba="0.85 0.84 0.8 1"/>
      <geom name="wall_right" type="box" size="0.08 1.0 1.25" pos="0 -1.81 1.25" rgba="0.85 0.84 0.8 1"/>
      <geom name="wall_lintel" type="box" size="0.08 0.81 0.225" pos="0 0 2.275" rgba="0.85 0.84 0.8 1"/>
    </body>
    <!-- left leaf, locked (no joint): 0.8 × 2.04 × 0.04 m -->
    <body name="door_left" pos="1.3 0.4025 1.025">
      <geom name="door_left_leaf" class="wood" type="box" size="0.02 0.3995 1.02"/>
      <body name="door_left_handle" pos="-0.02 -0.3 0.03">
        <geom name="door_left_handle_lever" class="metal" type="capsule" size="0.01 0.06" pos="-0.05 0.06 0" zaxis="0 1 0"/>
        <geom name="door_left_handle_neck" class="metal" type="cylinder" size="0.01 0.025" pos="-0.025 0 0" zaxis="1 0 0"/>
      </body>
    </body>
    <!-- right leaf, free on its hinge at y = -0.8; opens away from the robot (+x) -->
    <body name="door_right" pos="1.3 -0.8 1.025">
      <joint name="door_right_hinge" type="hinge" axis="0 0 1" range="-100 0" damping="1" frictionloss="0.5" armature="0.05"/>
      <geom name="door_right_leaf" class="wood" type="box" size="0.02 0.3995 1.02" pos="0 0.4 0"/>
      <body name="door_right_handle" pos="-0.02 0.7 0.03">
        <geom name="door_right_handle_lever" class="metal" type="capsule" size="0.01 0.06" pos="-0.05 -0.06 0" zaxis="0 1 0"/>
        <geom name="door_right_handle_neck" class="metal" type="cylinder" size="0.01 0.025" pos="-0.025 0 0" zaxis="1 0 0"/>
      </body>
    </body>
  </worldbody>
</mujoco>
