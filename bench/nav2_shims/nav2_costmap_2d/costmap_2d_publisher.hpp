// Stand-in for nav2_costmap_2d's costmap publisher, for bench/nav2_peers.py: nothing is published.
#pragma once
namespace nav2_costmap_2d {
class Costmap2DPublisher {};
}  // namespace nav2_costmap_2d
