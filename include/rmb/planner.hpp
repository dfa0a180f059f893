// rmb/planner.hpp — one interface for every planner in the registry.
//
//   rmb::Planner planner(grid);               // owns the search buffers
//   rmb::Result r = planner.plan(start, goal, options);
//
// A Planner keeps its buffers between queries on the same grid, so a query
// allocates nothing proportional to the grid. The grid's memory must outlive
// the Planner. A Planner is not thread-safe; use one per thread.
//
// Per-grid tables are built on the first query that needs them and kept
// until `rebind`: the bit-packed grid of jps (bitgrid.hpp) and the jump table
// of jps_plus (jps_plus.hpp). Planners on one grid can share one jump table
// (`share_jump_table`), read-only.
#pragma once

#include <chrono>
#include <limits>
#include <memory>

#include "grid.hpp"
#include "jps.hpp"
#include "jps_plus.hpp"
#include "motion_block.hpp"
#include "types.hpp"
#include "uninformed.hpp"
#include "workspace.hpp"

namespace rmb {

class Planner {
  public:
    explicit Planner(const GridView& grid) : grid_(checked(grid)) { workspace_.prepare(grid_); }

    // Points the planner at another grid, keeping its buffers: they are
    // reallocated only when the number of cells changes. The new grid's
    // memory must outlive the next queries.
    void rebind(const GridView& grid) {
        grid_ = checked(grid);
        workspace_.prepare(grid_);
        bits_.reset();
        jump_table_.reset();
    }

    // The bit-packed grid of jps, built on first use.
    const BitGrids& bit_grids() {
        if (!bits_) bits_ = std::make_unique<const BitGrids>(grid_);
        return *bits_;
    }
    // The jump table of jps_plus, built on first use.
    const std::shared_ptr<const JumpTable>& jump_table() {
        if (!jump_table_) jump_table_ = std::make_shared<const JumpTable>(grid_);
        return jump_table_;
    }
    // Uses `table`, built for this planner's grid (same shape), until `rebind`.
    void share_jump_table(std::shared_ptr<const JumpTable> table) {
        if (!table || table->rows() != grid_.rows() || table->cols() != grid_.cols())
            throw InvalidOption("share_jump_table: the table was built for another grid shape");
        jump_table_ = std::move(table);
    }

    const Grid& grid() const { return grid_; }
    std::size_t state_bytes_per_cell() const { return workspace_.state.bytes_per_cell(); }

    // Throws OutOfGrid, BlockedCell or InvalidOption for bad input; "no path"
    // is a result, not an exception.
    Result plan(Cell start, Cell goal, const Options& options) {
        options.validate();
        grid_.require_free(start, "start");
        grid_.require_free(goal, "goal");
        const auto t0 = std::chrono::steady_clock::now();
        Result result = dispatch(start, goal, options);
        const auto t1 = std::chrono::steady_clock::now();
        result.time_s = std::chrono::duration<double>(t1 - t0).count();
        result.cost = result.found() ? polyline_cost(result.waypoints) : std::numeric_limits<double>::infinity();
        return result;
    }

  private:
    static Grid checked(const GridView& view) {
        const Grid grid(view);
        if (grid.rows() <= 0 || grid.cols() <= 0)
            throw InvalidOption("the grid is empty: shape (" + std::to_string(grid.rows()) + ", " +
                                std::to_string(grid.cols()) + ")");
        if (grid.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
            throw InvalidOption("the grid has " + std::to_string(grid.size()) +
                                " cells; at most 2^31 - 1 are supported");
        return grid;
    }

    Result dispatch(Cell start, Cell goal, const Options& options) {
        switch (options.algorithm) {
            case Algorithm::astar: return astar_search(grid_, workspace_, start, goal, options);
            case Algorithm::dijkstra: return dijkstra_search(grid_, workspace_, start, goal, options);
            case Algorithm::bfs: return bfs_search(grid_, workspace_, start, goal, options);
            case Algorithm::dfs: return dfs_search(grid_, workspace_, start, goal, options);
            case Algorithm::rmb: return rmb_search(grid_, workspace_, start, goal, options);
            case Algorithm::jps: return jps_search(grid_, workspace_, bit_grids(), start, goal, options);
            case Algorithm::jps_plus: return jps_plus_search(grid_, workspace_, *jump_table(), start, goal, options);
        }
        throw InvalidOption("unknown algorithm");
    }

    Grid grid_;
    Workspace workspace_;
    std::unique_ptr<const BitGrids> bits_;
    std::shared_ptr<const JumpTable> jump_table_;
};

// One query on a grid, with fresh buffers. For many queries on one grid,
// keep a Planner.
inline Result plan(const GridView& grid, Cell start, Cell goal, const Options& options = {}) {
    Planner planner(grid);
    return planner.plan(start, goal, options);
}

}  // namespace rmb
