<!-- vlmppi bundled scene: a cluttered apartment living room, 10 x 5 x 3 m interior.
     Static geoms only; vlmppi attaches the drone itself. Mission in mission.yaml. -->
<mujoco model="apartment">
  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
    <global offwidth="640" offheight="480"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="256" height="256" rgb1="0.55 0.45 0.35" rgb2="0.5 0.4 0.3"/>
    <material name="floor" texture="grid" texrepeat="8 4"/>
    <material name="wall" rgba="0.86 0.84 0.80 1"/>
    <material name="wood" rgba="0.55 0.36 0.2 1"/>
    <material name="cardboard" rgba="0.72 0.56 0.36 1"/>
    <material name="fabric" rgba="0.25 0.35 0.5 1"/>
    <material name="dark" rgba="0.12 0.12 0.14 1"/>
    <material name="green" rgba="0.2 0.5 0.25 1"/>
  </asset>
  <worldbody>
    <light name="ceiling_light" pos="4 0 2.9" dir="0 0 -1" diffuse="0.6 0.6 0.6"/>
    <geom name="floor" type="plane" size="6 3.5 0.1" pos="4 0 0" material="floor"/>
    <geom name="ceiling" type="box" size="5.1 2.6 0.05" pos="4 0 3.05" material="wall" rgba="0.9 0.9 0.9 0.15"/>
    <geom name="wall_back" type="box" size="0.05 2.6 1.5" pos="-1.05 0 1.5" material="wall"/>
    <geom name="wall_front" type="box" size="0.05 2.6 1.5" pos="9.05 0 1.5" material="wall"/>
    <geom name="wall_left" type="box" size="5.1 0.05 1.5" pos="4 2.55 1.5" material="wall"/>
    <geom name="wall_right" type="box" size="5.1 0.05 1.5" pos="4 -2.55 1.5" material="wall"/>

    <!-- a stack of moving boxes across the axis: too tall to pass at 1 m, low enough to overfly -->
    <geom name="boxes_low" type="box" size="0.35 0.6 0.45" pos="2.8 -0.4 0.45" material="cardboard"/>
    <geom name="boxes_top" type="box" size="0.3 0.5 0.3" pos="2.8 -0.45 1.2" material="cardboard"/>

    <!-- sofa against the left wall -->
    <geom name="sofa_seat" type="box" size="1.0 0.45 0.22" pos="2.4 2.0 0.22" material="fabric"/>
    <geom name="sofa_back" type="box" size="1.0 0.1 0.42" pos="2.4 2.4 0.42" material="fabric"/>
    <geom name="sofa_arm_a" type="box" size="0.1 0.45 0.32" pos="1.4 2.0 0.32" material="fabric"/>
    <geom name="sofa_arm_b" type="box" size="0.1 0.45 0.32" pos="3.4 2.0 0.32" material="fabric"/>

    <!-- TV stand and TV against the right wall -->
    <geom name="tv_stand" type="box" size="0.8 0.25 0.28" pos="4.2 -2.22 0.28" material="wood"/>
    <geom name="tv" type="box" size="0.6 0.04 0.34" pos="4.2 -2.35 0.95" material="dark"/>

    <!-- dining table on the axis, with two chairs: low enough to fly over -->
    <geom name="table_top" type="box" size="0.6 0.45 0.02" pos="5.3 0.3 0.72" material="wood"/>
    <geom name="table_leg_a" type="cylinder" size="0.03 0.35" pos="4.8 -0.05 0.35" material="wood"/>
    <geom name="table_leg_b" type="cylinder" size="0.03 0.35" pos="5.8 -0.05 0.35" material="wood"/>
    <geom name="table_leg_c" type="cylinder" size="0.03 0.35" pos="4.8 0.65 0.35" material="wood"/>
    <geom name="table_leg_d" type="cylinder" size="0.03 0.35" pos="5.8 0.65 0.35" material="wood"/>
    <geom name="chair_a_seat" type="box" size="0.22 0.22 0.02" pos="5.3 1.05 0.45" material="wood"/>
    <geom name="chair_a_back" type="box" size="0.22 0.02 0.18" pos="5.3 1.26 0.65" material="wood"/>
    <geom name="chair_a_legs" type="box" size="0.2 0.2 0.22" pos="5.3 1.05 0.22" material="wood" rgba="0.45 0.3 0.18 1"/>
    <geom name="chair_b_seat" type="box" size="0.22 0.22 0.02" pos="5.3 -0.45 0.45" material="wood"/>
    <geom name="chair_b_back" type="box" size="0.22 0.02 0.18" pos="5.3 -0.66 0.65" material="wood"/>
    <geom name="chair_b_legs" type="box" size="0.2 0.2 0.22" pos="5.3 -0.45 0.22" material="wood" rgba="0.45 0.3 0.18 1"/>

    <!-- a cabinet across the axis near the goal, lower than the table is long -->
    <geom name="cabinet" type="box" size="0.25 0.55 0.3" pos="6.9 -0.1 0.3" material="wood"/>

    <!-- floor lamp, plant, armchair, bookshelf -->
    <geom name="lamp_pole" type="cylinder" size="0.02 0.8" pos="6.2 2.1 0.8" material="dark"/>
    <geom name="lamp_shade" type="cylinder" size="0.2 0.12" pos="6.2 2.1 1.65" rgba="0.95 0.9 0.75 1"/>
    <geom name="plant_pot" type="cylinder" size="0.18 0.2" pos="8.5 -2.1 0.2" material="cardboard"/>
    <geom name="plant" type="ellipsoid" size="0.3 0.3 0.45" pos="8.5 -2.1 0.75" material="green"/>
    <geom name="armchair_seat" type="box" size="0.4 0.4 0.22" pos="7.3 -1.9 0.22" material="fabric"/>
    <geom name="armchair_back" type="box" size="0.4 0.08 0.4" pos="7.3 -2.28 0.4" material="fabric"/>
    <geom name="bookshelf" type="box" size="0.15 0.6 0.9" pos="8.85 1.6 0.9" material="wood"/>
    <geom name="ball" type="sphere" size="0.12" pos="0.8 -1.6 0.12" rgba="0.9 0.2 0.2 1"/>
    <geom name="umbrella" type="capsule" size="0.03 0.4" pos="-0.8 2.3 0.45" rgba="0.1 0.1 0.4 1"/>
  </worldbody>
</mujoco>
