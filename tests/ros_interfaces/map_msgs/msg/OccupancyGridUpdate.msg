# map_msgs/msg/OccupancyGridUpdate as ROS 2 defines it, written out here so the tests can
# generate it: a window of an OccupancyGrid (nav2's costmap publisher sends these on
# <costmap>_updates after the first full costmap).
std_msgs/Header header
int32 x
int32 y
uint32 width
uint32 height
int8[] data
