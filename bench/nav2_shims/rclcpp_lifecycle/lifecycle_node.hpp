// Stand-in: see rclcpp/rclcpp.hpp.
#pragma once
#include "nav2_ros_common/lifecycle_node.hpp"
