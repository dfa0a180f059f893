// rmb/planner.hpp — one interface for every planner in the registry.
//
//   rmb::Planner planner(grid);               // owns the search buffers
//   rmb::Result r = planner.plan(start, goal, options);
//   rmb::Planner weighted(grid, costs);       // per-cell traversal costs (float, >= 1)
//
// A Planner keeps its buffers between queries on the same grid, so a query
// allocates nothing proportional to the grid, and its search state grows with
// what the searches touch (search_state.hpp). The grid's (and costs') memory
// must outlive the Planner.
//
// Threads: plan(start, goal, options) uses the Planner's own buffers and is
// not thread-safe. plan(start, goal, options, workspace) only reads the
// Planner, so threads may share one Planner, each with its own Workspace.
//
// Per-grid tables are built on the first query that needs them (once, even
// when threads share the Planner) and kept until `rebind`: the bit-packed
// grid of jps (bitgrid.hpp) and the jump table of jps_plus (jps_plus.hpp).
// They are not checked against the grid per query: after changing the
// grid's cells, call rebind(grid), or jps and jps_plus plan on the cells as
// they were. reuse.hpp pools Planners for one-off queries and checks.
#pragma once

#include <chrono>
#include <limits>
#include <memory>
#include <mutex>

#include "best_first.hpp"
#include "grid.hpp"
#include "jps.hpp"
#include "jps_plus.hpp"
#include "motion_block.hpp"
#include "registry.hpp"
#include "types.hpp"
#include "uninformed.hpp"
#include "workspace.hpp"

namespace rmb {

using CostMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
// A read-only view of per-cell traversal costs over caller memory.
using CostView = Eigen::Ref<const CostMatrix, 0, Eigen::OuterStride<>>;

class Planner {
  public:
    explicit Planner(const GridView& grid) : grid_(grid) { workspace_.prepare(grid_); }
    Planner(const GridView& grid, const CostView& costs) : grid_(grid) {
        costs_ = checked_costs(grid_, costs);
        workspace_.prepare(grid_);
    }

    // Points the planner at another grid (and drops any costs), keeping its
    // buffers. The new grid's memory must outlive the next queries.
    void rebind(const GridView& grid) {
        rebind_unchanged(grid);
        tables_ = std::make_unique<GridTables>();
    }
    void rebind(const GridView& grid, const CostView& costs) {
        const GridCosts checked = checked_costs(Grid(grid), costs);  // throws before anything changes
        rebind(grid);
        costs_ = checked;
    }

    // Points the planner at a grid whose cells equal those of the current one
    // (the caller checked), keeping the jps / jps_plus tables built from them.
    void rebind_unchanged(const GridView& grid) {
        grid_ = Grid(grid);
        costs_ = {};
        workspace_.prepare(grid_);
    }

    // The bit-packed grid of jps, built on first use.
    const BitGrids& bit_grids() const {
        std::call_once(tables_->bits_built, [&] { tables_->bits = std::make_unique<const BitGrids>(grid_); });
        return *tables_->bits;
    }
    // The jump table of jps_plus, built on first use.
    const JumpTable& jump_table() const {
        std::call_once(tables_->jumps_built, [&] { tables_->jumps = std::make_unique<const JumpTable>(grid_); });
        return *tables_->jumps;
    }

    const Grid& grid() const { return grid_; }
    bool has_costs() const { return costs_.data != nullptr; }
    static constexpr std::size_t state_bytes_per_cell() { return SearchState::bytes_per_cell(); }
    // Bytes of search state the Planner's own workspace holds now.
    std::size_t state_allocated_bytes() const { return workspace_.state.allocated_bytes(); }
    // Frees the search state the Planner's own workspace allocated so far.
    void release_buffers() { workspace_.state.release(); }

    // Throws OutOfGrid, BlockedCell or InvalidOption for bad input; "no path"
    // is a result, not an exception.
    Result plan(Cell start, Cell goal, const Options& options) { return plan(start, goal, options, workspace_); }

    // The same with the caller's buffers: safe to call from several threads
    // at once, each with its own Workspace.
    Result plan(Cell start, Cell goal, const Options& options, Workspace& workspace) const {
        check(options, has_costs());
        grid_.require_free(start, "start");
        grid_.require_free(goal, "goal");
        workspace.prepare(grid_);
        const auto t0 = std::chrono::steady_clock::now();
        Result result = dispatch(start, goal, options, workspace);
        const auto t1 = std::chrono::steady_clock::now();
        result.time_s = std::chrono::duration<double>(t1 - t0).count();
        if (result.found()) {
            result.cost = polyline_cost(result.waypoints);
            result.weighted_cost = has_costs() ? path_cost_over(result.waypoints) : result.cost;
        } else {
            result.cost = result.weighted_cost = std::numeric_limits<double>::infinity();
        }
        return result;
    }

  private:
    // Costs must match the grid's shape and be finite and >= 1 on free cells
    // (obstacle cells are never entered; their values are not read).
    static GridCosts checked_costs(const Grid& grid, const CostView& costs) {
        if (costs.rows() != grid.rows() || costs.cols() != grid.cols())
            throw InvalidOption("the costs have shape (" + std::to_string(costs.rows()) + ", " +
                                std::to_string(costs.cols()) + "), the grid (" + std::to_string(grid.rows()) +
                                ", " + std::to_string(grid.cols()) + ")");
        for (int r = 0; r < grid.rows(); ++r)
            for (int c = 0; c < grid.cols(); ++c) {
                const float v = costs(r, c);
                if (!grid.blocked(r, c) && !(v >= 1.0f && v <= std::numeric_limits<float>::max()))
                    throw InvalidOption("cost " + number_text(v) + " at " + cell_text({r, c}) +
                                        " is not a finite number >= 1");
            }
        return GridCosts{costs.data(), static_cast<std::ptrdiff_t>(costs.outerStride())};
    }

    // Sum over the path's single moves of length x the cost of the cell entered.
    double path_cost_over(const std::vector<Cell>& waypoints) const {
        double total = 0.0;
        for (std::size_t i = 1; i < waypoints.size(); ++i)
            walk_segment(waypoints[i - 1], waypoints[i], [&](Cell, Cell next, int dr, int dc) {
                total += (dr != 0 && dc != 0 ? sqrt2 : 1.0) * costs_.at(next.row, next.col);
                return true;
            });
        return total;
    }

    Result dispatch(Cell start, Cell goal, const Options& options, Workspace& ws) const {
        switch (options.algorithm) {
            case Algorithm::astar: return astar_search(grid_, ws, start, goal, options, costs_);
            case Algorithm::dijkstra: return dijkstra_search(grid_, ws, start, goal, options, costs_);
            case Algorithm::bfs: return bfs_search(grid_, ws, start, goal, options);
            case Algorithm::dfs: return dfs_search(grid_, ws, start, goal, options);
            case Algorithm::rmb: return rmb_search(grid_, ws, start, goal, options, costs_);
            case Algorithm::jps: return jps_search(grid_, ws, bit_grids(), start, goal, options);
            case Algorithm::jps_plus: return jps_plus_search(grid_, ws, jump_table(), start, goal, options);
        }
        throw InvalidOption("unknown algorithm");
    }

    Grid grid_;
    GridCosts costs_;
    Workspace workspace_;
    // Built at most once per grid; a new set on rebind.
    struct GridTables {
        std::once_flag bits_built, jumps_built;
        std::unique_ptr<const BitGrids> bits;
        std::unique_ptr<const JumpTable> jumps;
    };
    std::unique_ptr<GridTables> tables_ = std::make_unique<GridTables>();
};

// One query on a grid, with fresh buffers. For many queries on one grid,
// keep a Planner.
inline Result plan(const GridView& grid, Cell start, Cell goal, const Options& options = {}) {
    Planner planner(grid);
    return planner.plan(start, goal, options);
}

}  // namespace rmb
