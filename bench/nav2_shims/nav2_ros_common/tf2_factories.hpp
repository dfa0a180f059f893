// Stand-in for nav2_ros_common's tf2 factories, for bench/nav2_peers.py: the
// planners run without transforms.
#pragma once

#include <memory>

namespace nav2 {
struct TransformBuffer {
    using SharedPtr = std::shared_ptr<TransformBuffer>;
};
}  // namespace nav2
