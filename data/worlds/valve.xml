<!-- afford bundled world: an industrial valve wheel on a wall (thesis §7.3.1).
     Robot at the origin facing +x. The wheel (ø 36 cm over the rim's centre line,
     steel rim and four spokes) turns on a revolute joint about the wall normal,
     with Coulomb friction (frictionloss) and damping. -->
<mujoco model="valve">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.002"/>
  <default>
    <geom friction="0.6 0.005 0.0001"/>
    <default class="steel"><geom density="7800" rgba="0.75 0.12 0.1 1"/></default>
  </default>
  <worldbody>
    <light pos="0 0 3" dir="0.3 0 -1"/>
    <geom name="floor" type="plane" size="0 0 0.1" rgba="0.5 0.5 0.5 1" friction="0.8 0.005 0.0001"/>
    <site name="robot_base" pos="0 0 0"/>
    <camera name="head_front" pos="0.05 0 1.55" xyaxes="0 -1 0 0.2588 0 0.9659"/>
    <camera name="head_down" pos="0.05 0 1.55" xyaxes="0 -1 0 0.5 0 0.866"/>
    <body name="wall" pos="1.1 0 1.25">
      <geom name="wall_slab" type="box" size="0.1 2 1.25" rgba="0.8 0.78 0.72 1"/>
    </body>
    <!-- valve body: flange on the wall and the stem the wheel sits on -->
    <body name="valve_housing" pos="0.95 0 1.1">
      <geom name="flange" class="steel" type="cylinder" size="0.09 0.025" zaxis="1 0 0" pos="0.025 0 0" rgba="0.3 0.3 0.32 1"/>
      <geom name="stem" class="steel" type="cylinder" size="0.02 0.1" zaxis="1 0 0" pos="-0.1 0 0" rgba="0.6 0.6 0.6 1"/>
    </body>
    <!-- the wheel: its joint axis is the wheel's normal (world x) -->
    <body name="valve_wheel" pos="0.76 0 1.1">
      <joint name="valve_turn" type="hinge" axis="1 0 0" damping="0.5" frictionloss="2" armature="0.02"/>
      <geom name="hub" class="steel" type="cylinder" size="0.035 0.025" zaxis="1 0 0"/>
      <!-- rim: radius 0.18 m (ø 0.36 m), tube radius 0.014 m, 16 capsule segments -->
      <geom name="rim00" class="steel" type="capsule" size="0.014" fromto="0 0.18 0 0 0.1663 0.0689"/>
      <geom name="rim01" class="steel" type="capsule" size="0.014" fromto="0 0.1663 0.0689 0 0.1273 0.1273"/>
      <geom name="rim02" class="steel" type="capsule" size="0.014" fromto="0 0.1273 0.1273 0 0.0689 0.1663"/>
      <geom name="rim03" class="steel" type="capsule" size="0.014" fromto="0 0.0689 0.1663 0 0 0.18"/>
      <geom name="rim04" class="steel" type="capsule" size="0.014" fromto="0 0 0.18 0 -0.0689 0.1663"/>
      <geom name="rim05" class="steel" type="capsule" size="0.014" fromto="0 -0.0689 0.1663 0 -0.1273 0.1273"/>
      <geom name="rim06" class="steel" type="capsule" size="0.014" fromto="0 -0.1273 0.1273 0 -0.1663 0.0689"/>
      <geom name="rim07" class="steel" type="capsule" size="0.014" fromto="0 -0.1663 0.0689 0 -0.18 0"/>
      <geom name="rim08" class="steel" type="capsule" size="0.014" fromto="0 -0.18 0 0 -0.1663 -0.0689"/>
      <geom name="rim09" class="steel" type="capsule" size="0.014" fromto="0 -0.1663 -0.0689 0 -0.1273 -0.1273"/>
      <geom name="rim10" class="steel" type="capsule" size="0.014" fromto="0 -0.1273 -0.1273 0 -0.0689 -0.1663"/>
      <geom name="rim11" class="steel" type="capsule" size="0.014" fromto="0 -0.0689 -0.1663 0 0 -0.18"/>
      <geom name="rim12" class="steel" type="capsule" size="0.014" fromto="0 0 -0.18 0 0.0689 -0.1663"/>
      <geom name="rim13" class="steel" type="capsule" size="0.014" fromto="0 0.0689 -0.1663 0 0.1273 -0.1273"/>
      <geom name="rim14" class="steel" type="capsule" size="0.014" fromto="0 0.1273 -0.1273 0 0.1663 -0.0689"/>
      <geom name="rim15" class="steel" type="capsule" size="0.014" fromto="0 0.1663 -0.0689 0 0.18 0"/>
      <!-- four spokes -->
      <geom name="spoke0" class="steel" type="capsule" size="0.01" fromto="0 0.035 0 0 0.17 0"/>
      <geom name="spoke1" class="steel" type="capsule" size="0.01" fromto="0 -0.035 0 0 -0.17 0"/>
      <geom name="spoke2" class="steel" type="capsule" size="0.01" fromto="0 0 0.035 0 0 0.17"/>
      <geom name="spoke3" class="steel" type="capsule" size="0.01" fromto="0 0 -0.035 0 0 -0.17"/>
    </body>
  </worldbody>
  <contact><exclude body1="valve_housing" body2="valve_wheel"/></contact>
</mujoco>
