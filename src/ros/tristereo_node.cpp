// tristereo_node: the ROS 1 node (trinocular_node.h). Its parameters and topics are in the
// README's ROS section and ros/tristereo.launch.

#include <ros/ros.h>

#include <exception>

#include "ros/trinocular_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "tristereo");
  ros::NodeHandle nh, private_nh("~");
  try {
    tristereo::ros_bridge::TrinocularNode node(
        nh, tristereo::ros_bridge::read_node_settings(private_nh));
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("tristereo_node: %s", e.what());
    return 1;
  }
  return 0;
}
