<mujoco model="two boxes">
  <compiler autolimits="true"/>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <site name="robot_base" pos="0 0 0"/>
    <camera name="head_front" pos="0 0 1.6" xyaxes="0 -1 0 0.5 0 1"/>
    <body name="box" pos="1 0 0.1">
      <freejoint/>
      <geom type="box" size="0.1 0.1 0.1" mass="2"/>
    </body>
    <body name="cabinet" pos="2 0 0.5">
      <geom type="box" size="0.2 0.2 0.5"/>
      <body name="drawer" pos="-0.2 0 0">
        <joint type="slide" axis="1 0 0" range="-0.3 0"/>
        <geom type="box" size="0.02 0.15 0.1"/>
      </body>
    </body>
  </worldbody>
</mujoco>