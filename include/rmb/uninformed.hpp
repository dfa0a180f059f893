// rmb/uninformed.hpp — the paper's uninformed baselines (docs/design.md §4):
//  * bfs — FIFO, unit cost per move, a cell is marked when first pushed;
//  * dfs — LIFO, a cell is marked when first pushed, neighbours pushed in the
//    motion-model order. Its paths are long: that is the paper's point.
// Both take the goal when it is popped, like the best-first planners, and
// honour the options' bounds as they do (limits.hpp).
#pragma once

#include "grid.hpp"
#include "limits.hpp"
#include "workspace.hpp"

namespace rmb {

enum class Frontier { fifo, lifo };

inline Result uninformed_search(const Grid& grid, Workspace& ws, Cell start, Cell goal, const Options& options,
                                Frontier order) {
    Result result;
    SearchLimits limits(options);
    auto& state = ws.state;
    auto& frontier = ws.frontier;
    state.begin();
    frontier.clear();
    const DiagonalRule rule = options.diagonal;
    const int directions = direction_count(rule);
    const std::int32_t goal_index = grid.index(goal);

    state.set(grid.index(start), 0.0, SearchState::no_parent);
    frontier.push_back(grid.index(start));
    ++result.generated;
    std::size_t head = 0;  // FIFO read position; the vector is never shifted
    while (head < frontier.size()) {
        std::int32_t i;
        if (order == Frontier::fifo) {
            i = frontier[head++];
        } else {
            i = frontier.back();
            frontier.pop_back();
        }
        if (i == goal_index) {
            ws.mark_searched();
            result.status = Status::found;
            result.waypoints = reconstruct(grid, state, goal_index);
            return result;
        }
        if (limits.reached(result.expanded, result.status)) return result;
        ++result.expanded;
        const Cell c = grid.cell(i);
        if (options.record_expanded) result.expanded_cells.push_back(c);
        const double g = state.g(i) + 1.0;
        for (int d = 0; d < directions; ++d) {
            const auto [dr, dc] = motion_model[d];
            if (!grid.inside(c.row + dr, c.col + dc)) continue;
            ++result.checked;
            if (!grid.step_allowed(c.row, c.col, dr, dc, rule)) continue;
            const std::int32_t j = grid.index(c.row + dr, c.col + dc);
            if (state.seen(j)) continue;
            state.set(j, g, i);
            frontier.push_back(j);
            ++result.generated;
        }
    }
    ws.mark_searched();
    result.status = Status::no_path;
    return result;
}

inline Result bfs_search(const Grid& grid, Workspace& ws, Cell start, Cell goal, const Options& options) {
    return uninformed_search(grid, ws, start, goal, options, Frontier::fifo);
}

inline Result dfs_search(const Grid& grid, Workspace& ws, Cell start, Cell goal, const Options& options) {
    return uninformed_search(grid, ws, start, goal, options, Frontier::lifo);
}

}  // namespace rmb
