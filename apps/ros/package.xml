<?xml version="1.0"?>
<!-- Makes the installed advpr a ROS package, so that roslaunch finds
     advpr_ros and advpr.launch (docs/ros.md): share/advpr holds this file and
     the launch file, lib/advpr the node. Built with CMake, not catkin. -->
<package format="2">
  <name>advpr</name>
  <version>0.1.0</version>
  <description>Adversarial attacks and detection in visual place recognition: the live pipeline as a ROS 1 node.</description>
  <maintainer email="advpr@example.org">advpr developers</maintainer>
  <license>see the advpr repository</license>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <depend>rosbag_storage</depend>
</package>
