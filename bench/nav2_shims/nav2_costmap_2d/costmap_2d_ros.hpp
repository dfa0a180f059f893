// Stand-in for nav2_costmap_2d's Costmap2DROS, for bench/nav2_peers.py: it
// owns the Costmap2D (nav2's own class, from costmap_2d.cpp) that the bench
// fills with the codes of a costmap, for a circular robot (useRadius, as
// nav2's bringup robot_radius gives), without layers, topics or transforms.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bench_shim/messages.hpp"
#include "nav2_costmap_2d/cost_values.hpp"
#include "nav2_costmap_2d/costmap_2d.hpp"
#include "nav2_costmap_2d/costmap_2d_publisher.hpp"
#include "nav2_costmap_2d/inflation_layer_interface.hpp"
#include "nav2_ros_common/lifecycle_node.hpp"
#include "rclcpp/rclcpp.hpp"

namespace nav2_costmap_2d {
class Layer {
  public:
    virtual ~Layer() = default;
    const std::string& getName() const { return name_; }

  private:
    std::string name_;
};

class LayeredCostmap {
  public:
    std::vector<std::shared_ptr<Layer>>* getPlugins() { return &plugins_; }
    double getCircumscribedRadius() const { return 0.0; }
    double getInscribedRadius() const { return 0.0; }

  private:
    std::vector<std::shared_ptr<Layer>> plugins_;
};

class Costmap2DROS {
  public:
    Costmap2DROS(unsigned int nx, unsigned int ny, double resolution)
        : costmap_(nx, ny, resolution, 0.0, 0.0, 0) {}
    Costmap2D* getCostmap() { return &costmap_; }
    LayeredCostmap* getLayeredCostmap() { return &layered_; }
    std::vector<geometry_msgs::msg::Point> getRobotFootprint() const { return {}; }
    bool getUseRadius() const { return true; }
    std::string getGlobalFrameID() const { return "map"; }
    std::string getBaseFrameID() const { return "base_link"; }

  private:
    Costmap2D costmap_;
    LayeredCostmap layered_;
};
}  // namespace nav2_costmap_2d
