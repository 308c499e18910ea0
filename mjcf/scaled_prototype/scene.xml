<!-- The scaled quay crane in a scene: floor, lights, sky and the cameras that scripts render from.
     Open it with:  python -m mujoco.viewer --mjcf=mjcf/scaled_prototype/scene.xml -->
<mujoco model="quay_crane_scaled_prototype_scene">
  <include file="quay_crane.xml"/>

  <statistic center="0 0 1.6" extent="2.2"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <!-- Offscreen buffer large enough for 1280 x 960 videos. -->
    <global azimuth="150" elevation="-15" offwidth="1920" offheight="1080"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.55 0.7 0.9" rgb2="0.1 0.15 0.25" width="512" height="3072"/>
    <texture type="2d" name="quay" builtin="checker" mark="edge" rgb1="0.35 0.37 0.4" rgb2="0.3 0.32 0.35"
             markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="quay" texture="quay" texuniform="true" texrepeat="5 5" reflectance="0.1"/>
  </asset>

  <worldbody>
    <light name="sun" pos="1 -1 5" dir="-0.2 0.2 -1" directional="true"/>
    <geom name="floor" size="0 0 0.05" type="plane" material="quay" contype="0" conaffinity="0"/>
    <!-- Side view of the whole crane, looking along -X at the Y-Z plane of the paper's figures. -->
    <camera name="side" pos="3.2 0 1.7" xyaxes="0 1 0 -0.08 0 1" fovy="45"/>
    <!-- A camera that keeps the spreader in view from three quarters. -->
    <camera name="spreader" mode="targetbody" target="spreader" pos="1.1 -0.8 1.9" fovy="40"/>
    <!-- Close-up of the trolley, drums and belts. -->
    <camera name="trolley" mode="targetbody" target="trolley" pos="0.7 -0.5 2.8" fovy="40"/>
  </worldbody>
</mujoco>
