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
// Jumps are bit-parallel (Harabor & Grastien, "Improving Jump Point Search",
// ICAPS 2014): the grid is packed one bit per cell, with a transposed copy for
// vertical jumps (bitgrid.hpp, built once per grid by the Planner), and a
// cardinal jump looks at a machine word of cells at a time. The search is the
// engine of best_first.hpp with `JumpPointSuccessors` as its successor
// policy, shared with JPS+ (jps_plus.hpp), which answers the same jumps from
// a precomputed table.
//
// Search costs: a diagonal step costs `search_sqrt2` (sqrt 2 rounded to float
// precision), so sums of moves and the octile heuristic are exact in double
// and nodes of equal f compare equal; the larger-g tie-break then decides
// them, not rounding noise. The path's reported cost is still its exact
// Euclidean length. With the Euclidean heuristic (exact sqrt) h may exceed the
// search distance by at most 1.7e-8 of it; a path found is then within that
// much of the search optimum, far below the gap between two paths of different
// length on any grid of fewer than about 2,500 moves per path.
//
// Metrics: expanded = jump points taken from OPEN and expanded (the goal, once
// taken or settled, ends the search and is not counted); generated = pushes
// onto OPEN; checked = cells stepped onto while jumping.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "best_first.hpp"
#include "bitgrid.hpp"
#include "grid.hpp"
#include "workspace.hpp"

namespace rmb {

namespace jps_detail {

// "No jump point": a row no cell has.
inline constexpr Cell no_cell{-1, -1};

}  // namespace jps_detail

// The jumps of online JPS on a bit-packed grid. A jump from a free cell
// returns the first jump point in its direction, or jps_detail::no_cell when
// the ray runs into an obstacle or the grid edge. The directions are template
// arguments, so each of the eight loops is compiled on its own with its steps
// and scan directions fixed.
//
// The goal is no stop of these jumps: JumpPointSuccessors asks goal_in_view
// first, in any expansion where the goal lies in one of its directions, and
// ends the expansion there when the goal is in view. When it is not, no jump
// of that expansion can reach the goal before a jump point or an obstacle:
// a cardinal jump that would is the cardinal path goal_in_view found blocked,
// and a diagonal jump that would (on its ray, or by one of its cardinal scans,
// with no jump point before) is the octile path, diagonal run first, that
// goal_in_view found blocked. So the scans test no target (warthog's jumps
// do the same), and the successors, the paths and the cells checked are
// those of jumps that stop at the goal.
class OnlineJumps {
  public:
    OnlineJumps(const Grid& grid, const BitGrids& bits, Cell goal) : grid_(grid), bits_(bits), goal_(goal) {}

    bool free(int r, int c) const { return bits_.cells.free(r, c); }

    // A jump point found (the bit grid needs no hint).
    void prefetch(std::int32_t) const {}

    // side_opens (grid.hpp) at (r, c), reached by the cardinal step (dr, dc).
    template <int dr, int dc, int sr, int sc>
    bool side_opens(int r, int c) const {
        return free(r + sr, c + sc) && !free(r - dr + sr, c - dc + sc);
    }

    // (dr, dc) cardinal: one of them is 0.
    template <int dr, int dc>
    Cell cardinal(int r, int c, std::int64_t& checked) const {
        static_assert((dr == 0) != (dc == 0), "a cardinal direction");
        Cell found = jps_detail::no_cell;
        if constexpr (dr == 0)
            checked += along_row<dc>(r, c, found);
        else
            checked += along_column<dr>(r, c, found);
        return found;
    }

    // (dr, dc) diagonal: both non-zero. Stops at a cell from which a cardinal
    // jump along either component finds a jump point.
    template <int dr, int dc>
    Cell diagonal(int r, int c, std::int64_t& checked) const {
        static_assert(dr != 0 && dc != 0, "a diagonal direction");
        return walk_diagonal<dr, dc>(r, c, checked);
    }

    // The diagonal of JPS with intermediate pruning (jps2): walks the whole
    // ray and calls visit(hit, elbow) for every jump point that a cardinal
    // jump from one of its cells (the elbow) finds, instead of stopping at the
    // first such cell. Stops early when visit returns true.
    template <int dr, int dc, class Visit>
    void diagonal_pruned(int r, int c, std::int64_t& checked, Visit&& visit) const {
        static_assert(dr != 0 && dc != 0, "a diagonal direction");
        walk_diagonal_pruned<dr, dc>(r, c, checked, visit);
    }

    // Is the octile path from (r, c) to the goal, its diagonal run first,
    // free? Sets `elbow` to the cell where it turns.
    bool goal_in_view(int r, int c, Cell& elbow, std::int64_t& checked) const {
        const int sr = sign(goal_.row - r), sc = sign(goal_.col - c);
        for (int k = std::min(std::abs(goal_.row - r), std::abs(goal_.col - c)); k > 0; --k) {
            if (!free(r + sr, c) || !free(r, c + sc) || !free(r + sr, c + sc)) return false;
            r += sr;
            c += sc;
            ++checked;
        }
        elbow = {r, c};
        if (r == goal_.row && c == goal_.col) return true;
        // A scan whose side rows are the line itself stops at obstacles and the goal only.
        bool reached = false;
        if (r == goal_.row) {
            const std::uint64_t* line = bits_.cells.row(r);
            checked += sc > 0 ? scan_line<true>(line, line, line, c, goal_.col, &reached)
                              : scan_line<false>(line, line, line, c, goal_.col, &reached);
        } else {
            const std::uint64_t* line = bits_.transposed.row(c);
            checked += sr > 0 ? scan_line<true>(line, line, line, r, goal_.row, &reached)
                              : scan_line<false>(line, line, line, r, goal_.row, &reached);
        }
        return reached;
    }

  private:
    // Cardinal scans from (r, c): the cells stepped onto (the grid edge is
    // not a cell); `found` is set to the jump point, if any.
    template <int dc>
    int along_row(int r, int c, Cell& found) const {
        const BitGrid& b = bits_.cells;
        const std::size_t words = b.words_per_row();
        const std::uint64_t* line = b.row(r);
        bool free_cell = false;
        const int i = scan_line<(dc > 0), false>(line, line - words, line + words, c, no_target, &free_cell);
        const int x = c + dc * i;
        if (free_cell) found = {r, x};
        return i - (dc > 0 ? x >= grid_.cols() : x < 0);
    }
    template <int dr>
    int along_column(int r, int c, Cell& found) const {
        const BitGrid& t = bits_.transposed;
        const std::size_t words = t.words_per_row();
        const std::uint64_t* line = t.row(c);
        bool free_cell = false;
        const int i = scan_line<(dr > 0), false>(line, line - words, line + words, r, no_target, &free_cell);
        const int y = r + dr * i;
        if (free_cell) found = {y, c};
        return i - (dr > 0 ? y >= grid_.rows() : y < 0);
    }

    // One diagonal step's cells, read from the grid's rows: `next` is the
    // three cells (r + dr, c), (r + dr, c + dc), (r + dr, c + 2 dc) of the
    // row the step enters (bits first, second, third), loaded as one window;
    // `here`, the window the last step read (or the start's), has
    // (r, c + dc) at bit `third`. The step may be taken when (r + dr, c) and
    // (r, c + dc) are free (no corner cut); it lands on a free cell when
    // (r + dr, c + dc) is too. A step taken counts as checked even when its
    // cell is blocked.
    template <int dc>
    struct DiagonalStep {
        static constexpr std::uint64_t first = dc > 0 ? 1u : std::uint64_t{1} << 63;
        static constexpr std::uint64_t second = dc > 0 ? first << 1 : first >> 1;
        static constexpr std::uint64_t third = dc > 0 ? first << 2 : first >> 2;
        static std::uint64_t window(const std::uint64_t* line, int c) {
            return dc > 0 ? BitGrid::ahead(line, c) : BitGrid::behind(line, c);
        }
        // The window `here` of the start (r, c): (r, c + dc) at bit `third`.
        static std::uint64_t start(const std::uint64_t* row, int c) {
            const unsigned at = static_cast<unsigned>(c + dc + 64);
            return (row[at / 64] >> (at % 64)) & 1u ? third : 0u;
        }
    };

    template <int dr, int dc>
    Cell walk_diagonal(int r, int c, std::int64_t& checked) const {
        using Step = DiagonalStep<dc>;
        const BitGrid& b = bits_.cells;
        const BitGrid& t = bits_.transposed;
        const auto row_step = static_cast<std::ptrdiff_t>(b.words_per_row());
        const auto column_step = static_cast<std::ptrdiff_t>(t.words_per_row());
        const std::uint64_t* row = b.row(r);     // row r of the grid, moved along with r
        const std::uint64_t* column = t.row(c);  // column c, moved along with c
        std::int64_t steps = 0;  // counted here, not through the reference, so it stays in a register
        Cell found = jps_detail::no_cell;
        std::uint64_t here = Step::start(row, c);
        for (;;) {
            const std::uint64_t next = Step::window(row + dr * row_step, c);
            const bool corners = (next & Step::first) && (here & Step::third);
            steps += corners;
            if (!(corners && (next & Step::second))) break;
            here = next;
            r += dr;
            c += dc;
            row += dr * row_step;
            column += dc * column_step;
            bool stop = false;
            // Along the column (dr), then along the row (dc); either finding a
            // jump point makes (r, c) a jump point.
            int i = scan_line<(dr > 0), false>(column, column - column_step, column + column_step, r, no_target,
                                               &stop);
            steps += i - (dr > 0 ? r + i >= grid_.rows() : r - i < 0);
            if (!stop) {
                i = scan_line<(dc > 0), false>(row, row - row_step, row + row_step, c, no_target, &stop);
                steps += i - (dc > 0 ? c + i >= grid_.cols() : c - i < 0);
            }
            if (stop) {
                found = {r, c};
                break;
            }
        }
        checked += steps;
        return found;
    }

    // walk_diagonal without stopping: both cardinal scans at every cell.
    template <int dr, int dc, class Visit>
    void walk_diagonal_pruned(int r, int c, std::int64_t& checked, Visit& visit) const {
        using Step = DiagonalStep<dc>;
        const BitGrid& b = bits_.cells;
        const BitGrid& t = bits_.transposed;
        const auto row_step = static_cast<std::ptrdiff_t>(b.words_per_row());
        const auto column_step = static_cast<std::ptrdiff_t>(t.words_per_row());
        const std::uint64_t* row = b.row(r);
        const std::uint64_t* column = t.row(c);
        std::int64_t steps = 0;
        std::uint64_t here = Step::start(row, c);
        for (;;) {
            const std::uint64_t next = Step::window(row + dr * row_step, c);
            const bool corners = (next & Step::first) && (here & Step::third);
            steps += corners;
            if (!(corners && (next & Step::second))) break;
            here = next;
            r += dr;
            c += dc;
            row += dr * row_step;
            column += dc * column_step;
            bool hit = false;
            int i = scan_line<(dr > 0), false>(column, column - column_step, column + column_step, r, no_target,
                                               &hit);
            steps += i - (dr > 0 ? r + i >= grid_.rows() : r - i < 0);
            if (hit && visit(Cell{r + dr * i, c}, Cell{r, c})) break;
            hit = false;
            i = scan_line<(dc > 0), false>(row, row - row_step, row + row_step, c, no_target, &hit);
            steps += i - (dc > 0 ? c + i >= grid_.cols() : c - i < 0);
            if (hit && visit(Cell{r, c + dc * i}, Cell{r, c})) break;
        }
        checked += steps;
    }

    const Grid& grid_;
    const BitGrids& bits_;
    Cell goal_;
};

// The successor policy of JPS and JPS+ for best_first_search (best_first.hpp),
// generic over the jumps (OnlineJumps, or JPS+'s TableJumps):
// `jumps.side_opens<dr, dc, sr, sc>(r, c)`, `jumps.cardinal<dr, dc>(...)`,
// `jumps.diagonal<dr, dc>(...)`, `jumps.diagonal_pruned<dr, dc>(...)` and
// `jumps.goal_in_view(...)` as in OnlineJumps.
//
// Goal in view (as warthog's JPS does): when the goal lies in one of the
// pruned successor directions of the node expanded and the octile path to it
// (diagonal run first, then a cardinal run) is free, the goal is its only
// successor: no path through the node can be shorter than that octile
// distance. The turn of that path is inserted as a waypoint (`finish`).
//
// The goal is settled once its g is no more than the f of the node being
// expanded: that f was the least in OPEN and, the heuristic being consistent,
// no node found later has a smaller one, so no path can be shorter. The search
// then ends without scanning that node's other directions (on a straight,
// open query that is most of the work).
//
// With `Pruned` (jps2: intermediate pruning, Harabor & Grastien, "Improving
// Jump Point Search", ICAPS 2014), the intermediate jump points of a diagonal
// jump -- cells whose only reason to be a jump point is that a cardinal jump
// from them finds one -- are not generated: the diagonal runs on, and the
// jump points its cardinal scans find become successors of the node expanded
// directly, reached by a diagonal run then a cardinal one (a link of octile
// shape; the elbow is put back as a waypoint by `finish`). An intermediate
// jump point has no forced neighbour under no corner cutting, so its
// successors are exactly its two cardinal jumps and the diagonal onwards:
// generating them from the node expanded finds the same costs with fewer
// nodes through OPEN. The direction a node was reached in is that of the
// last run of its link: diagonal when the link is a pure diagonal, else the
// cardinal of its longer side.
template <class Jumps, class H, bool Pruned = false>
class JumpPointSuccessors {
  public:
    static constexpr bool keeps_closed_list = false;

    JumpPointSuccessors(const Grid& grid, const SearchState& state, const Jumps& jumps, Cell goal,
                        H heuristic, const CellOfIndex& cell_of)
        : grid_(grid), cell_of_(cell_of), state_(state), jumps_(jumps), goal_(goal), heuristic_(heuristic) {}

    double h(Cell q) const { return heuristic_(q); }

    template <class Relax>
    bool expand(const Expansion& node, Relax& relax, Result& result) {
        if (node.parent == SearchState::no_parent) return expand_start(node, relax, result);
        // The direction the node was reached in selects one expansion,
        // compiled with its directions fixed (warthog's expansion policies
        // do the same with their templates).
        const Cell cn = node.cell, p = cell_of_(node.parent);
        int dr = sign(cn.row - p.row), dc = sign(cn.col - p.col);
        if constexpr (Pruned) {
            const int lr = std::abs(cn.row - p.row), lc = std::abs(cn.col - p.col);
            if (lr > lc) dc = 0;
            if (lc > lr) dr = 0;
        }
        switch ((dr + 1) * 3 + (dc + 1)) {
            case 0: return expand_from<-1, -1>(node, relax, result);
            case 1: return expand_from<-1, 0>(node, relax, result);
            case 2: return expand_from<-1, +1>(node, relax, result);
            case 3: return expand_from<0, -1>(node, relax, result);
            case 5: return expand_from<0, +1>(node, relax, result);
            case 6: return expand_from<+1, -1>(node, relax, result);
            case 7: return expand_from<+1, 0>(node, relax, result);
            default: return expand_from<+1, +1>(node, relax, result);
        }
    }

    template <class Refill>
    bool exhausted(Refill&, Result&) { return false; }
    void finish(std::vector<Cell>& waypoints) const {
        if constexpr (Pruned) {
            insert_elbows(waypoints);
        } else {
            if (goal_elbow_.row >= 0) waypoints.insert(waypoints.end() - 1, goal_elbow_);
        }
    }
    // JPS is complete: OPEN ran dry, so no path exists.
    Status unreached(Workspace&) const { return Status::no_path; }

  private:
    // One bit per direction (dr, dc in {-1, 0, 1}).
    static constexpr unsigned bit_of(int dr, int dc) { return 1u << ((dr + 1) * 3 + (dc + 1)); }

    // Relaxes the jump point q, reached from the node by a straight segment
    // (or, for the goal, by an octile path turning at `elbow`); true once the
    // goal is settled.
    template <class Relax>
    bool relax_jump_point(const Expansion& node, Relax& relax, Cell q, Cell elbow) {
        const Cell cn = node.cell;
        const int lr = std::abs(q.row - cn.row), lc = std::abs(q.col - cn.col);
        const int lo = std::min(lr, lc);  // lr == lc on a diagonal, lo == 0 on a cardinal segment
        const double g = node.g + (search_sqrt2 * lo + (lr + lc - 2 * lo));
        if (!relax(grid_.index(q), q, g)) return false;
        if (q != goal_) return false;
        goal_elbow_ = elbow;
        return g <= node.f;
    }

    // The same for a jump point q found in direction (dr, dc) from the node:
    // its g, the run's length k (times search_sqrt2 on a diagonal) added to
    // the node's, is the sum relax_jump_point forms for that segment.
    template <int dr, int dc, class Relax>
    bool relax_along(const Expansion& node, Relax& relax, Cell q) {
        const int k = dr > 0 ? q.row - node.cell.row
                    : dr < 0 ? node.cell.row - q.row
                    : dc > 0 ? q.col - node.cell.col
                             : node.cell.col - q.col;
        const double g = node.g + (dr != 0 && dc != 0 ? search_sqrt2 * k : static_cast<double>(k));
        if (!relax(grid_.index(q), q, g)) return false;
        if (q != goal_) return false;
        goal_elbow_ = jps_detail::no_cell;
        return g <= node.f;
    }

    // When the goal lies in one of the node's successor directions (`mask`
    // has bit bit_of(dr, dc) of each) and the octile path to it is free, the
    // goal is the node's only successor: sets `settled` to what relaxing it
    // says and returns true.
    template <class Relax>
    bool goal_first(const Expansion& node, unsigned mask, Relax& relax, Result& result, bool& settled) {
        const Cell cn = node.cell;
        const int tr = sign(goal_.row - cn.row), tc = sign(goal_.col - cn.col);
        if (!(mask & bit_of(tr, tc))) return false;
        Cell elbow;
        if (!jumps_.goal_in_view(cn.row, cn.col, elbow, result.checked)) return false;
        settled = relax_jump_point(node, relax, goal_, elbow == cn || elbow == goal_ ? jps_detail::no_cell : elbow);
        return true;
    }

    // The jump points of jps2, relaxed a batch at a time in the order they
    // are found (their states prefetched as they are).
    template <class Relax>
    struct Gather {
        static constexpr int capacity = 32;
        struct Hit {
            int row, col, elbow_row, elbow_col;  // no initialisers: the buffer is not zeroed per expansion
        };
        JumpPointSuccessors& self;
        const Expansion& node;
        Relax& relax;
        Hit hits[capacity];
        int pending = 0;
        bool settled = false;

        Gather(JumpPointSuccessors& s, const Expansion& n, Relax& r) : self(s), node(n), relax(r) {}

        bool flush() {
            for (int k = 0; k < pending; ++k)
                if (self.relax_jump_point(node, relax, Cell{hits[k].row, hits[k].col},
                                          Cell{hits[k].elbow_row, hits[k].elbow_col}))
                    return true;
            pending = 0;
            return false;
        }
        bool operator()(Cell q, Cell elbow) {
            self.prefetch(q);
            hits[pending] = Hit{q.row, q.col, elbow.row, elbow.col};
            if (++pending == capacity) settled = flush();
            return settled;
        }
        void cardinal(Cell q) {
            if (q.row >= 0) (*this)(q, node.cell);
        }
    };

    // A jump point found: its search state (relaxed soon) and what its jumps
    // read (when it is expanded) are asked for.
    void prefetch(Cell q) const {
        const std::int32_t i = grid_.index(q);
        state_.prefetch(i);
        jumps_.prefetch(i);
    }

    // The cardinal jump (dr, dc) from the node, for jps; its state prefetched.
    template <int dr, int dc>
    Cell cardinal(Cell cn, Result& result) {
        const Cell q = jumps_.template cardinal<dr, dc>(cn.row, cn.col, result.checked);
        if (q.row >= 0) prefetch(q);
        return q;
    }
    template <int dr, int dc>
    Cell diagonal(Cell cn, Result& result) {
        const Cell q = jumps_.template diagonal<dr, dc>(cn.row, cn.col, result.checked);
        if (q.row >= 0) prefetch(q);
        return q;
    }

    // The successors of the node reached in direction (DR, DC). All jumps
    // first, then the relaxations in order: the successors' states,
    // prefetched, arrive from memory together rather than one by one. The
    // order is the natural directions, then the forced ones side by side;
    // jps2 takes the cardinal ones first, then the diagonal runs, each in
    // that order, and relaxes the jump points as they are found.
    template <int DR, int DC, class Relax>
    bool expand_from(const Expansion& node, Relax& relax, Result& result) {
        const Cell cn = node.cell;
        bool settled = false;
        if constexpr (DR != 0 && DC != 0) {
            // A diagonal move: its two cardinal components and itself (no forced neighbours).
            constexpr unsigned mask = bit_of(DR, 0) | bit_of(0, DC) | bit_of(DR, DC);
            if (goal_first(node, mask, relax, result, settled)) return settled;
            if constexpr (Pruned) {
                Gather<Relax> gather{*this, node, relax};
                gather.cardinal(jumps_.template cardinal<DR, 0>(cn.row, cn.col, result.checked));
                gather.cardinal(jumps_.template cardinal<0, DC>(cn.row, cn.col, result.checked));
                if (!gather.settled) jumps_.template diagonal_pruned<DR, DC>(cn.row, cn.col, result.checked, gather);
                return gather.settled || gather.flush();
            } else {
                const Cell a = cardinal<DR, 0>(cn, result), b = cardinal<0, DC>(cn, result),
                           d = diagonal<DR, DC>(cn, result);
                return (a.row >= 0 && relax_along<DR, 0>(node, relax, a)) ||
                       (b.row >= 0 && relax_along<0, DC>(node, relax, b)) ||
                       (d.row >= 0 && relax_along<DR, DC>(node, relax, d));
            }
        } else {
            // A cardinal move: on, and a side (AR, AC) or (-AR, -AC) where it is forced:
            // where the diagonal from the cell behind to cn + side would cut a corner.
            constexpr int AR = DC != 0 ? 1 : 0, AC = DR != 0 ? 1 : 0;
            const bool plus = jumps_.template side_opens<DR, DC, AR, AC>(cn.row, cn.col),
                       minus = jumps_.template side_opens<DR, DC, -AR, -AC>(cn.row, cn.col);
            const unsigned mask = bit_of(DR, DC) | (plus ? bit_of(AR, AC) | bit_of(DR + AR, DC + AC) : 0u) |
                                  (minus ? bit_of(-AR, -AC) | bit_of(DR - AR, DC - AC) : 0u);
            if (goal_first(node, mask, relax, result, settled)) return settled;
            if constexpr (Pruned) {
                Gather<Relax> gather{*this, node, relax};
                gather.cardinal(jumps_.template cardinal<DR, DC>(cn.row, cn.col, result.checked));
                if (plus) gather.cardinal(jumps_.template cardinal<AR, AC>(cn.row, cn.col, result.checked));
                if (minus) gather.cardinal(jumps_.template cardinal<-AR, -AC>(cn.row, cn.col, result.checked));
                if (plus && !gather.settled)
                    jumps_.template diagonal_pruned<DR + AR, DC + AC>(cn.row, cn.col, result.checked, gather);
                if (minus && !gather.settled)
                    jumps_.template diagonal_pruned<DR - AR, DC - AC>(cn.row, cn.col, result.checked, gather);
                return gather.settled || gather.flush();
            } else {
                using jps_detail::no_cell;  // a side not forced
                const Cell on = cardinal<DR, DC>(cn, result);
                const Cell a = plus ? cardinal<AR, AC>(cn, result) : no_cell;
                const Cell b = plus ? diagonal<DR + AR, DC + AC>(cn, result) : no_cell;
                const Cell c = minus ? cardinal<-AR, -AC>(cn, result) : no_cell;
                const Cell d = minus ? diagonal<DR - AR, DC - AC>(cn, result) : no_cell;
                return (on.row >= 0 && relax_along<DR, DC>(node, relax, on)) ||
                       (a.row >= 0 && relax_along<AR, AC>(node, relax, a)) ||
                       (b.row >= 0 && relax_along<DR + AR, DC + AC>(node, relax, b)) ||
                       (c.row >= 0 && relax_along<-AR, -AC>(node, relax, c)) ||
                       (d.row >= 0 && relax_along<DR - AR, DC - AC>(node, relax, d));
            }
        }
    }

    // The start: every direction, in the motion model's order (S, E, N, W,
    // then the diagonals NW, NE, SW, SE).
    template <class Relax>
    bool expand_start(const Expansion& node, Relax& relax, Result& result) {
        const Cell cn = node.cell;
        bool settled = false;
        constexpr unsigned every = 0x1ffu & ~bit_of(0, 0);
        if (goal_first(node, every, relax, result, settled)) return settled;
        if constexpr (Pruned) {
            Gather<Relax> gather{*this, node, relax};
            gather.cardinal(jumps_.template cardinal<+1, 0>(cn.row, cn.col, result.checked));
            gather.cardinal(jumps_.template cardinal<0, +1>(cn.row, cn.col, result.checked));
            gather.cardinal(jumps_.template cardinal<-1, 0>(cn.row, cn.col, result.checked));
            gather.cardinal(jumps_.template cardinal<0, -1>(cn.row, cn.col, result.checked));
            if (!gather.settled) jumps_.template diagonal_pruned<-1, -1>(cn.row, cn.col, result.checked, gather);
            if (!gather.settled) jumps_.template diagonal_pruned<-1, +1>(cn.row, cn.col, result.checked, gather);
            if (!gather.settled) jumps_.template diagonal_pruned<+1, -1>(cn.row, cn.col, result.checked, gather);
            if (!gather.settled) jumps_.template diagonal_pruned<+1, +1>(cn.row, cn.col, result.checked, gather);
            return gather.settled || gather.flush();
        } else {
            const Cell found[8] = {cardinal<+1, 0>(cn, result),  cardinal<0, +1>(cn, result),
                                   cardinal<-1, 0>(cn, result),  cardinal<0, -1>(cn, result),
                                   diagonal<-1, -1>(cn, result), diagonal<-1, +1>(cn, result),
                                   diagonal<+1, -1>(cn, result), diagonal<+1, +1>(cn, result)};
            for (const Cell q : found)
                if (q.row >= 0 && relax_jump_point(node, relax, q, jps_detail::no_cell)) return true;
            return false;
        }
    }

    // Puts back the turn of every link of octile shape (diagonal run first).
    static void insert_elbows(std::vector<Cell>& waypoints) {
        const auto bent = [](Cell a, Cell b) {
            const int lr = std::abs(b.row - a.row), lc = std::abs(b.col - a.col);
            return lr != 0 && lc != 0 && lr != lc;
        };
        std::size_t turns = 0;
        for (std::size_t i = 1; i < waypoints.size(); ++i) turns += bent(waypoints[i - 1], waypoints[i]);
        if (turns == 0) return;
        std::vector<Cell> path;
        path.reserve(waypoints.size() + turns);
        path.push_back(waypoints.front());
        for (std::size_t i = 1; i < waypoints.size(); ++i) {
            const Cell a = waypoints[i - 1], b = waypoints[i];
            if (bent(a, b)) {
                const int k = std::min(std::abs(b.row - a.row), std::abs(b.col - a.col));
                path.push_back({a.row + k * sign(b.row - a.row), a.col + k * sign(b.col - a.col)});
            }
            path.push_back(b);
        }
        waypoints = std::move(path);
    }

    const Grid& grid_;
    const CellOfIndex& cell_of_;  // the workspace's, for this grid
    const SearchState& state_;
    const Jumps& jumps_;
    Cell goal_;
    H heuristic_;
    Cell goal_elbow_ = jps_detail::no_cell;  // the turn of the goal's current parent link, if it came into view
};

// Jump point search with the given jumps (with intermediate pruning when
// `Pruned`); the caller has checked the options.
template <bool Pruned = false, class Jumps>
Result jump_point_search(const Grid& grid, Workspace& ws, const Jumps& jumps, Cell start, Cell goal,
                         const Options& options) {
    return with_heuristic(options, goal, 1.0, [&](auto heuristic) {
        JumpPointSuccessors<Jumps, decltype(heuristic), Pruned> successors(grid, ws.state, jumps, goal, heuristic,
                                                                           ws.cell_of);
        return best_first_search<decltype(successors), QuadOpenList>(grid, ws, start, goal, options, successors);
    });
}

// JPS on the bit-packed grid `bits` of `grid` (BitGrids(grid)).
inline Result jps_search(const Grid& grid, Workspace& ws, const BitGrids& bits, Cell start, Cell goal,
                         const Options& options) {
    require_capable(planner_spec(Algorithm::jps), options.diagonal, false);
    return jump_point_search(grid, ws, OnlineJumps(grid, bits, goal), start, goal, options);
}

// JPS with intermediate pruning (jps2) on the same bit-packed grid.
inline Result jps2_search(const Grid& grid, Workspace& ws, const BitGrids& bits, Cell start, Cell goal,
                          const Options& options) {
    require_capable(planner_spec(Algorithm::jps2), options.diagonal, false);
    return jump_point_search<true>(grid, ws, OnlineJumps(grid, bits, goal), start, goal, options);
}

}  // namespace rmb
