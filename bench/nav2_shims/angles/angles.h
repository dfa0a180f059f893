// Stand-in for ROS's angles package (the two functions nav2's smoother
// utilities call), for bench/nav2_peers.py.
#pragma once

#include <cmath>

namespace angles {
inline double normalize_angle_positive(double angle) {
    const double result = std::fmod(angle, 2.0 * M_PI);
    return result < 0 ? result + 2.0 * M_PI : result;
}
inline double normalize_angle(double angle) {
    const double a = normalize_angle_positive(angle);
    return a > M_PI ? a - 2.0 * M_PI : a;
}
inline double shortest_angular_distance(double from, double to) { return normalize_angle(to - from); }
}  // namespace angles
