// rmb/motion_block.hpp — the successor policies of RMB A* (Kabir, Watanobe,
// Islam, Naruse, "Enhanced Robot Motion Block of A-star Algorithm for Robotic
// Path Planning", Section III) and of its special cases, conventional A*
// (n = 1, alpha = 0) and Dijkstra (h = 0), for the engine of best_first.hpp.
//
// How the paper is read (docs/design.md §3; successors = "paper"):
//  * Motion block of size n (Eq. 1): from node cn, in each of the 8 directions
//    of the motion model, sweep p_k = cn + k * dir for k = 1..n. The sweep
//    stops at the grid edge, an obstacle, or a step the diagonal rule forbids.
//    If p_k is the goal, the goal is the successor; if the sweep reaches k = n,
//    p_n is the successor. Only successors enter OPEN; swept cells are "checked".
//  * Adaptive cost (Eqs. 2-4), read additively:
//      g(q) = g(cn) + |q - cn| + alpha * |goal - q|,  f = g + weight * h(q).
//    |q - cn| already carries d = 1 / d' = sqrt(2) of Eq. 4 (search_sqrt2).
//    With cell costs, |q - cn| is the sum over the swept moves of length x
//    the cost of the cell entered.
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
//    one exists. That global fallback is counted in Result::fallbacks. Without
//    `complete`, the search answers `not_found` (or `no_path` when a flood fill
//    shows the goal is truly unreachable).
//
// The local rule beyond the paper (successors = "openings"): where the
// lattice of motion blocks cannot pass a door or turn into a corridor, the
// search continues from the doors and corridor mouths it has seen instead of
// restarting densely. An *opening cell* is a swept cell where the free space
// changes along a sweep:
//  (a) the last free cell p_(k-1) (k - 1 >= 1) of a sweep stopped before n by
//      an obstacle, the grid edge or the diagonal rule — the end of a
//      corridor, the cell in front of a wall;
//  (b) on a cardinal sweep, p_k when a side neighbour opens: p_k + s is free
//      and p_(k-1) + s is blocked, s either perpendicular unit step (the
//      forced-neighbour test of Jump Point Search, Harabor & Grastien 2011,
//      for grids without corner cutting) — the cell beside a door.
// Phase 1 is the paper's search, unchanged: where the lattice reaches the
// goal, as on open maps, the result is exactly the paper rule's. When OPEN
// runs dry, phase 2 starts: the sweeps of every node phase 1 expanded are
// walked again, in expansion order, and the opening cells they pass (with the
// g and parent of that sweep) enter OPEN as *opening nodes* where they
// improve; from then on every opening cell a sweep meets does. An opening
// node does not sweep all eight directions (that would lay a second lattice
// over the room): it sweeps on along the ray that reached it, turns into each
// side that opens beside it (those sweeps give lattice nodes again: new
// territory behind a door), and where its ray is blocked it follows the wall
// both ways (a diagonal ray: along its two cardinal components).
// What it guarantees: every successor is reached by a straight free run, so
// paths stay on the move graph and cost >= optimum. It is not complete by
// itself (a gap that no sweep ends at or opens beside, e.g. a diagonal-only
// gap crossed by no cardinal sweep, can leave OPEN dry again); the global
// fallback above stays as the last safety net, so `complete` keeps its
// promise, and Result::fallbacks counts it (bench/README.md: how rarely).
#pragma once

#include <algorithm>
#include <array>
#include <cstdlib>
#include <limits>
#include <type_traits>

#include "best_first.hpp"
#include "grid.hpp"
#include "workspace.hpp"

namespace rmb {

// g of a cell reached by a run of search cost `run` from a node of g `g`, with
// the adaptive term of Eq. 3. With alpha = 0 the term adds exactly +0.0:
// skipping it gives the same g bit for bit (and saves a square root).
inline double adaptive_g(double g, double run, double alpha, Cell q, Cell goal) {
    g += run;
    if (alpha != 0.0) g += alpha * euclidean(q, goal);
    return g;
}

// Conventional A* and Dijkstra: the 8-neighbourhood (4 with diagonal =
// never) in motion-model order. The free cells around the expanded node are
// read once into a 3 x 3 mask; each move then tests bits. Same successors,
// order and counters as the motion block with n = 1 and alpha = 0.
template <class H, class Costs>
struct NeighbourSuccessors {
    static constexpr bool keeps_closed_list = false;
    static constexpr bool holds_pushes = true;  // the goal is taken from OPEN (best_first.hpp)
    const Grid& grid;
    DiagonalRule rule;
    H heuristic;
    Costs costs;
    // RMB with n = 1 runs here too: its adaptive term (Eq. 3), 0 for A* and Dijkstra.
    Cell goal{};
    double alpha = 0.0;

    double h(Cell q) const { return heuristic(q); }

    // Bit (dr + 1) * 3 + (dc + 1) of a 3 x 3 mask.
    static constexpr unsigned bit(int dr, int dc) { return 1u << ((dr + 1) * 3 + (dc + 1)); }
    // Per direction of the motion model: the destination's bit, and the bits
    // a move needs free under no_corner_cut (the orthogonal neighbours too).
    static constexpr std::array<unsigned, 8> destination_bits() {
        std::array<unsigned, 8> bits{};
        for (int d = 0; d < 8; ++d) bits[d] = bit(motion_model[d].dr, motion_model[d].dc);
        return bits;
    }
    static constexpr std::array<unsigned, 8> no_corner_cut_bits() {
        std::array<unsigned, 8> bits{};
        for (int d = 0; d < 8; ++d) {
            const auto [dr, dc] = motion_model[d];
            bits[d] = bit(dr, dc) | (dr != 0 && dc != 0 ? bit(dr, 0) | bit(0, dc) : 0u);
        }
        return bits;
    }
    static constexpr std::array<unsigned, 8> destination = destination_bits();
    static constexpr std::array<double, 8> step_length{1.0, 1.0, 1.0, 1.0, search_sqrt2, search_sqrt2, search_sqrt2,
                                                       search_sqrt2};
    static constexpr std::array<unsigned, 8> corner_safe = no_corner_cut_bits();
    // The moves allowed from a node, one bit per direction of the motion
    // model, by the 3 x 3 mask of free cells around it (bit as `bit`), per
    // diagonal rule: a move is allowed when every cell it needs is free. A
    // free cell is inside the grid, so the destination's being free also
    // says the move stays in it. One look-up per expansion instead of a test
    // per direction.
    using MoveTable = std::array<std::uint8_t, 512>;
    static constexpr MoveTable move_table(DiagonalRule rule) {
        MoveTable table{};
        const std::array<unsigned, 8> needed = rule == DiagonalRule::no_corner_cut ? corner_safe : destination;
        const int directions = rule == DiagonalRule::never ? 4 : 8;
        for (unsigned free = 0; free < 512; ++free) {
            unsigned allowed = 0;
            for (int d = 0; d < directions; ++d) allowed |= static_cast<unsigned>((free & needed[d]) == needed[d]) << d;
            table[free] = static_cast<std::uint8_t>(allowed);
        }
        return table;
    }
    static constexpr std::array<MoveTable, 3> moves{move_table(DiagonalRule::no_corner_cut),
                                                    move_table(DiagonalRule::allow), move_table(DiagonalRule::never)};

    template <class Relax>
    bool expand(const Expansion& node, Relax& relax, Result& result) const {
        const int r = node.cell.row, c = node.cell.col;
        unsigned inside = 0, free = 0;
        // Over costmap codes the 3 x 3 bytes read for the mask are also the
        // neighbours' costs (CodeCosts): one load per cell for both.
        constexpr bool coded = std::is_same_v<Costs, CodeCosts>;
        std::array<std::uint8_t, 9> code{};
        const std::uint8_t blocked_from = grid.blocked_from();
        if (r > 0 && c > 0 && r + 1 < grid.rows() && c + 1 < grid.cols()) {
            inside = 0x1FFu;
            for (int dr = -1; dr <= 1; ++dr) {
                const std::uint8_t* row = grid.row_data(r + dr) + c;
                const std::uint8_t a = row[-1], b = row[0], e = row[1];
                if constexpr (coded) {
                    code[(dr + 1) * 3] = a;
                    code[(dr + 1) * 3 + 1] = b;
                    code[(dr + 1) * 3 + 2] = e;
                }
                free |= (a >= blocked_from ? 0u : bit(dr, -1)) | (b >= blocked_from ? 0u : bit(dr, 0)) |
                        (e >= blocked_from ? 0u : bit(dr, 1));
            }
        } else {
            for (int dr = -1; dr <= 1; ++dr) {
                if (static_cast<unsigned>(r + dr) >= static_cast<unsigned>(grid.rows())) continue;
                const std::uint8_t* row = grid.row_data(r + dr);
                for (int dc = -1; dc <= 1; ++dc) {
                    if (static_cast<unsigned>(c + dc) >= static_cast<unsigned>(grid.cols())) continue;
                    inside |= bit(dr, dc);
                    if (row[c + dc] < blocked_from) free |= bit(dr, dc);
                    if constexpr (coded) code[(dr + 1) * 3 + (dc + 1)] = row[c + dc];
                }
            }
        }
        const int directions = direction_count(rule);
        // The moves allowed here, one bit per direction; then visited in
        // motion-model order.
        unsigned allowed = moves[static_cast<std::size_t>(rule)][free];
        if (inside == 0x1FFu) {
            result.checked += directions;  // in the interior every direction is in the grid
        } else {
            unsigned in_grid = 0;
            for (int d = 0; d < directions; ++d) in_grid |= static_cast<unsigned>((inside & destination[d]) != 0) << d;
            result.checked += popcount(in_grid);
        }
        // The adaptive term (RMB with n = 1) decided once per expansion, not per move.
        if (alpha != 0.0) {
            relax_moves<true>(node, allowed, code, relax);
        } else {
            relax_moves<false>(node, allowed, code, relax);
        }
        return false;
    }

    template <bool Adaptive, class Relax>
    void relax_moves(const Expansion& node, unsigned allowed, const std::array<std::uint8_t, 9>& code,
                     Relax& relax) const {
        constexpr bool coded = std::is_same_v<Costs, CodeCosts>;
        const int r = node.cell.row, c = node.cell.col;
        const int cols = grid.cols();
        while (allowed) {
            const int d = lowest_bit(allowed);
            allowed &= allowed - 1;
            const auto [dr, dc] = motion_model[d];
            const Cell q{r + dr, c + dc};
            double step = step_length[d];
            if constexpr (coded) {
                // The same double as step_length[d] * table[code] (the table holds both products).
                const std::uint8_t k = code[(dr + 1) * 3 + (dc + 1)];
                step = d < 4 ? costs.table[k] : costs.diagonal[k];
            } else if constexpr (!Costs::uniform) {
                step *= costs.at(q.row, q.col);
            }
            double g = node.g + step;
            if constexpr (Adaptive) g += alpha * euclidean(q, goal);  // adaptive_g's term
            relax(node.index + dr * cols + dc, q, g);
        }
    }

    template <class Refill>
    bool exhausted(Refill&, Result&) const { return false; }
    void finish(std::vector<Cell>&) const {}
    Status unreached(Workspace&) const { return Status::no_path; }  // every move was tried
};

// RMB A*: the motion block of size n, the paper's rule or the openings rule,
// goal capture and the completeness fallback (see the top of this file).
template <class H, class Costs>
struct MotionBlockSuccessors {
    static constexpr bool keeps_closed_list = true;
    // Node tags: a lattice node sweeps in all directions; an opening node
    // (made by the openings rule) sweeps on from where it was reached.
    static constexpr unsigned lattice = 0, opening = 1;

    const Grid& grid;
    DiagonalRule rule;
    H heuristic;
    Costs costs;
    Cell start;
    Cell goal;
    int n;
    double alpha;
    bool complete;
    bool openings;                            // the openings rule is asked for
    bool openings_on = false;                 // phase 2: openings enter OPEN as they are met
    bool gathering = false;                   // walking phase 1's sweeps again for their openings
    bool dense = false;                       // the completeness fallback is on
    // The elbow cell of the goal's current parent link, when it came by goal capture.
    std::int32_t goal_elbow = SearchState::no_parent;

    double h(Cell q) const { return heuristic(q); }

    // g of q reached from the expanded node by a run of search cost `run`.
    double g_of(const Expansion& node, Cell q, double run) const { return adaptive_g(node.g, run, alpha, q, goal); }

    // Is the straight run from `from` by k steps of (dr, dc) free? Adds the
    // run's search cost to `run`.
    bool run_free(Cell from, int dr, int dc, int k, double& run, Result& result) const {
        for (int i = 0; i < k; ++i, from.row += dr, from.col += dc) {
            ++result.checked;
            if (!grid.step_allowed(from.row, from.col, dr, dc, rule)) return false;
            run += move_cost(costs, from.row + dr, from.col + dc, dr, dc);
        }
        return true;
    }

    // The grid's cell test, for side_opens (grid.hpp).
    auto grid_free() const {
        return [this](int r, int c) { return grid.free(r, c); };
    }

    template <class Relax>
    bool expand(const Expansion& node, Relax& relax, Result& result) {
        const Cell x = node.cell;
        if (node.tag == lattice || dense) {
            sweep_all(node, relax, result);
        } else {
            // An opening node sweeps on from where it was reached, not in all
            // eight directions, so it spawns no second lattice over the same room.
            const Cell p = grid.cell(node.parent);
            const int dr = sign(x.row - p.row), dc = sign(x.col - p.col);
            const bool cardinal = dr == 0 || dc == 0;
            if (grid.step_allowed(x.row, x.col, dr, dc, rule)) {
                // Moving on: along its ray (still an opening node), and into
                // every side that opens here, as a lattice node's sweep.
                sweep(node, dr, dc, opening, relax, result);
                if (cardinal)
                    for (const int side : {+1, -1}) {
                        const int sr = side * (dc != 0), sc = side * (dr != 0);
                        if (side_opens(grid_free(), x.row, x.col, dr, dc, sr, sc))
                            sweep(node, sr, sc, lattice, relax, result);
                    }
            } else if (cardinal) {  // stopped by a wall across the ray: follow it both ways
                sweep(node, dc != 0, dr != 0, opening, relax, result);
                sweep(node, -(dc != 0), -(dr != 0), opening, relax, result);
            } else {  // stopped on a diagonal: along its two cardinal components
                sweep(node, dr, 0, opening, relax, result);
                sweep(node, 0, dc, opening, relax, result);
            }
        }
        if (n > 1 && rule != DiagonalRule::never) capture_goal(node, relax, result);
        return false;
    }

    // A lattice node's sweeps: every direction of the motion model, in order.
    template <class Relax>
    void sweep_all(const Expansion& node, Relax& relax, Result& result) {
        const int directions = direction_count(rule);
        for (int d = 0; d < directions; ++d) sweep(node, motion_model[d].dr, motion_model[d].dc, lattice, relax, result);
    }

    // An opening cell enters OPEN as an opening node (where it improves).
    template <class Relax>
    void open_at(const Expansion& node, int r, int c, double run, Relax& relax) {
        relax(grid.index(r, c), Cell{r, c}, g_of(node, {r, c}, run), opening);
    }

    // The sweep of Eq. 1 from `node` in direction (dr, dc), k = 1..n. Its n-th
    // cell (or the goal) is a successor with tag `tag`; under the openings
    // rule, the cells where a side opens and the last free cell of a sweep
    // stopped early are opening cells.
    template <class Relax>
    void sweep(const Expansion& node, int dr, int dc, unsigned tag, Relax& relax, Result& result) {
        const bool cardinal = dr == 0 || dc == 0;
        const bool local = openings_on && !dense;
        int r = node.cell.row, c = node.cell.col, k = 1;
        double run = 0.0;
        bool last_taken = false;  // was the last free cell a successor or an opening?
        for (; k <= n; ++k) {
            if (!grid.inside(r + dr, c + dc)) break;
            ++result.checked;
            if (!grid.step_allowed(r, c, dr, dc, rule)) break;
            r += dr;
            c += dc;
            run += move_cost(costs, r, c, dr, dc);
            const bool is_goal = r == goal.row && c == goal.col;
            last_taken = true;
            if (is_goal || k == n || dense) {
                // A goal reached along a ray has no elbow, whatever came before.
                // (Gathering, the successors were relaxed when the node was expanded.)
                if (!gathering &&
                    relax(grid.index(r, c), Cell{r, c}, g_of(node, {r, c}, run), is_goal ? lattice : tag) && is_goal)
                    goal_elbow = SearchState::no_parent;
                if (is_goal) return;
            } else if (local && cardinal && a_side_opens(grid_free(), r, c, dr, dc)) {
                open_at(node, r, c, run, relax);
            } else {
                last_taken = false;
            }
        }
        if (local && k <= n && k > 1 && !last_taken) open_at(node, r, c, run, relax);  // stopped early
    }

    template <class Relax>
    void capture_goal(const Expansion& node, Relax& relax, Result& result) {
        const Cell cn = node.cell;
        const int gr = goal.row - cn.row, gc = goal.col - cn.col;
        const int ar = std::abs(gr), ac = std::abs(gc);
        const bool on_ray = ar == 0 || ac == 0 || ar == ac;
        if (on_ray || std::max(ar, ac) > n) return;
        const int sr = gr > 0 ? 1 : -1, sc = gc > 0 ? 1 : -1;
        const int diagonal_steps = std::min(ar, ac), straight_steps = std::max(ar, ac) - diagonal_steps;
        const int cr = ar > ac ? sr : 0, cc = ar > ac ? 0 : sc;  // the cardinal direction
        // Diagonal run first, then the cardinal run; else the other way round.
        const Cell diagonal_first{cn.row + sr * diagonal_steps, cn.col + sc * diagonal_steps};
        const Cell straight_first{cn.row + cr * straight_steps, cn.col + cc * straight_steps};
        const std::int32_t goal_index = grid.index(goal);
        double run = 0.0;
        if (run_free(cn, sr, sc, diagonal_steps, run, result) &&
            run_free(diagonal_first, cr, cc, straight_steps, run, result)) {
            if (relax(goal_index, goal, g_of(node, goal, run))) goal_elbow = grid.index(diagonal_first);
            return;
        }
        run = 0.0;
        if (run_free(cn, cr, cc, straight_steps, run, result) &&
            run_free(straight_first, sr, sc, diagonal_steps, run, result))
            if (relax(goal_index, goal, g_of(node, goal, run))) goal_elbow = grid.index(straight_first);
    }

    template <class Refill>
    bool exhausted(Refill& refill, Result& result) {
        if (openings && n > 1 && !openings_on && !dense) {  // n = 1 has no openings
            // Phase 2 of the openings rule: the lattice alone ran dry. The
            // sweeps of every node it expanded are walked again (in expansion
            // order, counted as checked); the openings they pass enter OPEN
            // where they improve, with that node as parent, and from now on
            // openings enter as they are met. Phase 1 so pays nothing for the rule.
            openings_on = true;
            gathering = true;
            bool refilled = false;
            std::int32_t parent = SearchState::no_parent;
            const auto gather = [&](std::int32_t qi, Cell q, double g, unsigned tag = lattice) {
                if (!refill.push(qi, q, g, parent, tag)) return false;
                refilled = true;
                return true;
            };
            for (const std::int32_t i : refill.expanded_nodes()) {
                parent = i;
                sweep_all(Expansion{i, grid.cell(i), refill.g(i), 0.0, lattice, refill.parent(i)}, gather, result);
            }
            gathering = false;
            if (refilled) return true;
        }
        // With n = 1 every swept cell is already a successor: nothing to fall back to.
        if (!complete || n == 1 || dense || refill.expanded_nodes().empty()) return false;
        // The completeness fallback: every expanded node is reopened and, from
        // now on, every swept cell is a successor.
        dense = true;
        ++result.fallbacks;
        for (const std::int32_t i : refill.expanded_nodes()) refill.reopen(i, grid.cell(i));
        return true;
    }

    void finish(std::vector<Cell>& waypoints) const {
        if (goal_elbow != SearchState::no_parent) waypoints.insert(waypoints.end() - 1, grid.cell(goal_elbow));
    }

    Status unreached(Workspace& ws) const {
        // Only a strict search on a lattice (n > 1) can miss a goal that is
        // reachable; a flood fill tells the two cases apart.
        if (complete || n == 1) return Status::no_path;
        return reachable(grid, ws, start, goal, rule) ? Status::not_found : Status::no_path;
    }
};

// Runs `search(costs)` with the cost functor of the planner's costs.
template <class Search>
RMB_INLINE Result with_costs(const CellCosts& costs, Search&& search) {
    if (costs.codes.data != nullptr) return search(costs.codes);
    if (costs.floats.data != nullptr) return search(costs.floats);
    return search(UniformCosts{});
}

// The engine with the OPEN list `open` (astar and dijkstra: the options' open_list,
// or what open_list = auto chose, planner.hpp); indexed runs on grids of up
// to `indexed_max_cells` cells, the heap beyond (types.hpp).
template <class Successors>
RMB_INLINE Result search_with_open_list(const Grid& grid, Workspace& ws, Cell start, Cell goal, const Options& options,
                             Successors& successors, OpenListKind open, std::size_t indexed_max_cells) {
    if (open == OpenListKind::radix)
        return best_first_search<Successors, RadixOpenList>(grid, ws, start, goal, options, successors);
    if (open == OpenListKind::indexed && grid.size() <= indexed_max_cells)
        return best_first_search<Successors, IndexedOpenList>(grid, ws, start, goal, options, successors);
    return best_first_search(grid, ws, start, goal, options, successors);
}

// `open`: the OPEN list to run, when not the options' own (open_list = auto).
RMB_INLINE Result astar_search(const Grid& grid, Workspace& ws, Cell start, Cell goal, const Options& options,
                               const CellCosts& cell_costs, OpenListKind open) {
    return with_heuristic(options, goal, options.weight, [&](auto heuristic) RMB_LAMBDA_INLINE {
        return with_costs(cell_costs, [&](auto costs) RMB_LAMBDA_INLINE {
            NeighbourSuccessors<decltype(heuristic), decltype(costs)> successors{grid, options.diagonal, heuristic,
                                                                                costs};
            return search_with_open_list(grid, ws, start, goal, options, successors, open,
                                         std::numeric_limits<std::size_t>::max());
        });
    });
}
inline Result astar_search(const Grid& grid, Workspace& ws, Cell start, Cell goal, const Options& options,
                           const CellCosts& cell_costs = {}) {
    return astar_search(grid, ws, start, goal, options, cell_costs, options.open_list);
}

inline Result dijkstra_search(const Grid& grid, Workspace& ws, Cell start, Cell goal, const Options& options,
                              const CellCosts& cell_costs, OpenListKind open) {
    return with_costs(cell_costs, [&](auto costs) RMB_LAMBDA_INLINE {
        NeighbourSuccessors<ZeroHeuristic, decltype(costs)> successors{grid, options.diagonal, ZeroHeuristic{}, costs};
        return search_with_open_list(grid, ws, start, goal, options, successors, open, indexed_dijkstra_max_cells);
    });
}
inline Result dijkstra_search(const Grid& grid, Workspace& ws, Cell start, Cell goal, const Options& options,
                              const CellCosts& cell_costs = {}) {
    return dijkstra_search(grid, ws, start, goal, options, cell_costs, options.open_list);
}

// `radix`: OPEN is the radix heap instead of the binary heap (f is monotone
// with weight 1: every run costs at least its length and alpha adds a
// non-negative term; the order among equal f differs). The paper's search,
// what `reproduce` runs, uses the binary heap; RMB's first search with a
// corridor (corridor.hpp) the radix heap.
inline Result rmb_search(const Grid& grid, Workspace& ws, Cell start, Cell goal, const Options& options,
                         const CellCosts& cell_costs = {}, bool radix = false) {
    return with_heuristic(options, goal, options.weight, [&](auto heuristic) {
        return with_costs(cell_costs, [&](auto costs) {
            const auto run = [&](auto& successors) {
                if (radix)
                    return best_first_search<std::decay_t<decltype(successors)>, RadixOpenList>(grid, ws, start, goal,
                                                                                              options, successors);
                return best_first_search(grid, ws, start, goal, options, successors);
            };
            if (options.motion_block_size == 1) {
                // n = 1 sweeps one cell per direction: the neighbour policy, with
                // the same successors, order and counters, and no sweep machinery.
                NeighbourSuccessors<decltype(heuristic), decltype(costs)> neighbours{
                    grid, options.diagonal, heuristic, costs, goal, options.alpha};
                return run(neighbours);
            }
            MotionBlockSuccessors<decltype(heuristic), decltype(costs)> successors{
                grid,  options.diagonal,          heuristic,        costs,
                start, goal,                      options.motion_block_size,
                options.alpha, options.complete, options.successors == SuccessorRule::openings};
            return run(successors);
        });
    });
}

}  // namespace rmb
