<!-- Localization on a map: nlocsm_node on a map_server map (or a saved session's map), the
     scans from the robot, or from a bag when bag:= is given. In RViz, "2D Pose Estimate" sets
     the pose (/initialpose); rosservice call /nlocsm/global_localization searches the whole map.
     roslaunch nlocsm localization.launch map_yaml:=$PWD/map.yaml [bag:=$PWD/robot.bag]
     Parameters: docs/ros-node.md. -->
<launch>
  <arg name="map_yaml" default="" doc="a map_server map (absolute path), or" />
  <arg name="map_state" default="" doc="a session saved by ~save_state / nlocsm slam --save-state" />
  <arg name="bag" default="" doc="a bag to play (absolute path); none: live data" />
  <arg name="rate" default="1.0" />
  <arg name="start" default="0" doc="seconds into the bag" />
  <arg name="use_sim_time" default="$(eval arg('bag') != '')" />
  <arg name="scan_topic" default="/scan" />
  <arg name="odom_frame" default="odom" />
  <arg name="base_frame" default="base_link" />
  <arg name="config_file" default="" doc="YAML of nlocsm localize --config" />
  <arg name="map_file_prefix" default="map" />
  <arg name="scan_log_file" default="" />

  <param name="/use_sim_time" value="$(arg use_sim_time)" />

  <node pkg="nlocsm" type="nlocsm_node" name="nlocsm" output="screen">
    <param name="mode" value="localization" />
    <param name="map_yaml" value="$(arg map_yaml)" />
    <param name="map_state" value="$(arg map_state)" />
    <param name="scan_topic" value="$(arg scan_topic)" />
    <param name="odom_frame" value="$(arg odom_frame)" />
    <param name="base_frame" value="$(arg base_frame)" />
    <param name="config_file" value="$(arg config_file)" />
    <param name="map_file_prefix" value="$(arg map_file_prefix)" />
    <param name="scan_log_file" value="$(arg scan_log_file)" />
  </node>

  <node if="$(eval arg('bag') != '')" pkg="rosbag" type="play" name="player"
        args="--clock --wait-for-subscribers -r $(arg rate) -s $(arg start) $(arg bag) --topics $(arg scan_topic) /tf /tf_static" />
</launch>
