# tf2_msgs/msg/TFMessage as ROS 2 defines it, written out here so the tests can generate it:
# what /tf and /tf_static carry.
geometry_msgs/TransformStamped[] transforms
