// The driver bench/nav2_peers.py builds together with two more of nav2's
// global planners (fetched from navigation2 at run time, never part of
// rmbcore) into a shared library it calls through ctypes:
//
//   Smac 2D (nav2_smac_planner's SmacPlanner2D: AStarAlgorithm<Node2D>, then
//   its Smoother), built from nav2_costmap_2d's costmap_2d.cpp and
//   footprint_collision_checker.cpp and nav2_smac_planner's node_2d.cpp,
//   collision_checker.cpp and smoother.cpp, with the header-only a_star;
//
//   Theta* (nav2_theta_star_planner's ThetaStarPlanner: ThetaStar), built from
//   theta_star.cpp and parameter_handler.cpp.
//
// The stand-in headers of bench/nav2_shims replace what these need of ROS
// (rclcpp, the messages, tf2, angles, pluginlib, nav2's lifecycle node and
// costmap wrapper): a parameter read returns its default, so both planners
// run with the defaults nav2's plugins declare, unless the bench overrides one
// (smac_create's cost_travel_multiplier).
//
// A request does what the plugin's createPlan does with a costmap, step by
// step (smac_planner_2d_impl.hpp, theta_star_planner.cpp), without the pose
// messages' headers, the raw-plan publisher and the goal orientation (which
// only set the last pose's quaternion). Cells are (x = column, y = row) of
// the row-major code array, as in a nav2 costmap; the costmap has its origin
// at (0, 0), so a cell's centre is at ((x + 0.5) r, (y + 0.5) r).
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "nav2_core/planner_exceptions.hpp"
#include "nav2_costmap_2d/costmap_2d.hpp"
#include "nav2_costmap_2d/costmap_2d_ros.hpp"
#include "nav2_smac_planner/a_star.hpp"
#include "nav2_smac_planner/collision_checker.hpp"
#include "nav2_smac_planner/smoother.hpp"
#include "nav2_smac_planner/utils.hpp"
#include "nav2_theta_star_planner/parameter_handler.hpp"
#include "nav2_theta_star_planner/theta_star.hpp"

namespace {
using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

geometry_msgs::msg::PoseStamped cell_pose(const nav2_costmap_2d::Costmap2D& costmap, int x, int y) {
    geometry_msgs::msg::PoseStamped pose;
    costmap.mapToWorld(static_cast<unsigned int>(x), static_cast<unsigned int>(y), pose.pose.position.x,
                       pose.pose.position.y);
    return pose;
}

// The costmap as the planner server hands it to a plugin: a Costmap2D of the
// codes and the Costmap2DROS that owns it (circular robot: useRadius).
struct Map {
    std::shared_ptr<nav2_costmap_2d::Costmap2DROS> ros;
    nav2_costmap_2d::Costmap2D* costmap;
};

struct Smac {
    Map* map;
    nav2::LifecycleNode::SharedPtr node;
    std::string name = "GridBased";
    nav2_smac_planner::SearchInfo search_info;
    float tolerance;
    bool allow_unknown;
    int max_iterations, max_on_approach_iterations, terminal_checking_interval;
    double max_planning_time;
    nav2_smac_planner::GridCollisionChecker collision_checker{nullptr, 1, nullptr};
    std::unique_ptr<nav2_smac_planner::AStarAlgorithm<nav2_smac_planner::Node2D>> a_star;
    std::unique_ptr<nav2_smac_planner::Smoother> smoother;
    std::mutex mutex;
};

struct Theta {
    Map* map;
    nav2::LifecycleNode::SharedPtr node;
    std::string name = "GridBased";
    std::unique_ptr<nav2_theta_star_planner::ParameterHandler> param_handler;
    nav2_theta_star_planner::Parameters* params;
    std::unique_ptr<nav2_theta_star_planner::ThetaStar> planner;
};

// Poses (world metres) to cells (x, y) as floats; returns the count written.
int write_path(const nav_msgs::msg::Path& plan, double resolution, double* out, int capacity) {
    int k = 0;
    for (const auto& pose : plan.poses) {
        if (k >= capacity) break;
        out[2 * k] = pose.pose.position.x / resolution - 0.5;
        out[2 * k + 1] = pose.pose.position.y / resolution - 0.5;
        ++k;
    }
    return k;
}
}  // namespace

extern "C" {

// A costmap of nx * ny codes (row y at y * nx), `resolution` metres a cell.
void* map_create(const std::uint8_t* codes, int nx, int ny, double resolution) {
    auto* map = new Map;
    map->ros = std::make_shared<nav2_costmap_2d::Costmap2DROS>(nx, ny, resolution);
    map->costmap = map->ros->getCostmap();
    std::memcpy(map->costmap->getCharMap(), codes, static_cast<std::size_t>(nx) * ny);
    return map;
}
void map_destroy(void* handle) { delete static_cast<Map*>(handle); }

// SmacPlanner2D::configure with the plugin's declared defaults; a
// `cost_travel_multiplier` below 0 keeps its default (1.0).
void* smac_create(void* map_handle, double cost_travel_multiplier) {
    auto* s = new Smac;
    s->map = static_cast<Map*>(map_handle);
    s->node = std::make_shared<nav2::LifecycleNode>("planner_server");
    if (cost_travel_multiplier >= 0) s->node->set_parameter(s->name + ".cost_travel_multiplier", cost_travel_multiplier);
    auto& node = s->node;
    const std::string& name = s->name;
    s->tolerance = static_cast<float>(node->declare_or_get_parameter(name + ".tolerance", 0.125));
    s->search_info.cost_penalty = node->declare_or_get_parameter(name + ".cost_travel_multiplier", 1.0);
    s->allow_unknown = node->declare_or_get_parameter(name + ".allow_unknown", true);
    s->max_iterations = node->declare_or_get_parameter(name + ".max_iterations", 1000000);
    s->max_on_approach_iterations = node->declare_or_get_parameter(name + ".max_on_approach_iterations", 1000);
    s->terminal_checking_interval = node->declare_or_get_parameter(name + ".terminal_checking_interval", 5000);
    s->max_planning_time = node->declare_or_get_parameter(name + ".max_planning_time", 2.0);
    if (s->max_on_approach_iterations <= 0) s->max_on_approach_iterations = std::numeric_limits<int>::max();
    if (s->max_iterations <= 0) s->max_iterations = std::numeric_limits<int>::max();
    s->collision_checker = nav2_smac_planner::GridCollisionChecker(s->map->ros, 1, node);
    s->collision_checker.setFootprint(s->map->ros->getRobotFootprint(), true, 0.0);
    s->a_star = std::make_unique<nav2_smac_planner::AStarAlgorithm<nav2_smac_planner::Node2D>>(
        nav2_smac_planner::MotionModel::TWOD, s->search_info);
    s->a_star->initialize(s->allow_unknown, s->max_iterations, s->max_on_approach_iterations,
                          s->terminal_checking_interval, s->max_planning_time, 0.0, 1);
    nav2_smac_planner::SmootherParams params;
    params.get(node, name);
    params.holonomic_ = true;
    s->smoother = std::make_unique<nav2_smac_planner::Smoother>(params);
    s->smoother->initialize(1e-50);
    return s;
}
void smac_destroy(void* handle) { delete static_cast<Smac*>(handle); }

// One SmacPlanner2D::createPlan. Writes the smoothed plan's points (x, y in
// cells, start first) to `path` and the A* path's cells (before the
// smoother, start first) to `raw`, each up to `capacity` points; `raw_count`
// receives the A* path's length. `times`: the whole request, the A* search
// (createPath), the smoother (seconds). `iterations`: createPath's count.
// Returns the number of smoothed points; 0 no valid path, -1 cancelled
// (max_planning_time), -2 max_iterations, -3 start occupied.
int smac_request(void* handle, int start_x, int start_y, int goal_x, int goal_y, double* path, int capacity,
                 double* raw, int* raw_count, double* times, int* iterations) {
    auto& s = *static_cast<Smac*>(handle);
    const auto t0 = Clock::now();
    auto t1 = t0, t2 = t0;
    std::lock_guard<std::mutex> lock_reinit(s.mutex);
    const auto a = Clock::now();
    nav2_costmap_2d::Costmap2D* costmap = s.map->costmap;
    std::unique_lock<nav2_costmap_2d::Costmap2D::mutex_t> lock(*(costmap->getMutex()));
    s.a_star->setCollisionChecker(&s.collision_checker);
    const auto start = cell_pose(*costmap, start_x, start_y), goal = cell_pose(*costmap, goal_x, goal_y);
    float mx_start, my_start, mx_goal, my_goal;
    costmap->worldToMapContinuous(start.pose.position.x, start.pose.position.y, mx_start, my_start);
    s.a_star->setStart(mx_start, my_start, 0);
    costmap->worldToMapContinuous(goal.pose.position.x, goal.pose.position.y, mx_goal, my_goal);
    s.a_star->setGoal(mx_goal, my_goal, 0);
    nav_msgs::msg::Path plan;
    geometry_msgs::msg::PoseStamped pose;
    pose.pose.orientation.w = 1.0;
    *raw_count = 0;
    if (std::floor(mx_start) == std::floor(mx_goal) && std::floor(my_start) == std::floor(my_goal)) {
        pose.pose = goal.pose;
        plan.poses.push_back(pose);
    } else {
        nav2_smac_planner::Node2D::CoordinateVector cells;
        int num_iterations = 0;
        const auto cancel = [] { return false; };
        bool found = false;
        int status = 0;
        try {
            found = s.a_star->createPath(cells, num_iterations,
                                         s.tolerance / static_cast<float>(costmap->getResolution()), cancel);
        } catch (const nav2_core::PlannerCancelled&) {
            status = -1;
        } catch (const nav2_core::PlannerTimedOut&) {
            status = -1;
        }
        *iterations = num_iterations;
        t1 = Clock::now();
        if (!found) {
            if (status == 0)
                status = num_iterations == 1 ? -3 : num_iterations < s.a_star->getMaxIterations() ? 0 : -2;
            times[0] = seconds(t0, t1);
            times[1] = seconds(t0, t1);
            times[2] = 0;
            return status;
        }
        const bool reached_goal_cell =
            std::floor(cells.front().x) == std::floor(mx_goal) && std::floor(cells.front().y) == std::floor(my_goal);
        plan.poses.reserve(cells.size());
        for (int i = static_cast<int>(cells.size()) - 1; i >= 0; --i) {
            pose.pose = nav2_smac_planner::getWorldCoords(cells[i].x, cells[i].y, costmap);
            plan.poses.push_back(pose);
        }
        for (int i = static_cast<int>(cells.size()) - 1, k = 0; i >= 0 && k < capacity; --i, ++k) {
            raw[2 * k] = cells[i].x;
            raw[2 * k + 1] = cells[i].y;
            *raw_count = k + 1;
        }
        const auto b = Clock::now();
        const double time_remaining = s.max_planning_time - seconds(a, b);
        s.smoother->smooth(plan, costmap, time_remaining,
                           s.map->ros->getUseRadius() ? std::vector<geometry_msgs::msg::Point>()
                                                      : s.map->ros->getRobotFootprint());
        if (reached_goal_cell && !plan.poses.empty()) plan.poses.back().pose.position = goal.pose.position;
    }
    t2 = Clock::now();
    times[0] = seconds(t0, t2);
    times[1] = seconds(t0, t1);
    times[2] = seconds(t1, t2);
    // getWorldCoords puts a cell's pose at its corner (origin + x r): back to cells without the half-cell shift.
    int k = 0;
    for (const auto& p : plan.poses) {
        if (k >= capacity) break;
        path[2 * k] = p.pose.position.x / costmap->getResolution();
        path[2 * k + 1] = p.pose.position.y / costmap->getResolution();
        ++k;
    }
    return k;
}

// ThetaStarPlanner::configure with the plugin's declared defaults.
void* theta_create(void* map_handle) {
    auto* t = new Theta;
    t->map = static_cast<Map*>(map_handle);
    t->node = std::make_shared<nav2::LifecycleNode>("planner_server");
    t->param_handler =
        std::make_unique<nav2_theta_star_planner::ParameterHandler>(t->node, t->name, t->node->get_logger());
    t->params = t->param_handler->getParams();
    t->planner = std::make_unique<nav2_theta_star_planner::ThetaStar>(t->params);
    t->planner->costmap_ = t->map->costmap;
    return t;
}
void theta_destroy(void* handle) { delete static_cast<Theta*>(handle); }

// One ThetaStarPlanner::createPlan (its getPlan and linearInterpolation
// included). Writes the interpolated plan's points (x, y in cells, start
// first) to `path` and Theta*'s vertices to `raw` (up to `capacity` each;
// `raw_count` their number). `times`: the whole request, generatePath.
// `iterations`: ThetaStar::nodes_opened. The start cell, cleared to
// FREE_SPACE by clearStart as in nav2, is restored after the request (nav2's
// next costmap update does that). Returns the number of points; 0 no valid
// path, -3 start or goal unsafe (isUnsafeToPlan, lethal goal).
int theta_request(void* handle, int start_x, int start_y, int goal_x, int goal_y, double* path, int capacity,
                  double* raw, int* raw_count, double* times, int* iterations) {
    auto& t = *static_cast<Theta*>(handle);
    nav2_costmap_2d::Costmap2D* costmap = t.planner->costmap_;
    const unsigned char saved = costmap->getCost(start_x, start_y);
    const auto t0 = Clock::now();
    auto t1 = t0, t2 = t0;
    int status = 0;
    *raw_count = 0;
    nav_msgs::msg::Path global_path;
    {
        std::lock_guard<std::mutex> lock_reinit(t.param_handler->getMutex());
        std::unique_lock<nav2_costmap_2d::Costmap2D::mutex_t> lock(*(costmap->getMutex()));
        const auto start = cell_pose(*costmap, start_x, start_y), goal = cell_pose(*costmap, goal_x, goal_y);
        unsigned int mx_start, my_start, mx_goal, my_goal;
        costmap->worldToMap(start.pose.position.x, start.pose.position.y, mx_start, my_start);
        costmap->worldToMap(goal.pose.position.x, goal.pose.position.y, mx_goal, my_goal);
        if (costmap->getCost(mx_goal, my_goal) == nav2_costmap_2d::LETHAL_OBSTACLE) {
            status = -3;
        } else if (mx_start == mx_goal && my_start == my_goal) {
            geometry_msgs::msg::PoseStamped pose;
            pose.pose = start.pose;
            global_path.poses.push_back(pose);
        } else {
            t.planner->clearStart();
            t.planner->setStartAndGoal(start, goal);
            std::vector<coordsW> raw_path;
            if (t.planner->isUnsafeToPlan()) {
                status = -3;
            } else {
                t1 = Clock::now();
                const bool found = t.planner->generatePath(raw_path, [] { return false; });
                t2 = Clock::now();
                if (found) {
                    // ThetaStarPlanner::linearInterpolation(raw_path, resolution).
                    const double dist_bw_points = costmap->getResolution();
                    geometry_msgs::msg::PoseStamped p1;
                    for (unsigned int j = 0; j < raw_path.size() - 1; j++) {
                        coordsW pt1 = raw_path[j];
                        p1.pose.position.x = pt1.x;
                        p1.pose.position.y = pt1.y;
                        global_path.poses.push_back(p1);
                        coordsW pt2 = raw_path[j + 1];
                        double distance = std::hypot(pt2.x - pt1.x, pt2.y - pt1.y);
                        int loops = static_cast<int>(distance / dist_bw_points);
                        double sin_alpha = (pt2.y - pt1.y) / distance;
                        double cos_alpha = (pt2.x - pt1.x) / distance;
                        for (int k = 1; k < loops; k++) {
                            p1.pose.position.x = pt1.x + k * dist_bw_points * cos_alpha;
                            p1.pose.position.y = pt1.y + k * dist_bw_points * sin_alpha;
                            global_path.poses.push_back(p1);
                        }
                    }
                    const double r = costmap->getResolution();
                    for (int k = 0; k < static_cast<int>(raw_path.size()) && k < capacity; ++k) {
                        raw[2 * k] = raw_path[k].x / r - 0.5;
                        raw[2 * k + 1] = raw_path[k].y / r - 0.5;
                        *raw_count = k + 1;
                    }
                }
            }
        }
    }
    const auto t3 = Clock::now();
    *iterations = t.planner->nodes_opened;
    costmap->setCost(start_x, start_y, saved);
    times[0] = seconds(t0, t3);
    times[1] = seconds(t1, t2);
    if (status < 0) return status;
    return write_path(global_path, costmap->getResolution(), path, capacity);
}
}
