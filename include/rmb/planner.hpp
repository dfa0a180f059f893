// rmb/planner.hpp — one interface for every planner in the registry.
//
//   rmb::Planner planner(grid);               // owns the search buffers
//   rmb::Result r = planner.plan(start, goal, options);
//   rmb::Planner weighted(grid, costs);       // per-cell traversal costs (float, >= 1)
//   rmb::Planner costmap(codes, rmb::CostmapModel{2.0});  // nav2 costmap codes, copied
//   costmap.update_costmap(new_codes);        // a changed costmap, or a window of it
//
// A Planner keeps its buffers between queries on the same grid, so a query
// allocates nothing proportional to the grid, and its search state grows with
// what the searches touch (search_state.hpp). The grid's (and costs') memory
// must outlive the Planner; a costmap Planner owns its copy of the codes
// (one byte per cell) and changes only through update_costmap.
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

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>

#include "best_first.hpp"
#include "cost_search.hpp"
#include "corridor.hpp"
#include "grid.hpp"
#include "jps.hpp"
#include "jps_cost.hpp"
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

// How nav2 costmap codes (0 free, 1..252 inflated, 253 inscribed, 254
// lethal, 255 unknown) become what a Planner searches, the rule of
// rmbcore.traversal_costs (docs/design.md §6): a free or inflated cell with
// code c costs float(1 + cost_travel_multiplier * c / 252) to enter,
// inscribed and lethal cells are blocked, unknown cells are blocked
// (unknown = -1) or cost as the code `unknown` (0..252).
struct CostmapModel {
    static constexpr int blocked_unknown = -1;
    double cost_travel_multiplier = 2.0;
    int unknown = blocked_unknown;

    void validate() const {
        if (!(cost_travel_multiplier >= 0.0) ||
            !(1.0 + cost_travel_multiplier <= static_cast<double>(std::numeric_limits<float>::max())))
            throw InvalidOption("cost_travel_multiplier must be a number >= 0 whose costs fit in float32, got " +
                                number_text(cost_travel_multiplier));
        if (unknown < blocked_unknown || unknown > 252)
            throw InvalidOption("unknown must be -1 (blocked) or a code 0..252, got " + std::to_string(unknown));
    }
};

class Planner {
  public:
    // The first code a costmap Planner's grid treats as blocked.
    static constexpr std::uint8_t costmap_blocked_from = 253;
    explicit Planner(const GridView& grid) : grid_(grid) { workspace_.prepare(grid_); }
    Planner(const GridView& grid, const CostView& costs) : grid_(grid) {
        costs_ = checked_costs(grid_, costs, max_cost_);
        workspace_.prepare(grid_);
    }

    // Plans over a nav2 costmap: the codes are copied (and mapped as `model`
    // says: one pass, one byte per cell), so the caller's array may change
    // afterwards without effect; update_costmap hands the Planner a new one.
    Planner(const GridView& codes, const CostmapModel& model) : grid_(codes), costmap_(std::make_unique<Costmap>()) {
        model.validate();
        for (int c = 0; c < 256; ++c) {
            // The float a cost array from traversal_costs holds, widened: the
            // same search, bit for bit, as planning over that array.
            const double cost = c <= 252 ? static_cast<double>(static_cast<float>(
                                               1.0 + (model.cost_travel_multiplier / 252.0) * static_cast<double>(c)))
                                         : std::numeric_limits<double>::infinity();
            costmap_->table[c] = cost;
            costmap_->diagonal[c] = search_sqrt2 * cost;
            costmap_->stored[c] = static_cast<std::uint8_t>(
                c <= 252 ? c : (c == 255 && model.unknown != CostmapModel::blocked_unknown ? model.unknown : 254));
        }
        costmap_->model = model;
        costmap_->codes.resize(codes.rows(), codes.cols());
        // The flat state's limit counts the map's cells, as for float costs (cost_search_applies).
        if (static_cast<std::size_t>(codes.rows()) * static_cast<std::size_t>(codes.cols()) <=
            cost_search_flat_max_cells)
            costmap_->padded.build(static_cast<int>(codes.rows()), static_cast<int>(codes.cols()));
        copy_codes(codes, 0, 0);
        bind_costmap();
    }

    bool is_costmap() const { return costmap_ != nullptr && costmap_->codes.size() > 0; }

    // A changed costmap of the same shape: every cell re-read (and mapped)
    // from `codes`. Not to be called while another thread plans on this Planner.
    void update_costmap(const GridView& codes) {
        require_costmap();
        if (codes.rows() != grid_.rows() || codes.cols() != grid_.cols())
            throw InvalidOption("the updated costmap has shape (" + std::to_string(codes.rows()) + ", " +
                                std::to_string(codes.cols()) + "), the planner's (" + std::to_string(grid_.rows()) +
                                ", " + std::to_string(grid_.cols()) + ")");
        copy_codes(codes, 0, 0);
        refresh_cost_jumps(0, 0, grid_.rows(), grid_.cols());
    }
    // A changed window of the costmap (what nav2's costmap_updates carries):
    // `window` replaces the cells from (row, col) on.
    void update_costmap(const GridView& window, int row, int col) {
        require_costmap();
        if (row < 0 || col < 0 || window.rows() > grid_.rows() - row || window.cols() > grid_.cols() - col)
            throw InvalidOption("a window of shape (" + std::to_string(window.rows()) + ", " +
                                std::to_string(window.cols()) + ") at " + cell_text({row, col}) +
                                " does not fit the costmap of shape (" + std::to_string(grid_.rows()) + ", " +
                                std::to_string(grid_.cols()) + ")");
        copy_codes(window, row, col);
        refresh_cost_jumps(row, col, row + static_cast<int>(window.rows()), col + static_cast<int>(window.cols()));
    }
    // The costmap as the Planner holds it: codes 0..252 free (their cost),
    // 254 blocked (inscribed, lethal, and unknown when the model blocks it).
    const GridMatrix& costmap_codes() const {
        require_costmap();
        return costmap_->codes;
    }
    const CostmapModel& costmap_model() const {
        require_costmap();
        return costmap_->model;
    }

    // Points the planner at another grid (and drops any costs), keeping its
    // buffers. The new grid's memory must outlive the next queries.
    void rebind(const GridView& grid) {
        rebind_unchanged(grid);
        tables_ = std::make_unique<GridTables>();
        max_cost_ = 0.0;
    }
    void rebind(const GridView& grid, const CostView& costs) {
        double max_cost = 0.0;
        const GridCosts checked = checked_costs(Grid(grid), costs, max_cost);  // throws before anything changes
        rebind(grid);
        costs_ = checked;
        max_cost_ = max_cost;
    }

    // Points the planner at a grid whose cells equal those of the current one
    // (the caller checked), keeping the jps / jps_plus tables built from them.
    void rebind_unchanged(const GridView& grid) {
        grid_ = Grid(grid);
        costs_ = {};
        costmap_.reset();
        workspace_.prepare(grid_);
    }

    // The bit-packed grid of jps, built on first use. Once built, a query
    // reads it through one acquire load (no call_once per query).
    const BitGrids& bit_grids() const {
        if (const BitGrids* built = tables_->bits_ready.load(std::memory_order_acquire)) return *built;
        std::call_once(tables_->bits_built, [&] {
            tables_->bits = std::make_unique<const BitGrids>(grid_);
            tables_->bits_ready.store(tables_->bits.get(), std::memory_order_release);
        });
        return *tables_->bits;
    }
    // The jump table of jps_plus, built on first use (read as bit_grids is).
    const JumpTable& jump_table() const {
        if (const JumpTable* built = tables_->jumps_ready.load(std::memory_order_acquire)) return *built;
        std::call_once(tables_->jumps_built, [&] {
            tables_->jumps = std::make_unique<const JumpTable>(grid_);
            tables_->jumps_ready.store(tables_->jumps.get(), std::memory_order_release);
        });
        return *tables_->jumps;
    }

    // The pass-through flags of jps_cost, built on first use.
    const CostJumpGrid& cost_jumps() const {
        std::call_once(tables_->cost_jumps_built,
                       [&] { tables_->cost_jumps = std::make_unique<CostJumpGrid>(grid_, costs_); });
        return *tables_->cost_jumps;
    }

    const Grid& grid() const { return grid_; }
    bool has_costs() const { return costs_.any(); }
    static constexpr std::size_t state_bytes_per_cell() { return SearchState::bytes_per_cell(); }
    // Bytes the Planner's own workspace holds now (Workspace::allocated_bytes).
    std::size_t state_allocated_bytes() const { return workspace_.allocated_bytes(); }
    // Frees what the Planner's own workspace allocated so far.
    void release_buffers() { workspace_.release(); }

    // Throws OutOfGrid, BlockedCell or InvalidOption for bad input; "no path"
    // is a result, not an exception.
    Result plan(Cell start, Cell goal, const Options& options) { return plan(start, goal, options, workspace_); }

    // The same with the caller's buffers: safe to call from several threads
    // at once, each with its own Workspace.
    Result plan(Cell start, Cell goal, const Options& options, Workspace& workspace) const {
        check(options, has_costs());
        grid_.require_free(start, "start");
        grid_.require_free(goal, "goal");
        if ((options.cancel != nullptr && options.cancel->load(std::memory_order_relaxed)) ||
            (options.interrupt != nullptr && options.interrupt->load(std::memory_order_relaxed))) {
            // Cancelled before it began: no per-grid table built, no search run (limits.hpp).
            Result cancelled;
            cancelled.status = Status::cancelled;
            cancelled.cost = cancelled.weighted_cost = std::numeric_limits<double>::infinity();
            return cancelled;
        }
        workspace.prepare(grid_);
        workspace.searched = {};
        const auto t0 = std::chrono::steady_clock::now();
        Result result = dispatch(start, goal, options, workspace);
        const auto t1 = std::chrono::steady_clock::now();
        result.time_s = std::chrono::duration<double>(t1 - t0).count();
        const auto searched = workspace.searched == decltype(t0){} ? t1 : workspace.searched;
        result.search_time_s = std::chrono::duration<double>(searched - t0).count();
        if (result.found()) {
            result.cost = polyline_cost(result.waypoints);
            result.weighted_cost = has_costs() ? reported_weighted_cost(result.waypoints, costs_) : result.cost;
        } else {
            result.cost = result.weighted_cost = std::numeric_limits<double>::infinity();
        }
        return result;
    }

  private:
    void require_costmap() const {
        if (!is_costmap()) throw InvalidOption("this planner was not made from a costmap");
    }
    void copy_codes(const GridView& from, int row, int col) {
        const auto& stored = costmap_->stored;
        const bool whole = from.rows() == costmap_->codes.rows() && from.cols() == costmap_->codes.cols();
        const bool tracked = !costmap_->padded.empty();  // the cost search reads max_cost_
        const int before = tracked && !whole ? top_free_code(row, col, from.rows(), from.cols()) : -1;
        for (Eigen::Index r = 0; r < from.rows(); ++r) {
            const std::uint8_t* in = from.data() + r * from.outerStride();
            std::uint8_t* out = costmap_->codes.data() + (row + r) * costmap_->codes.cols() + col;
            for (Eigen::Index c = 0; c < from.cols(); ++c) out[c] = stored[in[c]];
            if (tracked)
                std::memcpy(costmap_->padded.row(static_cast<int>(row + r)) + col, out,
                            static_cast<std::size_t>(from.cols()));
        }
        if (!tracked) return;
        // max_cost_ is the cost of the largest code of a free cell, as checked_costs takes the largest
        // cost of a free cell (the same bucket-fit rule). A window that held the largest code and no
        // longer does makes the whole map read again.
        const int after = top_free_code(row, col, from.rows(), from.cols());
        if (whole || after >= costmap_->top)
            costmap_->top = after;
        else if (before == costmap_->top)
            costmap_->top = top_free_code(0, 0, costmap_->codes.rows(), costmap_->codes.cols());
        max_cost_ = costmap_->top < 0 ? 0.0 : costmap_->table[static_cast<std::size_t>(costmap_->top)];
    }
    // The largest code below costmap_blocked_from in a window of the codes, -1 when none is.
    int top_free_code(Eigen::Index row, Eigen::Index col, Eigen::Index rows, Eigen::Index cols) const {
        std::uint8_t top = 0;  // the code + 1
        for (Eigen::Index r = row; r < row + rows; ++r) {
            const std::uint8_t* in = costmap_->codes.data() + r * costmap_->codes.cols() + col;
            for (Eigen::Index c = 0; c < cols; ++c)
                top = std::max(top, static_cast<std::uint8_t>(in[c] < costmap_blocked_from ? in[c] + 1 : 0));
        }
        return static_cast<int>(top) - 1;
    }
    // jps_cost's flags over a changed window, if they were built (the others are built afresh when asked).
    void refresh_cost_jumps(int r0, int c0, int r1, int c1) {
        if (tables_->cost_jumps) tables_->cost_jumps->refresh(grid_, costs_, r0, c0, r1, c1);
    }
    void bind_costmap() {
        grid_ = Grid(GridView(costmap_->codes), costmap_blocked_from);
        costs_ = CodeCosts{costmap_->codes.data(), static_cast<std::ptrdiff_t>(costmap_->codes.cols()),
                           costmap_->table.data(), costmap_->diagonal.data()};
        workspace_.prepare(grid_);
        tables_ = std::make_unique<GridTables>();
    }

    // Costs must match the grid's shape and be finite and >= 1 on free cells
    // (obstacle cells are never entered; their values are not read).
    static GridCosts checked_costs(const Grid& grid, const CostView& costs, double& max_cost) {
        max_cost = 0.0;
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
                if (!grid.blocked(r, c) && v > max_cost) max_cost = v;
            }
        return GridCosts{costs.data(), static_cast<std::ptrdiff_t>(costs.outerStride())};
    }

    Result dispatch(Cell start, Cell goal, const Options& options, Workspace& ws) const {
        if (options.open_list == OpenListKind::automatic &&
            (options.algorithm == Algorithm::astar || options.algorithm == Algorithm::dijkstra)) {
            // Without costs, auto is the indexed OPEN list (dispatch_automatic), run as is.
            if (!has_costs()) {
                if (options.algorithm == Algorithm::astar)
                    return astar_search(grid_, ws, start, goal, options, costs_, OpenListKind::indexed);
                return dijkstra_search(grid_, ws, start, goal, options, costs_, OpenListKind::indexed);
            }
            return dispatch_automatic(start, goal, options, ws);
        }
        switch (options.algorithm) {
            case Algorithm::astar:
                if (cost_search_applies(options))
                    return with_heuristic(options, goal, 1.0, [&](auto heuristic) {
                        return run_cost_search<true>(ws, start, goal, options, heuristic);
                    });
                return astar_search(grid_, ws, start, goal, options, costs_);
            case Algorithm::dijkstra:
                if (cost_search_applies(options))
                    return run_cost_search<false>(ws, start, goal, options, ZeroHeuristic{});
                return dijkstra_search(grid_, ws, start, goal, options, costs_);
            case Algorithm::bfs: return bfs_search(grid_, ws, start, goal, options);
            case Algorithm::dfs: return dfs_search(grid_, ws, start, goal, options);
            case Algorithm::rmb: return rmb_corridor_search(grid_, ws, start, goal, options, costs_);
            // plan() has checked the options against the planner's row (check): the
            // searches run without checking them again.
            case Algorithm::jps:
                return jump_point_search(grid_, ws, OnlineJumps(grid_, bit_grids(), goal), start, goal, options);
            case Algorithm::jps_plus:
                return jump_point_search(grid_, ws, TableJumps(grid_, jump_table(), goal), start, goal, options);
            case Algorithm::jps2:
                return jump_point_search<true>(grid_, ws, OnlineJumps(grid_, bit_grids(), goal), start, goal, options);
            case Algorithm::jps2_plus:
                return jump_point_search<true>(grid_, ws, TableJumps(grid_, jump_table(), goal), start, goal, options);
            case Algorithm::jps_cost: return jps_cost_search(grid_, costs_, cost_jumps(), ws, start, goal, options);
        }
        throw InvalidOption("unknown algorithm");
    }

    // open_list = auto (the default) for astar and dijkstra. Over costs, the
    // fastest exact search: astar (weight 1) runs jps_cost where at least
    // jps_cost_min_pass_share of the cells are pass-through or the cost search
    // does not fit, else the cost search; dijkstra the cost search (or the
    // radix heap). Otherwise the indexed OPEN list (docs/design.md §6).
    Result dispatch_automatic(Cell start, Cell goal, const Options& given, Workspace& ws) const {
        Options options = given;
        options.open_list = OpenListKind::indexed;
        if (has_costs() && (options.algorithm == Algorithm::dijkstra || options.weight == 1.0)) {
            options.open_list = OpenListKind::radix;
            const bool fits = cost_search_applies(options);
            if (options.algorithm == Algorithm::astar) {
                if (!fits || cost_jumps().pass_share() >= jps_cost_min_pass_share)
                    return jps_cost_search(grid_, costs_, cost_jumps(), ws, start, goal, options);
                return with_heuristic(options, goal, 1.0, [&](auto heuristic) {
                    return run_cost_search<true>(ws, start, goal, options, heuristic);
                });
            }
            if (fits) return run_cost_search<false>(ws, start, goal, options, ZeroHeuristic{});
        }
        if (options.algorithm == Algorithm::astar) return astar_search(grid_, ws, start, goal, options, costs_);
        return dijkstra_search(grid_, ws, start, goal, options, costs_);
    }

    // astar and dijkstra over costs with the radix OPEN list run the cost
    // search (cost_search.hpp) on maps of up to cost_search_flat_max_cells.
    bool cost_search_applies(const Options& options) const {
        if (options.open_list != OpenListKind::radix || !has_costs()) return false;
        const std::size_t cells = grid_.size();  // the map's cells, for codes and float costs alike
        if (cells > cost_search_flat_max_cells) return false;
        if (costmap_ != nullptr && costmap_->padded.empty()) return false;
        return cost_search_keys_fit(cells, grid_.rows(), grid_.cols(), max_cost_);
    }
    template <bool Informed, class H>
    Result run_cost_search(Workspace& ws, Cell start, Cell goal, const Options& options, const H& h) const {
        if (costmap_ != nullptr) {
            const CodedCells cells{costmap_->padded.data(), costmap_->padded.stride(), grid_.rows(), grid_.cols(),
                                   costmap_->table.data(), costmap_->diagonal.data(),
                                   1.0 / static_cast<double>(costmap_->padded.stride())};
            return cost_search<Informed>(cells, search_sqrt2 * max_cost_, ws.cost, start, goal, options, h, ws.searched);
        }
        const FloatCells cells{&grid_, costs_.floats};
        return cost_search<Informed>(cells, search_sqrt2 * max_cost_, ws.cost, start, goal, options, h, ws.searched);
    }

    Grid grid_;
    CellCosts costs_;
    double max_cost_ = 0.0;  // the largest cost of a free cell (for cost_search_keys_fit)
    // A costmap Planner's own codes and tables (heap-held: a moved Planner keeps its views valid).
    struct Costmap {
        GridMatrix codes;
        std::array<double, 256> table{}, diagonal{};
        std::array<std::uint8_t, 256> stored{};
        CostmapModel model;
        PaddedCodes padded;  // the codes with an outside border, for the cost search (small maps)
        int top = -1;        // the largest code of a free cell (-1: none), kept while `padded` is
    };
    std::unique_ptr<Costmap> costmap_;
    Workspace workspace_;
    // Built at most once per grid; a new set on rebind.
    struct GridTables {
        std::once_flag bits_built, jumps_built, cost_jumps_built;
        std::unique_ptr<CostJumpGrid> cost_jumps;  // jps_cost's flags; update_costmap refreshes a window
        std::unique_ptr<const BitGrids> bits;
        std::unique_ptr<const JumpTable> jumps;
        // The built tables, published once each is complete (null before).
        std::atomic<const BitGrids*> bits_ready{nullptr};
        std::atomic<const JumpTable*> jumps_ready{nullptr};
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
