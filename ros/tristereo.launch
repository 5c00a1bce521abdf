<!-- tristereo_node on a rectified trinocular rig. Name the three cameras' namespaces:
       roslaunch tristereo tristereo.launch left:=/rig/cam0 middle:=/rig/cam1 right:=/rig/cam2
     Each camera namespace provides image_rect and camera_info (with its projection P, as
     image_proc publishes it); with calib:=calib.yaml (from `tristereo calibrate`) image_raw
     instead, rectified in the node, and no camera_info is needed; with raw:=true image_raw
     rectified by each camera's camera_info (D, K, R, P, as camera_calibration writes them);
     with transport:=compressed
     their .../compressed topics (JPEG or PNG, as compressed_image_transport records them). Outputs, in the node's
     namespace: disparity (stereo_msgs/DisparityImage), points2 (sensor_msgs/PointCloud2),
     depth and confidence (32FC1); /diagnostics carries frame time and dropped frames.
     An L-shaped rig (Top above Left): layout:=l-shaped top:=/rig/cam3 in place of middle; Top's
     camera_info P[7] = f B gives its baseline. -->
<launch>
  <arg name="left" default="left"/>
  <arg name="middle" default="middle"/>
  <arg name="top" default="top"/>
  <arg name="layout" default="inline"/>        <!-- inline | l-shaped (top in place of middle) -->
  <arg name="right" default="right"/>
  <arg name="method" default="tri-sgm"/>       <!-- net | sgbm | tri-sgm -->
  <arg name="maxdisp" default="0"/>            <!-- px, multiple of 16; 0: 128, the bundled weights' own (net: its weights' own) -->
  <arg name="seed_range" default="false"/>     <!-- sgbm, tri-sgm: search what the last set needed -->
  <arg name="min_confidence" default="0"/>
  <arg name="threads" default="0"/>            <!-- 0: all cores -->
  <arg name="weights" default=""/>             <!-- "": the bundled weights -->
  <arg name="pair" default="false"/>           <!-- two cameras: left and right only -->
  <arg name="slop" default="0.01"/>            <!-- s: stamps farther apart are not fused -->
  <arg name="calib" default=""/>
  <arg name="rig" default=""/>
  <arg name="raw" default="false"/>            <!-- image_raw, rectified by the camera_info -->
  <arg name="transport" default="raw"/>        <!-- raw | compressed: the image topics' .../compressed (JPEG, PNG) -->

  <node pkg="tristereo" type="tristereo_node" name="tristereo" output="screen">
    <param name="method" value="$(arg method)"/>
    <param name="maxdisp" value="$(arg maxdisp)"/>
    <param name="seed_range" value="$(arg seed_range)"/>
    <param name="min_confidence" value="$(arg min_confidence)"/>
    <param name="threads" value="$(arg threads)"/>
    <param name="weights" value="$(arg weights)"/>
    <param name="pair" value="$(arg pair)"/>
    <param name="slop" value="$(arg slop)"/>
    <param name="calib" value="$(arg calib)"/>
    <param name="rig" value="$(arg rig)"/>
    <param name="raw" value="$(arg raw)"/>
    <param name="transport" value="$(arg transport)"/>
    <param name="layout" value="$(arg layout)"/>
    <remap from="left/image_rect" to="$(arg left)/image_rect"/>
    <remap from="left/image_raw" to="$(arg left)/image_raw"/>
    <remap from="left/image_rect/compressed" to="$(arg left)/image_rect/compressed"/>
    <remap from="left/image_raw/compressed" to="$(arg left)/image_raw/compressed"/>
    <remap from="left/camera_info" to="$(arg left)/camera_info"/>
    <remap from="middle/image_rect" to="$(arg middle)/image_rect"/>
    <remap from="middle/image_raw" to="$(arg middle)/image_raw"/>
    <remap from="middle/image_rect/compressed" to="$(arg middle)/image_rect/compressed"/>
    <remap from="middle/image_raw/compressed" to="$(arg middle)/image_raw/compressed"/>
    <remap from="middle/camera_info" to="$(arg middle)/camera_info"/>
    <remap from="top/image_rect" to="$(arg top)/image_rect"/>
    <remap from="top/image_raw" to="$(arg top)/image_raw"/>
    <remap from="top/image_rect/compressed" to="$(arg top)/image_rect/compressed"/>
    <remap from="top/image_raw/compressed" to="$(arg top)/image_raw/compressed"/>
    <remap from="top/camera_info" to="$(arg top)/camera_info"/>
    <remap from="right/image_rect" to="$(arg right)/image_rect"/>
    <remap from="right/image_raw" to="$(arg right)/image_raw"/>
    <remap from="right/image_rect/compressed" to="$(arg right)/image_rect/compressed"/>
    <remap from="right/image_raw/compressed" to="$(arg right)/image_raw/compressed"/>
    <remap from="right/camera_info" to="$(arg right)/camera_info"/>
  </node>
</launch>
