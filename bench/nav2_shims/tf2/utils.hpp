// Stand-in for tf2's yaw of a quaternion, for bench/nav2_peers.py.
#pragma once

#include <cmath>

#include "bench_shim/messages.hpp"
#include "tf2_geometry_msgs/tf2_geometry_msgs.hpp"

namespace tf2 {
inline double getYaw(const geometry_msgs::msg::Quaternion& q) {
    return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}
}  // namespace tf2
