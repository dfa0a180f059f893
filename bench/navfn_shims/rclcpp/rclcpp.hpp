// Stand-in for rclcpp's logging, just enough to compile nav2's navfn.cpp
// outside ROS for bench/navfn.py: the log macros print nothing (nav2's
// planner runs with them at INFO, so its DEBUG lines cost nothing either).
#pragma once

namespace rclcpp {
struct Logger {};
inline Logger get_logger(const char*) { return {}; }
}  // namespace rclcpp

#define RCLCPP_DEBUG(logger, ...) ((void)(logger))
#define RCLCPP_INFO(logger, ...) ((void)(logger))
#define RCLCPP_WARN(logger, ...) ((void)(logger))
#define RCLCPP_ERROR(logger, ...) ((void)(logger))
