// rmb/jps.hpp — Jump Point Search (Harabor & Grastien, "Online Graph Pruning
// for Pathfinding on Grid Maps", AAAI 2011), the optimal relative of the
// paper's motion block: long straight jumps, and only the jump points where a
// path may have to turn enter OPEN.
//
// Grid model: 8-connected, no corner cutting (the MovingAI rule; a diagonal
// step needs both orthogonal neighbours free). Under that rule the pruning of
// the original, corner-cutting paper changes:
//  * a diagonal move has no forced neighbours: its successors are the two
//    cardinal components and the diagonal itself;
//  * a cardinal move d reaching cell x has a forced neighbour on side s when
//    x + s is free and x - d + s is blocked (the diagonal from the parent to
//    x + s would cut that corner); then x + s and x + d + s are successors;
//  * a diagonal jump stops at a cell from which a cardinal jump along either
//    component finds a jump point (or the goal).
// Every path is optimal (octile distance under this rule); its waypoints are
// jump points joined by straight cardinal or diagonal segments, so
// `densify` yields a chain of legal single moves.
//
// Metrics: expanded = jump points taken from OPEN and expanded (the goal, once
// taken or settled, ends the search and is not counted); generated = pushes
// onto OPEN; checked = cells stepped onto while jumping.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <string>

#include "grid.hpp"
#include "workspace.hpp"

namespace rmb {

namespace jps_detail {

inline constexpr std::int32_t none = -1;

// Cardinal jump from (r, c), free, in direction (dr, dc) with one of them 0.
// Returns the index of the first jump point (or the goal), or `none` when the
// ray runs into an obstacle or the grid edge. The scan walks raw row memory:
// this loop is where JPS spends its time.
inline std::int32_t jump_cardinal(const Grid& grid, int r, int c, int dr, int dc, Cell goal,
                                  std::int64_t& checked) {
    if (dr == 0) {  // along row r; the sides are rows r - 1 and r + 1
        const std::uint8_t* row = grid.row_data(r);
        const std::uint8_t* above = r > 0 ? grid.row_data(r - 1) : nullptr;
        const std::uint8_t* below = r + 1 < grid.rows() ? grid.row_data(r + 1) : nullptr;
        const int end = dc > 0 ? grid.cols() : -1;
        for (int x = c + dc; x != end; x += dc) {
            ++checked;
            if (row[x]) return none;
            if (r == goal.row && x == goal.col) return grid.index(r, x);
            // Forced: a side cell is free but the one beside it behind us is blocked.
            if ((above && !above[x] && above[x - dc]) || (below && !below[x] && below[x - dc]))
                return grid.index(r, x);
        }
        return none;
    }
    // Along column c; the sides are columns c - 1 and c + 1.
    const bool has_left = c > 0, has_right = c + 1 < grid.cols();
    const std::ptrdiff_t step = dr * grid.stride();
    const int end = dr > 0 ? grid.rows() : -1;
    const std::uint8_t* previous = grid.row_data(r) + c;
    for (int y = r + dr; y != end; y += dr) {
        const std::uint8_t* cell = previous + step;
        ++checked;
        if (*cell) return none;
        if (y == goal.row && c == goal.col) return grid.index(y, c);
        if ((has_left && !cell[-1] && previous[-1]) || (has_right && !cell[1] && previous[1]))
            return grid.index(y, c);
        previous = cell;
    }
    return none;
}

// Diagonal jump from (r, c), free, in direction (dr, dc), both non-zero.
inline std::int32_t jump_diagonal(const Grid& grid, int r, int c, int dr, int dc, Cell goal,
                                  std::int64_t& checked) {
    for (;;) {
        if (!grid.free(r + dr, c) || !grid.free(r, c + dc)) return none;
        const int nr = r + dr, nc = c + dc;
        if (!grid.inside(nr, nc)) return none;
        ++checked;
        if (grid.blocked(nr, nc)) return none;
        if (nr == goal.row && nc == goal.col) return grid.index(nr, nc);
        if (jump_cardinal(grid, nr, nc, dr, 0, goal, checked) != none ||
            jump_cardinal(grid, nr, nc, 0, dc, goal, checked) != none)
            return grid.index(nr, nc);
        r = nr;
        c = nc;
    }
}

inline int sign(int v) { return (v > 0) - (v < 0); }

}  // namespace jps_detail

inline Result jps_search(const Grid& grid, Workspace& ws, Cell start, Cell goal, const Options& options) {
    using namespace jps_detail;
    if (options.diagonal != DiagonalRule::no_corner_cut)
        throw InvalidOption("jps supports diagonal='no_corner_cut' only, got diagonal='" +
                            to_string(options.diagonal) + "'");
    Result result;
    auto& state = ws.state;
    auto& open = ws.open;
    state.begin();
    open.clear();

    const Heuristic heuristic = options.heuristic;
    const std::int32_t goal_index = grid.index(goal);
    const auto h = [&](Cell q) { return heuristic_distance(heuristic, q, goal); };

    std::int32_t current = grid.index(start);
    double current_g = 0.0, current_f = 0.0;
    Cell cn = start;
    // The goal is settled once its g is no more than the f of the node being
    // expanded: that f was the least in OPEN and, the heuristic being
    // consistent, no node found later has a smaller one, so no path can be
    // shorter. The search then ends without scanning cn's other directions
    // (on a straight, open query that is most of the work).
    bool goal_settled = false;
    // Relaxes the jump point `j`, reached from `cn` by a straight segment.
    const auto relax = [&](std::int32_t j) {
        if (j == none || state.closed(j)) return;
        const Cell q = grid.cell(j);
        const int lr = std::abs(q.row - cn.row), lc = std::abs(q.col - cn.col);
        const double step = lr == 0 ? lc : (lc == 0 ? lr : sqrt2 * lr);  // lr == lc on a diagonal
        const double g = current_g + step;
        if (g < state.g(j)) {
            state.set(j, g, current);
            open.push(g + h(q), g, j);
            ++result.generated;
            if (j == goal_index && g <= current_f) goal_settled = true;
        }
    };
    // Jumps from cn in direction (dr, dc); true once the goal is settled.
    const auto jump = [&](int dr, int dc) {
        relax(dr != 0 && dc != 0 ? jump_diagonal(grid, cn.row, cn.col, dr, dc, goal, result.checked)
                                 : jump_cardinal(grid, cn.row, cn.col, dr, dc, goal, result.checked));
        return goal_settled;
    };
    // The pruned successors of cn (the start has all eight directions).
    const auto expand = [&]() {
        const std::int32_t parent = state.parent(current);
        if (parent == SearchState::no_parent) {
            for (const auto& [dr, dc] : motion_model)
                if (jump(dr, dc)) return true;
            return false;
        }
        const Cell p = grid.cell(parent);
        const int dr = sign(cn.row - p.row), dc = sign(cn.col - p.col);
        if (dr != 0 && dc != 0) return jump(dr, 0) || jump(0, dc) || jump(dr, dc);
        if (jump(dr, dc)) return true;
        const int sr = dc != 0 ? 1 : 0, sc = dr != 0 ? 1 : 0;
        for (const int side : {+1, -1}) {
            const int ar = side * sr, ac = side * sc;
            // Forced: the diagonal from the cell behind to cn + side would cut a corner.
            if (grid.free(cn.row + ar, cn.col + ac) && !grid.free(cn.row - dr + ar, cn.col - dc + ac))
                if (jump(ar, ac) || jump(dr + ar, dc + ac)) return true;
        }
        return false;
    };

    state.set(current, 0.0, SearchState::no_parent);
    open.push(h(start), 0.0, current);
    ++result.generated;

    while (!open.empty()) {
        const OpenEntry entry = open.pop();
        if (state.closed(entry.index)) continue;  // stale: the cell's current entry popped first
        if (entry.index != goal_index) {
            current = entry.index;
            current_g = state.g(entry.index);
            current_f = entry.f;
            state.close(current);
            ++result.expanded;
            cn = grid.cell(current);
            if (options.record_expanded) result.expanded_cells.push_back(cn);
            if (!expand()) continue;
        }
        result.status = Status::found;
        result.waypoints = reconstruct(grid, state, goal_index);
        return result;
    }
    result.status = Status::no_path;  // JPS is complete: OPEN ran dry, so no path exists
    return result;
}

}  // namespace rmb
