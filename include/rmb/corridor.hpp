// rmb/corridor.hpp — RMB A* with a corridor search (beyond the paper;
// docs/design.md §4, "The corridor search"): RMB finds its path, then an
// optimal search over the cell costs, restricted to the cells within
// `Options::corridor` (Chebyshev distance r >= 1) of that path, returns the
// corridor's optimum.
//
// What it guarantees: RMB's path is a chain of straight free runs, so every
// cell it passes and, with r >= 1, every orthogonal neighbour a diagonal step
// of it needs under no_corner_cut lie in the corridor; the corridor's optimum
// is therefore never worse than RMB's path, and, being a path of the grid's
// move graph, never below the grid's optimum. Found iff RMB found (the
// corridor search cannot fail where RMB's path exists; if a bound stops it,
// RMB's path stands). Of RMB's path and the corridor's, the one whose reported
// weighted cost (reported_weighted_cost) is lower is returned, the corridor's
// on a tie: the search's own sums can rank them an ulp or two otherwise.
//
// How: the corridor is a byte grid of the planner's shape (Workspace::corridor,
// kept all-blocked between queries) into which the corridor's cells are copied
// from the grid; the neighbour policy of astar then runs on it with the radix
// heap (f = g + h is monotone with weight 1 and costs >= 1), reading costs as
// astar does, and the copied cells are blocked again afterwards.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <vector>

#include "best_first.hpp"
#include "grid.hpp"
#include "motion_block.hpp"
#include "workspace.hpp"

namespace rmb {

namespace detail {

// Copies the cells within `radius` of every cell the path's segments pass
// into `ws.corridor` (a byte grid of `grid`'s shape), recording each copied
// index in `ws.corridor_cells` so it can be blocked again.
inline void mark_corridor(const Grid& grid, Workspace& ws, const std::vector<Cell>& waypoints, int radius) {
    const int rows = grid.rows(), cols = grid.cols();
    std::uint8_t* out = ws.corridor.data();
    // Copies the cells of rows r0..r1 x columns c0..c1 (clipped to the grid).
    const auto copy = [&](int r0, int r1, int c0, int c1) {
        r0 = std::max(0, r0), r1 = std::min(rows - 1, r1), c0 = std::max(0, c0), c1 = std::min(cols - 1, c1);
        for (int r = r0; r <= r1; ++r) {
            const std::uint8_t* in = grid.row_data(r);
            std::uint8_t* row = out + static_cast<std::ptrdiff_t>(r) * cols;
            for (int c = c0; c <= c1; ++c) {
                if (row[c] != Workspace::corridor_outside || in[c] == Workspace::corridor_outside) continue;
                row[c] = in[c];
                ws.corridor_cells.push_back(r * cols + c);
            }
        }
    };
    if (waypoints.empty()) return;
    const Cell first = waypoints.front();
    copy(first.row - radius, first.row + radius, first.col - radius, first.col + radius);
    // A single move shifts the square by one row and / or column: only its
    // new leading row and column are copied, so the cost is O(path x radius).
    for (std::size_t i = 1; i < waypoints.size(); ++i)
        walk_segment(waypoints[i - 1], waypoints[i], [&](Cell, Cell at, int dr, int dc) {
            if (dr != 0) {
                const int r = at.row + dr * radius;
                copy(r, r, at.col - radius, at.col + radius);
            }
            if (dc != 0) {
                const int c = at.col + dc * radius;
                copy(at.row - radius, at.row + radius, c, c);
            }
            return true;
        });
}

// The path's waypoints with the interior cells of each straight run dropped
// (the same cells, length and cost).
inline std::vector<Cell> straight_runs(const std::vector<Cell>& cells) {
    if (cells.size() <= 2) return cells;
    std::vector<Cell> out{cells.front()};
    for (std::size_t i = 1; i + 1 < cells.size(); ++i) {
        const Cell a = cells[i - 1], b = cells[i], c = cells[i + 1];
        const int dr1 = b.row - a.row, dc1 = b.col - a.col;
        const int dr2 = c.row - b.row, dc2 = c.col - b.col;
        if (dr1 != dr2 || dc1 != dc2) out.push_back(b);
    }
    out.push_back(cells.back());
    return out;
}

// Blocks again the corridor cells a search copied, however it ends.
struct CorridorReset {
    Workspace& ws;
    ~CorridorReset() {
        for (const std::int32_t i : ws.corridor_cells)
            ws.corridor[static_cast<std::size_t>(i)] = Workspace::corridor_outside;
        ws.corridor_cells.clear();
    }
};

}  // namespace detail

// RMB A*, then (Options::corridor = r >= 1) the optimal search in the corridor
// of radius r around its path. r = 0 is RMB alone.
inline Result rmb_corridor_search(const Grid& grid, Workspace& ws, Cell start, Cell goal, const Options& options,
                                  const CellCosts& cell_costs = {}) {
    const auto t0 = std::chrono::steady_clock::now();
    // RMB's own search with the radix heap where f is monotone (weight 1): the
    // corridor search settles the order among equal f anyway.
    Result result = rmb_search(grid, ws, start, goal, options, cell_costs, options.corridor > 0 && options.weight == 1.0);
    if (options.corridor <= 0 || !result.found() || result.waypoints.size() < 2) return result;

    if (ws.corridor.size() != static_cast<std::size_t>(grid.size()))
        ws.corridor.assign(static_cast<std::size_t>(grid.size()), Workspace::corridor_outside);
    ws.corridor_cells.clear();
    const detail::CorridorReset reset{ws};
    detail::mark_corridor(grid, ws, result.waypoints, options.corridor);

    // The corridor as a grid: outside cells read as blocked (corridor_outside
    // is >= every blocked_from), inside cells as the grid's own bytes.
    const GridMatrix::MapType view(ws.corridor.data(), grid.rows(), grid.cols());
    const Grid corridor(GridView(view), grid.blocked_from());

    // The second search gets what is left of the bounds.
    Options inner = options;
    inner.weight = 1.0;
    if (options.max_expansions > 0) {
        inner.max_expansions = options.max_expansions - result.expanded;
        if (inner.max_expansions <= 0) return result;
    }
    if (options.time_limit_s > 0.0) {
        inner.time_limit_s =
            options.time_limit_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (inner.time_limit_s <= 0.0) return result;
    }
    const Result refined = with_heuristic(inner, goal, 1.0, [&](auto heuristic) {
        return with_costs(cell_costs, [&](auto costs) {
            NeighbourSuccessors<decltype(heuristic), decltype(costs)> successors{corridor, inner.diagonal, heuristic,
                                                                                costs};
            return best_first_search<decltype(successors), RadixOpenList>(corridor, ws, start, goal, inner,
                                                                          successors);
        });
    });
    result.expanded += refined.expanded;
    result.generated += refined.generated;
    result.checked += refined.checked;
    if (refined.found()) {
        // The corridor's optimum is the optimum of the search's sums (search_sqrt2, in the search's
        // order); a result reports another sum of a path's moves, which can put it an ulp or two above
        // RMB's own path. Whichever path reports less is returned, the corridor's on a tie.
        std::vector<Cell> runs = detail::straight_runs(refined.waypoints);
        if (reported_weighted_cost(runs, cell_costs) <= reported_weighted_cost(result.waypoints, cell_costs))
            result.waypoints = std::move(runs);
    } else if (refined.status == Status::cancelled) {
        result.status = Status::cancelled;  // a cancel asked for no path
        result.waypoints.clear();
    }
    if (options.record_expanded)
        result.expanded_cells.insert(result.expanded_cells.end(), refined.expanded_cells.begin(),
                                     refined.expanded_cells.end());
    return result;
}

}  // namespace rmb
