<!-- A held-out variant of the walkman world (not tuned on; RESULTS §14 "Held-out walkman world"): every
     obstacle and the valve placed and sized differently. Based on the WALK-MAN scene (thesis §7.3.3, Fig. 7.25). Robot at the origin
     facing +x. T1: a horizontal pipe on two supports; T2: a wooden block and T3: a metal block, on a
     bench; T4: a wooden board standing in front of T5, a valve on the wall. -->
<mujoco model="walkman-b">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.002" cone="elliptic" impratio="10"/>  <!-- elliptic cones: held loads do not creep (ACTIONS.md) -->
  <default>
    <geom friction="0.6 0.005 0.0001"/>
    <default class="steel"><geom density="7800" rgba="0.6 0.62 0.65 1"/></default>
    <default class="wood"><geom density="600" rgba="0.78 0.6 0.38 1"/></default>
  </default>
  <worldbody>
    <light pos="0 0 3" dir="0.3 0 -1"/>
    <geom name="floor" type="plane" size="0 0 0.1" rgba="0.55 0.55 0.52 1" friction="0.8 0.005 0.0001"/>
    <site name="robot_base" pos="0 0 0"/>
    <camera name="head_front" pos="0.05 0 1.6" xyaxes="0 -1 0 0.5736 0 0.8192"/>
    <camera name="head_left" pos="0.05 0 1.6" xyaxes="0.5 -0.866 0 0.4967 0.2868 0.8192"/>
    <camera name="head_right" pos="0.05 0 1.6" xyaxes="-0.5 -0.866 0 0.4967 -0.2868 0.8192"/>
    <body name="wall" pos="2.4 0 1.25">
      <geom name="wall_slab" type="box" size="0.1 2.5 1.25" rgba="0.82 0.8 0.75 1"/>
    </body>
    <!-- T1: a loose thin-walled steel pipe ø 6 cm, 0.9 m long (1.9 kg), lying on two fixed supports;
         a capsule, because fingers cannot hold MuJoCo 2.2 cylinders (ACTIONS.md). Shorter than the
         hierarchy's movable_max_extent (1.0 m, SPEC §7): a longer pipe could never be Movable, so
         never Lift, and the remove OAC the thesis offers for it would never apply. -->
    <body name="T1_pipe" pos="1.25 0.75 0.85">
      <freejoint/>
      <geom name="T1_tube" class="steel" type="capsule" size="0.03 0.42" zaxis="0 1 0" mass="1.9" rgba="0.85 0.55 0.1 1"/>
    </body>
    <body name="T1_supports" pos="1.25 0.75 0">
      <geom name="T1_support0" class="steel" type="box" size="0.03 0.03 0.41" pos="0 -0.33 0.41"/>
      <geom name="T1_support1" class="steel" type="box" size="0.03 0.03 0.41" pos="0 0.33 0.41"/>
    </body>
    <!-- A fixed steel bench, 0.7 m high and 1.2 m long (so Fixed: longer than movable_max_extent), that
         holds the blocks within WALK-MAN's reach (shoulders at 1.5 m, reach 0.95 m: nothing below 0.55 m). -->
    <body name="bench" pos="0.95 -0.3 0.375">
      <geom name="bench_box" class="steel" type="box" size="0.2 0.65 0.375" rgba="0.35 0.38 0.42 1"/>
    </body>
    <!-- T2: a wooden block 30 × 6 × 15 cm (1.6 kg), its long side pointing away from the robot: the hand
         grasps it across its 6 cm slim side (WALK-MAN's aperture is 10 cm; thesis §7.3.3). -->
    <body name="T2_wood_block" pos="0.95 -0.2 0.82">
      <freejoint/>
      <geom name="T2_block" class="wood" type="box" size="0.14 0.025 0.07"/>
    </body>
    <!-- T3: a hollow steel block 24 × 6 × 12 cm, 3 mm walls (1.5 kg) -->
    <body name="T3_metal_block" pos="0.95 -0.75 0.81">
      <freejoint/>
      <geom name="T3_block" class="steel" type="box" size="0.11 0.0275 0.06" mass="1.3"/>
    </body>
    <!-- T5: valve on the wall: ø 30 cm wheel on a revolute joint with friction -->
    <body name="T5_valve_housing" pos="2.3 0.05 0.9">
      <geom name="T5_flange" class="steel" type="cylinder" size="0.07 0.02" zaxis="1 0 0" rgba="0.3 0.3 0.32 1"/>
      <geom name="T5_stem" class="steel" type="cylinder" size="0.018 0.09" zaxis="1 0 0" pos="-0.09 0 0"/>
    </body>
    <body name="T5_valve_wheel" pos="2.13 0.05 0.9">
      <joint name="T5_turn" type="hinge" axis="1 0 0" damping="0.5" frictionloss="2" armature="0.02"/>
      <geom name="T5_hub" class="steel" type="cylinder" size="0.03 0.02" zaxis="1 0 0" rgba="0.75 0.12 0.1 1"/>
      <geom name="T5_rim0" class="steel" type="capsule" size="0.012" fromto="0 0.15 0 0 0.1061 0.1061" rgba="0.75 0.12 0.1 1"/>
      <geom name="T5_rim1" class="steel" type="capsule" size="0.012" fromto="0 0.1061 0.1061 0 0 0.15" rgba="0.75 0.12 0.1 1"/>
      <geom name="T5_rim2" class="steel" type="capsule" size="0.012" fromto="0 0 0.15 0 -0.1061 0.1061" rgba="0.75 0.12 0.1 1"/>
      <geom name="T5_rim3" class="steel" type="capsule" size="0.012" fromto="0 -0.1061 0.1061 0 -0.15 0" rgba="0.75 0.12 0.1 1"/>
      <geom name="T5_rim4" class="steel" type="capsule" size="0.012" fromto="0 -0.15 0 0 -0.1061 -0.1061" rgba="0.75 0.12 0.1 1"/>
      <geom name="T5_rim5" class="steel" type="capsule" size="0.012" fromto="0 -0.1061 -0.1061 0 0 -0.15" rgba="0.75 0.12 0.1 1"/>
      <geom name="T5_rim6" class="steel" type="capsule" size="0.012" fromto="0 0 -0.15 0 0.1061 -0.1061" rgba="0.75 0.12 0.1 1"/>
      <geom name="T5_rim7" class="steel" type="capsule" size="0.012" fromto="0 0.1061 -0.1061 0 0.15 0" rgba="0.75 0.12 0.1 1"/>
      <geom name="T5_spoke0" class="steel" type="capsule" size="0.009" fromto="0 0 0.03 0 0 0.14" rgba="0.75 0.12 0.1 1"/>
      <geom name="T5_spoke1" class="steel" type="capsule" size="0.009" fromto="0 0 -0.03 0 0 -0.14" rgba="0.75 0.12 0.1 1"/>
      <geom name="T5_spoke2" class="steel" type="capsule" size="0.009" fromto="0 0.03 0 0 0.14 0" rgba="0.75 0.12 0.1 1"/>
      <geom name="T5_spoke3" class="steel" type="capsule" size="0.009" fromto="0 -0.03 0 0 -0.14 0" rgba="0.75 0.12 0.1 1"/>
    </body>
    <!-- T4: a light-wood plank 70 × 90 × 4 cm (4.5 kg, within WALK-MAN's 10 kg payload) standing on the floor in front
         of the valve, covering its lower half; each side under movable_max_extent, so it can be Lift. 4 cm thick:
         the simulated fingers squeeze with kp × the travel left to closing (ACTIONS.md), too weakly on a thin board. -->
    <body name="T4_board" pos="1.8 0.0 0.45">
      <freejoint/>
      <geom name="T4_plank" class="wood" type="box" size="0.02 0.35 0.45" density="200"/>
    </body>
  </worldbody>
  <contact><exclude body1="T5_valve_housing" body2="T5_valve_wheel"/></contact>
</mujoco>
