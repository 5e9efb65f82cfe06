<!-- Mapping from a bag: rosbag play publishes the bag and /clock, nlocsm_node builds the map on
     the bag's time. roslaunch nlocsm slam_bag.launch bag:=$PWD/robot.bag (an absolute path:
     roslaunch runs nodes in $ROS_HOME). Parameters: docs/ros-node.md. -->
<launch>
  <arg name="bag" doc="the bag to play (absolute path)" />
  <arg name="rate" default="1.0" doc="rosbag play's rate factor" />
  <arg name="start" default="0" doc="seconds into the bag" />
  <arg name="scan_topic" default="/scan" />
  <arg name="odom_frame" default="odom" />
  <arg name="base_frame" default="base_link" />
  <arg name="config_file" default="" doc="YAML of nlocsm slam --config" />
  <arg name="resume_state" default="" doc="a saved session to continue" />
  <arg name="map_file_prefix" default="map" doc="~save_map writes PREFIX.yaml + PREFIX.pgm" />
  <arg name="state_file" default="nlocsm.state" doc="~save_state writes it" />
  <arg name="map_update_interval" default="5.0" />
  <arg name="trajectory_file" default="" doc="the final trajectory, written at shutdown" />
  <arg name="scan_log_file" default="" doc="per-scan timing, written at shutdown" />

  <param name="/use_sim_time" value="true" />

  <node pkg="nlocsm" type="nlocsm_node" name="nlocsm" output="screen">
    <param name="mode" value="slam" />
    <param name="scan_topic" value="$(arg scan_topic)" />
    <param name="odom_frame" value="$(arg odom_frame)" />
    <param name="base_frame" value="$(arg base_frame)" />
    <param name="config_file" value="$(arg config_file)" />
    <param name="resume_state" value="$(arg resume_state)" />
    <param name="map_file_prefix" value="$(arg map_file_prefix)" />
    <param name="state_file" value="$(arg state_file)" />
    <param name="map_update_interval" value="$(arg map_update_interval)" />
    <param name="trajectory_file" value="$(arg trajectory_file)" />
    <param name="scan_log_file" value="$(arg scan_log_file)" />
  </node>

  <!-- Only the topics the node reads, so that waiting for subscribers ends (nobody subscribes to
       a bag's /odom); the player starts once the node listens, no scan lost at the start. Its
       progress goes to its log in $ROS_HOME/log, so that the node's lines stay readable. -->
  <node pkg="rosbag" type="play" name="player"
        args="--clock --wait-for-subscribers -r $(arg rate) -s $(arg start) $(arg bag) --topics $(arg scan_topic) /tf /tf_static" />
</launch>
