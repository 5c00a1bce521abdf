<?xml version="1.0"?>
<!-- Makes an installed tristereo a ROS package, so that `roslaunch tristereo tristereo.launch`
     finds tristereo_node (installed beside this file as a link to bin/tristereo_node). -->
<package format="2">
  <name>tristereo</name>
  <version>0.1.0</version>
  <description>Dense disparity, depth and point clouds from a trinocular (or stereo) camera rig.</description>
  <maintainer email="tristereo@localhost">tristereo</maintainer>
  <license>proprietary</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>roscpp</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>stereo_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
</package>
