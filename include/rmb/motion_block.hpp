// rmb/motion_block.hpp — best-first search over a robot motion block: RMB A*
// (Kabir, Watanobe, Islam, Naruse, "Enhanced Robot Motion Block of A-star
// Algorithm for Robotic Path Planning", Section III), with conventional A*
// (n = 1, alpha = 0) and Dijkstra (n = 1, alpha = 0, h = 0) as special cases.
//
// How the paper is read (SPEC section 3):
//  * Motion block of size n (Eq. 1): from node cn, in each of the 8 directions
//    of the motion model, sweep p_k = cn + k * dir for k = 1..n. The sweep
//    stops at the grid edge, an obstacle, or a step the diagonal rule forbids.
//    If p_k is the goal, the goal is the successor; if the sweep reaches k = n,
//    p_n is the successor. Only successors enter OPEN; swept cells are "checked".
//  * Adaptive cost (Eqs. 2-4), read additively:
//      g(q) = g(cn) + |q - cn| + alpha * |goal - q|,  f = g + weight * h(q).
//    |q - cn| already carries d = 1 / d' = sqrt(2) of Eq. 4.
//  * Goal capture (beyond the paper): for n >= 4 the goal can lie on no ray of
//    any reachable node. When the goal is within the motion block's square
//    (Chebyshev distance <= n) of cn but off every ray, it is a successor if
//    the octile elbow to it — a diagonal run, then a cardinal run (or the
//    cardinal run first) — is free under the diagonal rule. The path then
//    stays on the 8-connected move graph, so RMB's cost is never below the
//    grid optimum. Not used with diagonal = never (no diagonal runs).
//  * Completeness (beyond the paper): strict semantics can exhaust OPEN while a
//    path exists (a gap narrower than the lattice). With `complete`, the search
//    then reopens every node it expanded and continues with every swept cell as
//    a successor (the 8-neighbourhood included), so it finds a path whenever
//    one exists. Without it, the search answers `not_found` (or `no_path` when
//    a flood fill shows the goal is truly unreachable).
#pragma once

#include <algorithm>
#include <cstdlib>

#include "grid.hpp"
#include "workspace.hpp"

namespace rmb {

struct MotionBlockParams {
    int motion_block_size = 1;
    double alpha = 0.0;
    double heuristic_weight = 1.0;  // 0 gives Dijkstra
    bool complete = false;
};

inline Result motion_block_search(const Grid& grid, Workspace& ws, Cell start, Cell goal, const Options& options,
                                  const MotionBlockParams& params) {
    Result result;
    auto& state = ws.state;
    auto& open = ws.open;
    auto& expanded_nodes = ws.expanded_nodes;
    state.begin();
    open.clear();
    expanded_nodes.clear();

    const int n = params.motion_block_size;
    const double alpha = params.alpha;
    const double weight = params.heuristic_weight;
    const DiagonalRule rule = options.diagonal;
    const Heuristic heuristic = options.heuristic;
    const int directions = direction_count(rule);
    const std::int32_t goal_index = grid.index(goal);
    const auto h = [&](Cell q) { return weight == 0.0 ? 0.0 : weight * heuristic_distance(heuristic, q, goal); };

    std::int32_t current = grid.index(start);
    double current_g = 0.0;
    // The elbow cell of the goal's current parent link, when it came by goal capture.
    std::int32_t goal_elbow = SearchState::no_parent;
    // With alpha = 0 the adaptive term adds exactly +0.0, so skipping it gives
    // the same g bit for bit (and saves a square root per relaxation).
    const auto relax = [&](Cell q, double step, std::int32_t elbow) {
        const std::int32_t qi = grid.index(q);
        if (state.closed(qi)) return;
        double g = current_g + step;
        if (alpha != 0.0) g += alpha * euclidean(q, goal);
        if (g < state.g(qi)) {
            state.set(qi, g, current);
            open.push(g + h(q), g, qi);
            ++result.generated;
            if (qi == goal_index) goal_elbow = elbow;
        }
    };
    // Is the straight run from `from` by k steps of (dr, dc) free?
    const auto run_free = [&](Cell from, int dr, int dc, int k) {
        for (int i = 0; i < k; ++i, from.row += dr, from.col += dc) {
            ++result.checked;
            if (!grid.step_allowed(from.row, from.col, dr, dc, rule)) return false;
        }
        return true;
    };

    state.set(current, 0.0, SearchState::no_parent);
    open.push(h(start), 0.0, current);
    ++result.generated;
    bool dense = false;  // the completeness fallback is on

    for (;;) {
        if (open.empty()) {
            // With n = 1 every swept cell is already a successor: nothing to fall back to.
            if (!params.complete || n == 1 || dense || expanded_nodes.empty()) break;
            dense = true;
            for (const std::int32_t i : expanded_nodes) {
                state.reopen(i);
                const double g = state.g(i);
                open.push(g + h(grid.cell(i)), g, i);
                ++result.generated;
            }
            continue;
        }
        const OpenEntry entry = open.pop();
        if (state.closed(entry.index) || entry.g != state.g(entry.index)) continue;  // stale
        if (entry.index == goal_index) {
            result.status = Status::found;
            result.waypoints = reconstruct(grid, state, goal_index);
            if (goal_elbow != SearchState::no_parent)
                result.waypoints.insert(result.waypoints.end() - 1, grid.cell(goal_elbow));
            return result;
        }
        current = entry.index;
        current_g = entry.g;
        state.close(current);
        expanded_nodes.push_back(current);
        ++result.expanded;

        const Cell cn = grid.cell(current);
        if (options.record_expanded) result.expanded_cells.push_back(cn);
        for (int d = 0; d < directions; ++d) {
            const auto [dr, dc] = motion_model[d];
            int r = cn.row, c = cn.col;
            for (int k = 1; k <= n; ++k) {
                if (!grid.inside(r + dr, c + dc)) break;
                ++result.checked;
                if (!grid.step_allowed(r, c, dr, dc, rule)) break;
                r += dr;
                c += dc;
                const bool is_goal = r == goal.row && c == goal.col;
                // A unit move's length is 1 or sqrt 2, exactly what euclidean() returns for it.
                if (is_goal || k == n || dense)
                    relax({r, c}, k > 1 ? euclidean(cn, {r, c}) : (dr != 0 && dc != 0 ? sqrt2 : 1.0),
                          SearchState::no_parent);
                if (is_goal) break;
            }
        }
        if (n > 1 && rule != DiagonalRule::never) {
            const int gr = goal.row - cn.row, gc = goal.col - cn.col;
            const int ar = std::abs(gr), ac = std::abs(gc);
            const bool on_ray = ar == 0 || ac == 0 || ar == ac;
            if (!on_ray && std::max(ar, ac) <= n) {
                const int sr = gr > 0 ? 1 : -1, sc = gc > 0 ? 1 : -1;
                const int diagonal_steps = std::min(ar, ac), straight_steps = std::max(ar, ac) - diagonal_steps;
                const int cr = ar > ac ? sr : 0, cc = ar > ac ? 0 : sc;  // the cardinal direction
                const double step = sqrt2 * diagonal_steps + straight_steps;
                // Diagonal run first, then the cardinal run; else the other way round.
                const Cell diagonal_first{cn.row + sr * diagonal_steps, cn.col + sc * diagonal_steps};
                const Cell straight_first{cn.row + cr * straight_steps, cn.col + cc * straight_steps};
                if (run_free(cn, sr, sc, diagonal_steps) && run_free(diagonal_first, cr, cc, straight_steps))
                    relax(goal, step, grid.index(diagonal_first));
                else if (run_free(cn, cr, cc, straight_steps) && run_free(straight_first, sr, sc, diagonal_steps))
                    relax(goal, step, grid.index(straight_first));
            }
        }
    }

    // OPEN ran dry. Only a strict search on a lattice (n > 1) can miss a goal
    // that is reachable; a flood fill tells the two cases apart.
    const bool exhaustive = params.complete || n == 1;
    result.status = exhaustive || !reachable(grid, ws, start, goal, rule) ? Status::no_path : Status::not_found;
    return result;
}

inline Result astar_search(const Grid& grid, Workspace& ws, Cell start, Cell goal, const Options& options) {
    return motion_block_search(grid, ws, start, goal, options, {1, 0.0, options.weight, false});
}

inline Result dijkstra_search(const Grid& grid, Workspace& ws, Cell start, Cell goal, const Options& options) {
    return motion_block_search(grid, ws, start, goal, options, {1, 0.0, 0.0, false});
}

inline Result rmb_search(const Grid& grid, Workspace& ws, Cell start, Cell goal, const Options& options) {
    return motion_block_search(grid, ws, start, goal, options,
                               {options.motion_block_size, options.alpha, options.weight, options.complete});
}

}  // namespace rmb
