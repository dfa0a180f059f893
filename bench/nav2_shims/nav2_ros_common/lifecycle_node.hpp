// Stand-in for nav2's lifecycle node, for bench/nav2_peers.py: only its
// parameters. declare_or_get_parameter returns the value the bench set
// (set_parameter, before the plugin is configured) or else the default the
// plugin declares, as a planner server without a params file does.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "rclcpp/rclcpp.hpp"

namespace nav2 {
class LifecycleNode {
  public:
    using SharedPtr = std::shared_ptr<LifecycleNode>;
    using WeakPtr = std::weak_ptr<LifecycleNode>;

    explicit LifecycleNode(std::string name) : name_(std::move(name)), clock_(std::make_shared<rclcpp::Clock>()) {}

    rclcpp::Logger get_logger() const { return {}; }
    rclcpp::Clock::SharedPtr get_clock() const { return clock_; }

    template <typename T>
    T declare_or_get_parameter(const std::string& name, const T& default_value) {
        const auto it = overrides_.find(name);
        if (it == overrides_.end()) return default_value;
        if constexpr (std::is_arithmetic_v<T>) return static_cast<T>(it->second);
        return default_value;
    }
    void set_parameter(const std::string& name, double value) { overrides_[name] = value; }

    template <typename F>
    rclcpp::node_interfaces::PostSetParametersCallbackHandle::SharedPtr add_post_set_parameters_callback(F&&) {
        return std::make_shared<rclcpp::node_interfaces::PostSetParametersCallbackHandle>();
    }
    template <typename F>
    rclcpp::node_interfaces::OnSetParametersCallbackHandle::SharedPtr add_on_set_parameters_callback(F&&) {
        return std::make_shared<rclcpp::node_interfaces::OnSetParametersCallbackHandle>();
    }
    void remove_post_set_parameters_callback(void*) {}
    void remove_on_set_parameters_callback(void*) {}

  private:
    std::string name_;
    rclcpp::Clock::SharedPtr clock_;
    std::map<std::string, double> overrides_;
};
}  // namespace nav2
