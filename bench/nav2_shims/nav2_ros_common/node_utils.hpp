// Stand-in for nav2_ros_common's node utilities, for bench/nav2_peers.py.
#pragma once

#include <string>

#include "nav2_ros_common/lifecycle_node.hpp"

namespace nav2 {
template <typename NodeT, typename T>
void declare_parameter_if_not_declared(NodeT, const std::string&, const T&) {}
}  // namespace nav2
