// Stand-in for tf2's quaternion and its conversion to a message, for
// bench/nav2_peers.py.
#pragma once

#include <cmath>

#include "bench_shim/messages.hpp"

namespace tf2 {
class Quaternion {
  public:
    void setRPY(double roll, double pitch, double yaw) {
        const double cr = std::cos(roll / 2), sr = std::sin(roll / 2), cp = std::cos(pitch / 2),
                     sp = std::sin(pitch / 2), cy = std::cos(yaw / 2), sy = std::sin(yaw / 2);
        w_ = cr * cp * cy + sr * sp * sy;
        x_ = sr * cp * cy - cr * sp * sy;
        y_ = cr * sp * cy + sr * cp * sy;
        z_ = cr * cp * sy - sr * sp * cy;
    }
    double x() const { return x_; }
    double y() const { return y_; }
    double z() const { return z_; }
    double w() const { return w_; }

  private:
    double x_ = 0, y_ = 0, z_ = 0, w_ = 1;
};
inline geometry_msgs::msg::Quaternion toMsg(const Quaternion& q) { return {q.x(), q.y(), q.z(), q.w()}; }
}  // namespace tf2
