<!-- vlmppi bundled scene: an open-plan office, 6 x 11 x 2.8 m interior, mission along +y.
     Static geoms only; vlmppi attaches the drone itself. Mission in mission.yaml. -->
<mujoco model="office">
  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
    <global offwidth="640" offheight="480"/>
  </visual>
  <asset>
    <texture name="carpet" type="2d" builtin="checker" width="256" height="256" rgb1="0.35 0.38 0.42" rgb2="0.32 0.35 0.39"/>
    <material name="carpet" texture="carpet" texrepeat="6 11"/>
    <material name="wall" rgba="0.88 0.88 0.86 1"/>
    <material name="desk" rgba="0.78 0.7 0.58 1"/>
    <material name="metal" rgba="0.55 0.57 0.6 1"/>
    <material name="black" rgba="0.08 0.08 0.1 1"/>
    <material name="concrete" rgba="0.65 0.65 0.62 1"/>
    <material name="plant" rgba="0.18 0.45 0.2 1"/>
  </asset>
  <worldbody>
    <light name="panel_a" pos="0 2 2.75" dir="0 0 -1" diffuse="0.45 0.45 0.45"/>
    <light name="panel_b" pos="0 7 2.75" dir="0 0 -1" diffuse="0.45 0.45 0.45"/>
    <geom name="floor" type="box" size="3.1 5.6 0.05" pos="0 4.5 -0.05" material="carpet"/>
    <geom name="ceiling" type="box" size="3.1 5.6 0.05" pos="0 4.5 2.85" material="wall" rgba="0.9 0.9 0.9 0.15"/>
    <geom name="wall_start" type="box" size="3.1 0.05 1.4" pos="0 -1.05 1.4" material="wall"/>
    <geom name="wall_end" type="box" size="3.1 0.05 1.4" pos="0 10.05 1.4" material="wall"/>
    <geom name="wall_west" type="box" size="0.05 5.6 1.4" pos="-3.05 4.5 1.4" material="wall"/>
    <geom name="wall_east" type="box" size="0.05 5.6 1.4" pos="3.05 4.5 1.4" material="wall"/>

    <!-- a concrete pillar just off the axis: floor to ceiling, pass it left or right -->
    <geom name="pillar" type="cylinder" size="0.3 1.4" pos="0.45 2.6 1.4" material="concrete"/>

    <!-- a desk pair on the axis with monitors: overfly or go round -->
    <geom name="desk_top" type="box" size="0.5 0.7 0.02" pos="0.3 5.2 0.74" material="desk"/>
    <geom name="desk_panel_a" type="box" size="0.02 0.7 0.36" pos="-0.18 5.2 0.36" material="metal"/>
    <geom name="desk_panel_b" type="box" size="0.02 0.7 0.36" pos="0.78 5.2 0.36" material="metal"/>
    <geom name="monitor_a" type="box" size="0.22 0.03 0.25" pos="0.08 5.2 1.1" material="black"/>
    <geom name="monitor_b" type="box" size="0.22 0.03 0.25" pos="0.54 5.2 1.1" material="black"/>
    <geom name="monitor_stand_a" type="cylinder" size="0.02 0.06" pos="0.08 5.2 0.82" material="black"/>
    <geom name="monitor_stand_b" type="cylinder" size="0.02 0.06" pos="0.54 5.2 0.82" material="black"/>
    <geom name="chair_seat" type="cylinder" size="0.25 0.04" pos="0.3 4.25 0.48" material="black"/>
    <geom name="chair_post" type="cylinder" size="0.03 0.22" pos="0.3 4.25 0.22" material="metal"/>

    <!-- printer cabinet on the axis near the goal -->
    <geom name="printer_cabinet" type="box" size="0.35 0.3 0.45" pos="0.3 7.3 0.45" material="metal"/>
    <geom name="printer" type="box" size="0.3 0.25 0.12" pos="0.3 7.3 1.02" material="wall"/>

    <!-- along the walls: shelves (west), whiteboard and a sofa (east), a plant, a bin -->
    <geom name="shelf_west" type="box" size="0.2 1.2 0.9" pos="-2.8 6.0 0.9" material="desk"/>
    <geom name="whiteboard" type="box" size="0.02 0.9 0.6" pos="2.97 3.5 1.5" rgba="0.97 0.97 0.97 1"/>
    <geom name="sofa_east" type="box" size="0.4 1.0 0.22" pos="2.55 7.5 0.22" rgba="0.55 0.2 0.2 1"/>
    <geom name="plant_pot" type="cylinder" size="0.2 0.25" pos="-2.6 0.5 0.25" material="concrete"/>
    <geom name="plant" type="ellipsoid" size="0.35 0.35 0.5" pos="-2.6 0.5 1.0" material="plant"/>
    <geom name="bin" type="cylinder" size="0.15 0.2" pos="1.6 5.8 0.2" material="metal"/>
    <geom name="ceiling_lamp" type="capsule" size="0.05 0.6" pos="0 6.5 2.6" euler="90 0 0" rgba="0.95 0.95 0.85 1"/>
  </worldbody>
</mujoco>
