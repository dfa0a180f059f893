// Stand-in for nav2_costmap_2d's inflation layer interface, for
// bench/nav2_peers.py: the bench's costmap has no layers (its codes are
// inflated beforehand), so no inflation layer is ever found.
#pragma once

#include <memory>
#include <string>

namespace nav2_costmap_2d {
class Costmap2DROS;
class InflationLayerInterface {
  public:
    virtual ~InflationLayerInterface() = default;
    virtual double getInflationRadius() const { return 0.0; }
    virtual unsigned char computeCost(double) const { return 0; }
    const std::string& getName() const { return name_; }
    template <typename CostmapRosPtr>
    static std::shared_ptr<InflationLayerInterface> getInflationLayer(CostmapRosPtr&, const std::string& = "") {
        return nullptr;
    }

  private:
    std::string name_;
};
}  // namespace nav2_costmap_2d
