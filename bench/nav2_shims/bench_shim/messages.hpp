// Stand-ins for the ROS 2 messages nav2's Smac 2D and Theta* headers name,
// for bench/nav2_peers.py (nothing of ROS is built): plain structs with the
// fields those sources read or write, and the comparisons they use.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace builtin_interfaces::msg {
struct Time {
    std::int32_t sec = 0;
    std::uint32_t nanosec = 0;
};
struct Duration {
    std::int32_t sec = 0;
    std::uint32_t nanosec = 0;
};
}  // namespace builtin_interfaces::msg

namespace std_msgs::msg {
struct Header {
    builtin_interfaces::msg::Time stamp;
    std::string frame_id;
};
struct ColorRGBA {
    float r = 0, g = 0, b = 0, a = 0;
};
}  // namespace std_msgs::msg

namespace geometry_msgs::msg {
struct Point {
    double x = 0, y = 0, z = 0;
    bool operator==(const Point& o) const { return x == o.x && y == o.y && z == o.z; }
    bool operator!=(const Point& o) const { return !(*this == o); }
};
struct Point32 {
    float x = 0, y = 0, z = 0;
};
struct Vector3 {
    double x = 0, y = 0, z = 0;
};
struct Quaternion {
    double x = 0, y = 0, z = 0, w = 1;
    bool operator==(const Quaternion& o) const { return x == o.x && y == o.y && z == o.z && w == o.w; }
    bool operator!=(const Quaternion& o) const { return !(*this == o); }
};
struct Pose {
    Point position;
    Quaternion orientation;
    bool operator==(const Pose& o) const { return position == o.position && orientation == o.orientation; }
    bool operator!=(const Pose& o) const { return !(*this == o); }
};
struct PoseStamped {
    std_msgs::msg::Header header;
    Pose pose;
    bool operator==(const PoseStamped& o) const { return header.frame_id == o.header.frame_id && pose == o.pose; }
    bool operator!=(const PoseStamped& o) const { return !(*this == o); }
};
struct PoseArray {
    std_msgs::msg::Header header;
    std::vector<Pose> poses;
};
struct Polygon {
    std::vector<Point32> points;
};
struct PolygonStamped {
    std_msgs::msg::Header header;
    Polygon polygon;
};
struct Twist {
    Vector3 linear, angular;
};
struct TwistStamped {
    std_msgs::msg::Header header;
    Twist twist;
};
struct Transform {
    Vector3 translation;
    Quaternion rotation;
};
struct TransformStamped {
    std_msgs::msg::Header header;
    std::string child_frame_id;
    Transform transform;
};
}  // namespace geometry_msgs::msg

namespace nav_msgs::msg {
struct MapMetaData {
    builtin_interfaces::msg::Time map_load_time;
    float resolution = 0;
    std::uint32_t width = 0, height = 0;
    geometry_msgs::msg::Pose origin;
};
struct OccupancyGrid {
    std_msgs::msg::Header header;
    MapMetaData info;
    std::vector<std::int8_t> data;
};
struct Path {
    std_msgs::msg::Header header;
    std::vector<geometry_msgs::msg::PoseStamped> poses;
};
}  // namespace nav_msgs::msg

namespace visualization_msgs::msg {
struct Marker {
    static constexpr std::int32_t ADD = 0, LINE_LIST = 5;
    std_msgs::msg::Header header;
    std::string ns;
    std::int32_t id = 0, type = 0, action = 0;
    geometry_msgs::msg::Pose pose;
    geometry_msgs::msg::Vector3 scale;
    std_msgs::msg::ColorRGBA color;
    builtin_interfaces::msg::Duration lifetime;
    bool frame_locked = false;
    std::vector<geometry_msgs::msg::Point> points;
};
struct MarkerArray {
    std::vector<Marker> markers;
};
}  // namespace visualization_msgs::msg

namespace nav2_msgs::msg {
struct WaypointStatus {
    static constexpr std::uint8_t PENDING = 0;
    std::uint8_t waypoint_status = 0;
    geometry_msgs::msg::PoseStamped waypoint_pose;
};
}  // namespace nav2_msgs::msg

namespace rcl_interfaces::msg {
struct SetParametersResult {
    bool successful = true;
    std::string reason;
};
struct ParameterType {
    static constexpr std::uint8_t PARAMETER_NOT_SET = 0, PARAMETER_BOOL = 1, PARAMETER_INTEGER = 2,
                                  PARAMETER_DOUBLE = 3, PARAMETER_STRING = 4;
};
}  // namespace rcl_interfaces::msg
