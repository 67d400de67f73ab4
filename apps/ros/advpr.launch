<!-- advpr next to a robot's localisation stack (docs/ros.md): the live
     pipeline of a paradigm manifest on a camera and an odometry topic.
       roslaunch advpr advpr.launch manifest:=$PWD/experiments/live-gardenspoint.yaml \
         image_topic:=/camera/image_raw odometry_topic:=/odom
     Its outputs are ~result, ~estimate, ~vpr_position, ~flagged, ~score,
     ~decision and ~pose under the node's name (/advpr/...). -->
<launch>
  <arg name="manifest" doc="a paradigm manifest: its reference traverse is the map, its first method the loop"/>
  <arg name="image_topic" default="/camera/image_raw" doc="sensor_msgs/Image, or CompressedImage for .../compressed"/>
  <arg name="odometry_topic" default="/odom" doc="nav_msgs/Odometry; empty: ~advance per frame"/>
  <arg name="descriptor" default="" doc="the manifest's descriptor to run (empty: its first)"/>
  <arg name="method" default="" doc="the manifest's method to run (empty: its first)"/>
  <arg name="sync_tolerance" default="0.1" doc="seconds between a frame and the odometry around it"/>
  <arg name="overrides" default="[]" doc="key=value overrides of the manifest, as a YAML list"/>
  <node pkg="advpr" type="advpr_ros" name="advpr" output="screen" required="true">
    <param name="manifest" value="$(arg manifest)"/>
    <param name="image_topic" value="$(arg image_topic)"/>
    <param name="odometry_topic" value="$(arg odometry_topic)"/>
    <param name="descriptor" value="$(arg descriptor)"/>
    <param name="method" value="$(arg method)"/>
    <param name="sync_tolerance" value="$(arg sync_tolerance)"/>
    <rosparam param="overrides" subst_value="true">$(arg overrides)</rosparam>
  </node>
</launch>
