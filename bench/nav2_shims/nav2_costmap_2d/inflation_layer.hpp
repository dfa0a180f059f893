// Stand-in: see nav2_costmap_2d/inflation_layer_interface.hpp.
#pragma once
#include "nav2_costmap_2d/inflation_layer_interface.hpp"
namespace nav2_costmap_2d {
class InflationLayer : public InflationLayerInterface {};
}  // namespace nav2_costmap_2d
