// Stand-in for what nav2's Smac 2D and Theta* use of rclcpp, for
// bench/nav2_peers.py: the log macros print nothing (nav2's planners run
// with them at INFO, so their DEBUG lines cost nothing either), a clock, and
// a parameter value for the parameter callbacks' signatures.
#pragma once

#include <cfloat>  // DBL_MAX, which theta_star.hpp gets through rclcpp
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bench_shim/messages.hpp"

namespace rclcpp {
struct Logger {};
inline Logger get_logger(const std::string&) { return {}; }

struct Time {
    std::int64_t nanoseconds = 0;
    operator builtin_interfaces::msg::Time() const {
        return {static_cast<std::int32_t>(nanoseconds / 1000000000), static_cast<std::uint32_t>(nanoseconds % 1000000000)};
    }
    double seconds() const { return 1e-9 * static_cast<double>(nanoseconds); }
};
class Duration {
  public:
    Duration(std::int32_t sec, std::uint32_t nanosec) : ns_(1000000000LL * sec + nanosec) {}
    template <typename Rep, typename Period>
    explicit Duration(std::chrono::duration<Rep, Period> d)
        : ns_(std::chrono::duration_cast<std::chrono::nanoseconds>(d).count()) {}
    static Duration from_seconds(double s) { return Duration(std::chrono::duration<double>(s)); }
    double seconds() const { return 1e-9 * static_cast<double>(ns_); }
    bool operator>(const Duration& o) const { return ns_ > o.ns_; }
    bool operator<(const Duration& o) const { return ns_ < o.ns_; }
    operator builtin_interfaces::msg::Duration() const {
        return {static_cast<std::int32_t>(ns_ / 1000000000), static_cast<std::uint32_t>(ns_ % 1000000000)};
    }

  private:
    std::int64_t ns_;
};
class Clock {
  public:
    using SharedPtr = std::shared_ptr<Clock>;
    Time now() const {
        return {std::chrono::duration_cast<std::chrono::nanoseconds>(
                    std::chrono::steady_clock::now().time_since_epoch()).count()};
    }
};

class Parameter {
  public:
    std::uint8_t get_type() const { return 0; }
    const std::string& get_name() const { return name_; }
    double as_double() const { return 0; }
    std::int64_t as_int() const { return 0; }
    bool as_bool() const { return false; }
    std::string as_string() const { return {}; }

  private:
    std::string name_;
};

namespace node_interfaces {
struct PostSetParametersCallbackHandle {
    using SharedPtr = std::shared_ptr<PostSetParametersCallbackHandle>;
};
struct OnSetParametersCallbackHandle {
    using SharedPtr = std::shared_ptr<OnSetParametersCallbackHandle>;
};
}  // namespace node_interfaces
}  // namespace rclcpp

#define RCLCPP_DEBUG(logger, ...) ((void)(logger))
#define RCLCPP_INFO(logger, ...) ((void)(logger))
#define RCLCPP_WARN(logger, ...) ((void)(logger))
#define RCLCPP_ERROR(logger, ...) ((void)(logger))
#define RCLCPP_FATAL(logger, ...) ((void)(logger))
#define RCLCPP_WARN_ONCE(logger, ...) ((void)(logger))
#define RCLCPP_ERROR_ONCE(logger, ...) ((void)(logger))
#define RCLCPP_DEBUG_THROTTLE(logger, clock, ms, ...) ((void)(logger))
#define RCLCPP_INFO_THROTTLE(logger, clock, ms, ...) ((void)(logger))
#define RCLCPP_WARN_THROTTLE(logger, clock, ms, ...) ((void)(logger))
#define RCLCPP_ERROR_THROTTLE(logger, clock, ms, ...) ((void)(logger))
