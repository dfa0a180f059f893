// Stand-in for nav2_util/robot_utils.hpp (transform look-ups), for bench/nav2_peers.py: nothing of it is used.
#pragma once
#include "bench_shim/messages.hpp"
#include "rclcpp/rclcpp.hpp"
