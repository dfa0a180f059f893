// The driver bench/navfn.py builds together with nav2's NavFn (navfn.cpp and
// navfn.hpp, fetched from navigation2 at run time, never part of rmbcore) into
// a small shared library it calls through ctypes. One request does what
// nav2's NavfnPlanner::makePlan does with a costmap (navfn_planner.cpp):
//
//   clear the robot's cell (FREE_SPACE), setNavArr(nx, ny), setCostmap(codes,
//   true, allow_unknown), setStart(goal) and setGoal(start) (NavFn propagates
//   from the robot), calcNavFnDijkstra(cancel, true) or calcNavFnAstar(cancel),
//   then, if the goal's potential is below POT_HIGH, setStart(goal) and
//   calcPath(max_cycles_factor * max(nx, ny)), the path reversed.
//
// Not done: the goal tolerance search (the bench's goals are free cells, so
// a reachable goal has its own potential) and smoothApproachToGoal (it only
// moves the last pose), nor the pose messages. Cells are (x = column,
// y = row) of the row-major code array, as in a nav2 costmap.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "nav2_core/planner_exceptions.hpp"
#include "nav2_navfn_planner/navfn.hpp"

namespace {
using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }
}  // namespace

extern "C" {

void* navfn_create() { return new nav2_navfn_planner::NavFn(1, 1); }
void navfn_destroy(void* handle) { delete static_cast<nav2_navfn_planner::NavFn*>(handle); }

// One planning request. `codes` is the nav2 costmap (uint8, nx * ny, row y at
// y * nx); it is modified only for the duration of the call (the robot's cell
// is cleared, then restored). Writes up to `capacity` path points (x, y pairs,
// in cells, start first) to `path`. `times` receives: the whole request,
// setNavArr + setCostmap, the propagation, the path extraction (seconds).
// Returns the number of points; 0 when no path, -1 when the potential
// propagation was cancelled past `time_limit` seconds, -2 when the goal was
// reached by the potential but calcPath failed (max_cycles, gradient).
int navfn_request(void* handle, std::uint8_t* codes, int nx, int ny, int start_x, int start_y, int goal_x,
                  int goal_y, int use_astar, int allow_unknown, int max_cycles_factor, double time_limit,
                  float* path, int capacity, double* times) {
    auto& navfn = *static_cast<nav2_navfn_planner::NavFn*>(handle);
    const auto t0 = Clock::now();
    std::uint8_t& robot_cell = codes[static_cast<std::size_t>(start_y) * nx + start_x];
    const std::uint8_t saved = robot_cell;
    robot_cell = 0;  // clearRobotCell: FREE_SPACE
    navfn.setNavArr(nx, ny);
    navfn.setCostmap(codes, true, allow_unknown != 0);
    robot_cell = saved;
    const auto t1 = Clock::now();
    int map_start[2] = {start_x, start_y}, map_goal[2] = {goal_x, goal_y};
    navfn.setStart(map_goal);
    navfn.setGoal(map_start);
    const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(time_limit));
    const auto cancel = [&] { return Clock::now() > deadline; };
    int status = 0;
    try {
        if (use_astar)
            navfn.calcNavFnAstar(cancel);
        else
            navfn.calcNavFnDijkstra(cancel, true);
    } catch (const nav2_core::PlannerCancelled&) {
        status = -1;
    }
    const auto t2 = Clock::now();
    auto t3 = t2;
    if (status == 0 && navfn.potarr[static_cast<std::size_t>(goal_y) * nx + goal_x] < POT_HIGH) {
        navfn.setStart(map_goal);
        const int max_cycles = (nx >= ny ? nx : ny) * max_cycles_factor;
        const int length = navfn.calcPath(max_cycles);
        t3 = Clock::now();
        if (length == 0) {
            status = -2;
        } else {
            const float* x = navfn.getPathX();
            const float* y = navfn.getPathY();
            const int len = navfn.getPathLen();
            int k = 0;
            for (int i = len - 1; i >= 0 && k < capacity; --i, ++k) {
                path[2 * k] = x[i];
                path[2 * k + 1] = y[i];
            }
            status = k;
        }
    }
    times[0] = seconds(t0, t3);
    times[1] = seconds(t0, t1);
    times[2] = seconds(t1, t2);
    times[3] = seconds(t2, t3);
    return status;
}

// setNavArr + setCostmap alone, as a request pays them: the cost of handing
// NavFn a changed costmap.
double navfn_set_costmap(void* handle, const std::uint8_t* codes, int nx, int ny, int allow_unknown) {
    auto& navfn = *static_cast<nav2_navfn_planner::NavFn*>(handle);
    const auto t0 = Clock::now();
    navfn.setNavArr(nx, ny);
    navfn.setCostmap(codes, true, allow_unknown != 0);
    return seconds(t0, Clock::now());
}

// Cells whose potential the last propagation set (below POT_HIGH).
int navfn_reached_cells(void* handle) {
    auto& navfn = *static_cast<nav2_navfn_planner::NavFn*>(handle);
    int reached = 0;
    for (int i = 0; i < navfn.ns; ++i) reached += navfn.potarr[i] < POT_HIGH;
    return reached;
}
}
