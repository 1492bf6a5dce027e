<!-- afford bundled world: clearing a path (thesis §7.3.2). Robot at the origin facing +x.
     In front of it: a loose aluminium pipe (ø 5 cm) resting across two fixed low stands (as
     on a disaster site; ARMAR-III's hands reach no lower than 0.40 m above its base, so a
     pipe on the floor could not be lifted, docs/DECISIONS.md), a free chair (5 kg) and a
     box fixed to the floor (a body without joints cannot move). The corridor the robot
     clears is 0.7 m wide (the platform's width) and 2 m long (docs/STRATEGIES.md); the stands
     stand just outside it. -->
<mujoco model="clear-path">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.002" cone="elliptic" impratio="10"/>  <!-- elliptic cones: held loads do not creep (ACTIONS.md) -->
  <default>
    <geom friction="0.6 0.005 0.0001"/>
  </default>
  <worldbody>
    <light pos="0 0 3" dir="0.3 0 -1"/>
    <geom name="floor" type="plane" size="0 0 0.1" rgba="0.62 0.6 0.55 1" friction="0.8 0.005 0.0001"/>
    <site name="robot_base" pos="0 0 0"/>
    <camera name="head_center" pos="0.05 0 1.55" xyaxes="0 -1 0 0.766 0 0.6428"/>
    <camera name="head_left" pos="0.05 0 1.55" xyaxes="0.4226 -0.9063 0 0.6943 0.3237 0.6428"/>
    <camera name="head_right" pos="0.05 0 1.55" xyaxes="-0.4226 -0.9063 0 0.6943 -0.3237 0.6428"/>
    <camera name="head_down" pos="0.05 0 1.55" xyaxes="0 -1 0 0.9063 0 0.4226"/>
    <!-- two fixed stands (steel posts 6 x 6 cm, 0.45 m tall) under the pipe's ends -->
    <body name="pipe_stands" pos="1.1 0 0">
      <geom name="pipe_stand0" type="box" size="0.03 0.03 0.225" pos="0 -0.40 0.225" rgba="0.35 0.35 0.38 1"/>
      <geom name="pipe_stand1" type="box" size="0.03 0.03 0.225" pos="0 0.40 0.225" rgba="0.35 0.35 0.38 1"/>
    </body>
    <!-- loose pipe: aluminium scaffold tube ø 50 mm, 2 mm wall, 0.95 m long (about 0.8 kg; shorter
         than the hierarchy's movable_max_extent 1 m, so perceived whole it is movable),
         across the corridor on the stands; a capsule, because fingers cannot hold
         MuJoCo 2.2 cylinders (ACTIONS.md) -->
    <body name="pipe" pos="1.1 0 0.475" zaxis="0 1 0">
      <freejoint/>
      <geom name="pipe_tube" type="capsule" size="0.025 0.45" mass="0.8" rgba="0.7 0.3 0.1 1"/>
    </body>
    <!-- free chair: beech seat, legs and backrest, 5.0 kg in all -->
    <body name="chair" pos="1.7 0.3 0">
      <freejoint/>
      <geom name="chair_seat" type="box" size="0.21 0.21 0.015" pos="0 0 0.45" mass="1.6" rgba="0.55 0.35 0.2 1"/>
      <geom name="chair_leg0" type="cylinder" size="0.016 0.2175" pos="0.18 0.18 0.2175" mass="0.4" rgba="0.45 0.28 0.15 1"/>
      <geom name="chair_leg1" type="cylinder" size="0.016 0.2175" pos="0.18 -0.18 0.2175" mass="0.4" rgba="0.45 0.28 0.15 1"/>
      <geom name="chair_leg2" type="cylinder" size="0.016 0.2175" pos="-0.18 0.18 0.2175" mass="0.4" rgba="0.45 0.28 0.15 1"/>
      <geom name="chair_leg3" type="cylinder" size="0.016 0.2175" pos="-0.18 -0.18 0.2175" mass="0.4" rgba="0.45 0.28 0.15 1"/>
      <geom name="chair_post0" type="box" size="0.015 0.015 0.22" pos="0.195 0.18 0.685" mass="0.25" rgba="0.45 0.28 0.15 1"/>
      <geom name="chair_post1" type="box" size="0.015 0.015 0.22" pos="0.195 -0.18 0.685" mass="0.25" rgba="0.45 0.28 0.15 1"/>
      <geom name="chair_back" type="box" size="0.012 0.2 0.1" pos="0.195 0 0.8" mass="1.3" rgba="0.55 0.35 0.2 1"/>
    </body>
    <!-- box fixed to the floor (0.4 x 0.4 x 0.6 m): no joint, so it is part of the static world -->
    <body name="fixed_box" pos="1.6 -0.3 0.3">
      <geom name="fixed_box_shell" type="box" size="0.2 0.2 0.3" rgba="0.3 0.45 0.7 1" density="400"/>
    </body>
  </worldbody>
</mujoco>
