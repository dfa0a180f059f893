// rmb/astar.hpp — entry header of the rmbcore C++ core.
//
//   #include <rmb/astar.hpp>
//
//   rmb::GridMatrix grid = rmb::GridMatrix::Zero(64, 64);   // non-zero = obstacle
//   rmb::Options options;                                    // RMB A*, n = 3, alpha = 0.007
//   rmb::Result r = rmb::plan(grid, {0, 0}, {63, 63}, options);
//   if (r) { /* r.waypoints, r.cost, r.expanded ... */ }
//
// Conventions: cells are (row, col); 8-connected moves with the diagonal rule
// of Options::diagonal (no corner cutting by default); a path's waypoints run
// from start to goal, both included; cost is the polyline's Euclidean length.
// See registry.hpp for the planners, their capabilities and the options,
// types.hpp for cells and results, planner.hpp for Planner.
#pragma once

#include "best_first.hpp"
#include "bitgrid.hpp"
#include "bits.hpp"
#include "corridor.hpp"
#include "grid.hpp"
#include "jps.hpp"
#include "jps_plus.hpp"
#include "motion_block.hpp"
#include "planner.hpp"
#include "registry.hpp"
#include "search_state.hpp"
#include "types.hpp"
#include "uninformed.hpp"
#include "workspace.hpp"
