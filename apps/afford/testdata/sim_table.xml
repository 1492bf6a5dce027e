<!-- A free box on a fixed table in front of the robot, a ball, a far wall
     (the afford sim validate command-line test; primitives in sim_table.json). -->
<mujoco model="table"><compiler autolimits="true"/><worldbody>
  <geom name="floor" type="plane" size="5 5 0.1"/><site name="robot_base" pos="0 0 0"/>
  <geom name="wall" type="box" pos="3.05 0 1" size="0.05 2 1"/>
  <body name="table" pos="0.8 0 0.4"><geom type="box" size="0.3 0.6 0.4"/></body>
  <body name="box" pos="0.6 0 0.9"><freejoint/><geom type="box" size="0.1 0.1 0.1" mass="2"/></body>
  <body name="ball" pos="0.7 0.35 0.9"><freejoint/><geom type="sphere" size="0.1" mass="1"/></body>
</worldbody></mujoco>
