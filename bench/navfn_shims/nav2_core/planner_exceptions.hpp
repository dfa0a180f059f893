// Stand-in for nav2_core's planner exceptions, just enough to compile nav2's
// navfn.cpp outside ROS for bench/navfn.py.
#pragma once

#include <stdexcept>
#include <string>

namespace nav2_core {
class PlannerCancelled : public std::runtime_error {
  public:
    explicit PlannerCancelled(const std::string& what) : std::runtime_error(what) {}
};
}  // namespace nav2_core
