// rmb/jps_cost.hpp — jps_cost: exact jump point search over cell costs
// (docs/design.md §6, "Jump point search over costs"), in the spirit of JPSW
// (Carlson, Moghadam, Harabor, Stuckey and Ebrahimi, "Optimal Pathfinding on
// Weighted Grid Maps", AAAI 2023), for this project's cost model: a move costs
// its length times the cost of the cell it enters.
//
//  * A free cell is *pass-through* when its 3 x 3 neighbourhood lies in the
//    grid, is free and has one cost; every other free cell is a *stop* cell
//    (an obstacle edge, the grid edge or a cost change is within one cell).
//    The flags are a bit grid and its transpose (CostJumpGrid), built once per
//    costmap; update_costmap recomputes them over the changed window plus a
//    margin of one cell.
//  * The search is A* over stop cells, the start and the goal. A node is
//    expanded in every direction its diagonal rule allows, whatever way it
//    was reached, so the search state is one g and one parent per cell. From
//    a node a, a cardinal ray runs through pass-through cells to the first
//    stop cell (or the goal); a diagonal ray steps diagonally through
//    pass-through cells and, at each of them, runs the two cardinal rays of
//    its components; the ray ends at its first stop cell (or the goal). Over
//    4-connected grids vertical rays take the part of diagonal ones and run
//    the two horizontal rays. Every cell a ray ends at is relaxed with a as
//    its parent; the cell between (the elbow) is implied: diagonal (vertical)
//    steps first.
//  * Along a ray every cell entered has the cost of the first one (each is in
//    the uniform 3 x 3 block of a pass-through cell before it), so a ray of i
//    diagonal and j cardinal steps costs (i sqrt 2 + j) c. Edge costs are >= 1
//    per unit of length, so the Euclidean and octile heuristics stay
//    consistent over this graph of jumps.
//  * Rays read 64 flags a word (a horizontal ray reads the bit grid, a
//    vertical one its transpose); the search state is a hash table of the
//    cells the search relaxed (NodeTable, one per thread), so memory grows
//    with the nodes, not with the map (a tiled state would allocate a tile
//    for each of the scattered cells rays end at).
//
// Steps cost their exact length (1 or sqrt 2), so the weighted cost is the
// optimum's up to the rounding of sums of doubles. Metrics: expanded = nodes
// expanded; generated = pushes onto OPEN; checked = cells stepped over by rays.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

#include "best_first.hpp"
#include "cost_search.hpp"
#include "bits.hpp"
#include "grid.hpp"
#include "limits.hpp"
#include "types.hpp"
#include "workspace.hpp"

namespace rmb {

// The share of pass-through cells from which open_list = auto prefers
// jps_cost to the cost search (planner.hpp; bench/results/jps_cost.md).
inline constexpr double jps_cost_min_pass_share = 0.3;

// One bit per cell (1 = pass-through), each row padded by a word of zeros on
// both sides and rows -1 and rows() stored as zeros, so every scan ends at a
// stop bit inside the padding at the latest; with its transpose.
class CostJumpGrid {
  public:
    CostJumpGrid(const Grid& grid, const CellCosts& costs)
        : rows_(grid.rows()), cols_(grid.cols()), row_words_(static_cast<std::size_t>(cols_ + 63) / 64 + 2),
          col_words_(static_cast<std::size_t>(rows_ + 63) / 64 + 2),
          rows_bits_(row_words_ * static_cast<std::size_t>(rows_ + 2), 0u),
          cols_bits_(col_words_ * static_cast<std::size_t>(cols_ + 2), 0u) {
        refresh(grid, costs, 0, 0, rows_, cols_);
    }

    // Recomputes the flags of the cells within one cell of the window of
    // rows [r0, r1) and columns [c0, c1), whose cells (or costs) changed.
    void refresh(const Grid& grid, const CellCosts& costs, int r0, int c0, int r1, int c1) {
        r0 = std::max(r0 - 1, 0);
        c0 = std::max(c0 - 1, 0);
        r1 = std::min(r1 + 1, rows_);
        c1 = std::min(c1 + 1, cols_);
        for (int r = r0; r < r1; ++r)
            for (int c = c0; c < c1; ++c) assign(r, c, pass_through(grid, costs, r, c));
    }

    bool pass(int r, int c) const { return bit(row(r), c); }
    // The share of the cells that are pass-through.
    double pass_share() const {
        return static_cast<double>(passing_) / (static_cast<double>(rows_) * static_cast<double>(cols_));
    }
    const std::uint64_t* row(int r) const { return rows_bits_.data() + static_cast<std::ptrdiff_t>(r + 1) * row_words_; }
    const std::uint64_t* column(int c) const {
        return cols_bits_.data() + static_cast<std::ptrdiff_t>(c + 1) * col_words_;
    }
    std::size_t bytes() const { return (rows_bits_.size() + cols_bits_.size()) * sizeof(std::uint64_t); }

    // The first position after x (towards +1 when forward, else -1) on `line`
    // whose flag is 0; `line` is a row (positions = columns) or a column.
    template <bool forward>
    static int next_stop(const std::uint64_t* line, int x) {
        if (forward) {
            std::size_t bit = static_cast<std::size_t>(x + 65);
            std::size_t w = bit / 64;
            std::uint64_t m = ~line[w] & (~std::uint64_t{0} << (bit % 64));
            while (m == 0) m = ~line[++w];
            return static_cast<int>(w * 64 + static_cast<std::size_t>(count_trailing_zeros(m))) - 64;
        }
        std::size_t bit = static_cast<std::size_t>(x + 63);
        std::size_t w = bit / 64;
        std::uint64_t m = ~line[w] & (~std::uint64_t{0} >> (63 - bit % 64));
        while (m == 0) m = ~line[--w];
        return static_cast<int>(w * 64 + 63 - static_cast<std::size_t>(count_leading_zeros(m))) - 64;
    }

  private:
    static bool bit(const std::uint64_t* line, int x) {
        const std::size_t b = static_cast<std::size_t>(x + 64);
        return (line[b / 64] >> (b % 64)) & 1u;
    }
    static void put(std::uint64_t* line, int x, bool on) {
        const std::size_t b = static_cast<std::size_t>(x + 64);
        const std::uint64_t m = std::uint64_t{1} << (b % 64);
        line[b / 64] = on ? (line[b / 64] | m) : (line[b / 64] & ~m);
    }
    void assign(int r, int c, bool on) {
        if (bit(row(r), c) != on) passing_ += on ? 1 : -1;
        put(rows_bits_.data() + static_cast<std::ptrdiff_t>(r + 1) * row_words_, c, on);
        put(cols_bits_.data() + static_cast<std::ptrdiff_t>(c + 1) * col_words_, r, on);
    }
    // Free, inside, and its 3 x 3 block inside, free and of one cost.
    static bool pass_through(const Grid& grid, const CellCosts& costs, int r, int c) {
        if (r < 1 || c < 1 || r >= grid.rows() - 1 || c >= grid.cols() - 1) return false;
        if (costs.codes.data != nullptr) {
            // Equal codes, none blocked: one cost (equal costs of other codes stop, which is only cautious).
            const std::uint8_t* p = costs.codes.data + r * costs.codes.stride + c;
            const std::uint8_t v = *p;
            if (grid.blocked(r, c)) return false;
            for (int dr = -1; dr <= 1; ++dr) {
                const std::uint8_t* q = p + dr * costs.codes.stride;
                if (q[-1] != v || q[0] != v || q[1] != v) return false;
            }
            return true;
        }
        if (grid.blocked(r, c)) return false;
        const double v = costs.at(r, c);
        for (int dr = -1; dr <= 1; ++dr)
            for (int dc = -1; dc <= 1; ++dc)
                if (grid.blocked(r + dr, c + dc) || costs.at(r + dr, c + dc) != v) return false;
        return true;
    }

    int rows_, cols_;
    std::size_t row_words_, col_words_;
    std::vector<std::uint64_t> rows_bits_, cols_bits_;
    std::int64_t passing_ = 0;  // pass-through cells
};

namespace jps_cost_detail {

// The search state of jps_cost's nodes: g, parent and closed per cell the
// search relaxed, in an open-addressing hash table (linear probing, at most
// half full), so memory follows the nodes, not the map: rays relax cells
// scattered over it, one or two per tile of a tiled state.
class NodeTable {
  public:
    static constexpr std::int32_t no_parent = SearchState::no_parent;
    void begin() {
        if (slots_.empty()) grow(1u << 12);
        for (const std::uint32_t k : used_) slots_[k].key = empty;
        used_.clear();
    }
    bool closed(std::int32_t i) const {
        const Slot* s = find(i);
        return s != nullptr && s->closed;
    }
    double g(std::int32_t i) const {
        const Slot* s = find(i);
        return s != nullptr ? s->g : std::numeric_limits<double>::infinity();
    }
    std::int32_t parent(std::int32_t i) const { return find(i)->parent; }
    // Sets g and parent of cell i if g improves on it and i is not closed.
    bool improve(std::int32_t i, double g, std::int32_t parent) {
        Slot& s = slot(i);
        if (s.closed || !(g < s.g)) return false;
        s.g = g;
        s.parent = parent;
        return true;
    }
    void close(std::int32_t i) { slot(i).closed = true; }

  private:
    static constexpr std::int32_t empty = -1;
    struct Slot {
        std::int32_t key = empty;
        std::int32_t parent = no_parent;
        double g = 0.0;
        bool closed = false;
    };
    std::uint32_t home(std::int32_t i) const {
        return (static_cast<std::uint32_t>(i) * 2654435761u) >> shift_;
    }
    const Slot* find(std::int32_t i) const {
        for (std::uint32_t k = home(i);; k = (k + 1) & mask_) {
            const Slot& s = slots_[k];
            if (s.key == i) return &s;
            if (s.key == empty) return nullptr;
        }
    }
    Slot& slot(std::int32_t i) {
        if (2 * (used_.size() + 1) > slots_.size()) grow(2 * slots_.size());
        for (std::uint32_t k = home(i);; k = (k + 1) & mask_) {
            Slot& s = slots_[k];
            if (s.key == i) return s;
            if (s.key == empty) {
                s = Slot{i, no_parent, std::numeric_limits<double>::infinity(), false};
                used_.push_back(k);
                return s;
            }
        }
    }
    void grow(std::size_t size) {
        std::vector<Slot> old;
        old.swap(slots_);
        std::vector<std::uint32_t> was;
        was.swap(used_);
        slots_.assign(size, Slot{});
        mask_ = static_cast<std::uint32_t>(size - 1);
        shift_ = 32;
        for (std::size_t n = size; n > 1; n >>= 1) --shift_;
        for (const std::uint32_t k : was) {
            const Slot& s = old[k];
            std::uint32_t j = home(s.key);
            while (slots_[j].key != empty) j = (j + 1) & mask_;
            slots_[j] = s;
            used_.push_back(j);
        }
    }
    std::vector<Slot> slots_;
    std::vector<std::uint32_t> used_;
    std::uint32_t mask_ = 0;
    int shift_ = 32;
};

// One table per thread, kept between searches (a thread plans one search at a time).
inline NodeTable& node_table() {
    static thread_local NodeTable table;
    return table;
}

// For a node a entered by the move `in` from p = a - in, and a move `out`
// from a to n = a + out: the paths from p to n that avoid a and may be
// cheaper than p -> a -> n (docs/design.md §6, "Jump point search over
// costs"): the single move p -> n, or two moves p -> y -> n. Every cell
// involved, corners included, lies in a's 3 x 3 block (bit (dr + 1) * 3 +
// (dc + 1)), so a detour is the free cells it needs and the cells it enters
// with their step lengths.
struct Detour {
    unsigned need = 0;               // the block's cells that must be free
    int steps = 0;                   // 1 or 2
    std::array<int, 2> entered{};    // block bits of the cells entered
    std::array<double, 2> length{};  // each step's length
};
struct DetourSet {
    bool back = false;  // n == p
    int count = 0;
    std::array<Detour, 3> detours{};
};
struct DetourTable {
    std::array<std::array<DetourSet, 8>, 8> at{};  // [in][out], motion-model indices
};
inline int block_bit(int dr, int dc) { return (dr + 1) * 3 + (dc + 1); }
inline DetourTable make_detours(DiagonalRule rule) {
    DetourTable t;
    const bool four = rule == DiagonalRule::never;
    const auto adjacent = [&](int dr, int dc) {
        const int ar = std::abs(dr), ac = std::abs(dc);
        return four ? ar + ac == 1 : std::max(ar, ac) == 1;
    };
    // The cells the move u -> v needs free (v, and its corners without corner cutting).
    const auto needs = [&](int ur, int uc, int vr, int vc) {
        unsigned m = 1u << block_bit(vr, vc);
        if (rule == DiagonalRule::no_corner_cut && ur != vr && uc != vc)
            m |= (1u << block_bit(vr, uc)) | (1u << block_bit(ur, vc));
        return m;
    };
    for (int in = 0; in < 8; ++in)
        for (int out = 0; out < 8; ++out) {
            DetourSet& set = t.at[in][out];
            const int pr = -motion_model[in].dr, pc = -motion_model[in].dc;
            const int nr = motion_model[out].dr, nc = motion_model[out].dc;
            if (nr == pr && nc == pc) {
                set.back = true;
                continue;
            }
            if (adjacent(nr - pr, nc - pc)) {
                Detour& d = set.detours[static_cast<std::size_t>(set.count++)];
                d.need = needs(pr, pc, nr, nc);
                d.steps = 1;
                d.entered[0] = block_bit(nr, nc);
                d.length[0] = nr != pr && nc != pc ? sqrt2 : 1.0;
            }
            for (int yr = -1; yr <= 1; ++yr)
                for (int yc = -1; yc <= 1; ++yc) {
                    if ((yr == 0 && yc == 0) || (yr == pr && yc == pc) || (yr == nr && yc == nc)) continue;
                    if (!adjacent(yr - pr, yc - pc) || !adjacent(nr - yr, nc - yc) || set.count == 3) continue;
                    Detour& d = set.detours[static_cast<std::size_t>(set.count++)];
                    d.need = needs(pr, pc, yr, yc) | needs(yr, yc, nr, nc);
                    d.steps = 2;
                    d.entered = {block_bit(yr, yc), block_bit(nr, nc)};
                    d.length = {yr != pr && yc != pc ? sqrt2 : 1.0, nr != yr && nc != yc ? sqrt2 : 1.0};
                }
        }
    return t;
}
inline const DetourTable& detours(DiagonalRule rule) {
    static const DetourTable tables[3] = {make_detours(DiagonalRule::no_corner_cut), make_detours(DiagonalRule::allow),
                                          make_detours(DiagonalRule::never)};
    return tables[static_cast<int>(rule)];
}
// The motion-model index of the unit move (dr, dc).
inline int direction_index(int dr, int dc) {
    for (int d = 0; d < 8; ++d)
        if (motion_model[d].dr == dr && motion_model[d].dc == dc) return d;
    return -1;
}

template <class H, class Costs>
class Search {
  public:
    Search(const Grid& grid, const Costs& costs, const CostJumpGrid& jumps, Workspace& ws, Cell goal,
           const Options& options, const H& h, Result& result)
        : grid_(grid), costs_(costs), jumps_(jumps), state_(node_table()), open_(ws.radix_open), goal_(goal),
          goal_index_(grid.index(goal)), rule_(options.diagonal), detours_(detours(options.diagonal)),
          moves_(detail::move_table(options.diagonal)), h_(h),
          result_(result) {}

    Result run(Cell start, const Options& options) {
        SearchLimits limits(options);
        state_.begin();
        open_.clear();
        const std::int32_t s = grid_.index(start);
        state_.improve(s, 0.0, SearchState::no_parent);
        open_.push(h_(start), 0.0, s);
        ++result_.generated;
        while (!open_.empty()) {
            const OpenEntry e = open_.pop();
            const std::int32_t i = e.index;
            if (state_.closed(i)) continue;
            if (i == goal_index_) {
                mark_end();
                result_.status = Status::found;
                result_.waypoints = path(i);
                return std::move(result_);
            }
            if (limits.reached(result_.expanded, result_.status)) {
                mark_end();
                return std::move(result_);
            }
            state_.close(i);
            ++result_.expanded;
            const Cell a = grid_.cell(i);
            if (options.record_expanded) result_.expanded_cells.push_back(a);
            const double ga = state_.g(i);
            const int in = last_move(i, a);
            // a's 3 x 3 block: its free cells and their costs.
            unsigned free = 0;
            std::array<double, 9> cost{};
            for (int dr = -1, k = 0; dr <= 1; ++dr)
                for (int dc = -1; dc <= 1; ++dc, ++k)
                    if (grid_.free(a.row + dr, a.col + dc)) {
                        free |= 1u << k;
                        cost[static_cast<std::size_t>(k)] = costs_.at(a.row + dr, a.col + dc);
                    }
            unsigned allowed = moves_.allowed[free];
            while (allowed) {
                const int d = count_trailing_zeros(allowed);
                allowed &= allowed - 1;
                const auto [dr, dc] = motion_model[d];
                if (in >= 0 && pruned(free, cost, in, d)) continue;
                const double c = cost[static_cast<std::size_t>(block_bit(dr, dc))];
                if (dr != 0 && dc != 0)
                    sweep(i, a, ga, dr, dc, c);
                else if (rule_ == DiagonalRule::never && dr != 0)
                    sweep(i, a, ga, dr, 0, c);
                else
                    ray(i, a, ga, dr, dc, c);
            }
        }
        mark_end();
        result_.status = Status::no_path;
        return std::move(result_);
    }

  private:
    // The motion-model index of the move that entered node i (-1: the start).
    int last_move(std::int32_t i, Cell a) const {
        const std::int32_t p = state_.parent(i);
        if (p == SearchState::no_parent) return -1;
        const Cell parent = grid_.cell(p);
        Cell from = elbow(parent, a);
        if (from == a) from = parent;  // a straight jump
        const int dr = a.row - from.row, dc = a.col - from.col;
        return direction_index((dr > 0) - (dr < 0), (dc > 0) - (dc < 0));
    }
    // The cell where the jump from node a to q turns (a itself for a straight one).
    Cell elbow(Cell a, Cell q) const {
        const int drow = q.row - a.row, dcol = q.col - a.col;
        if (rule_ == DiagonalRule::never) return drow == 0 ? a : Cell{q.row, a.col};  // vertical first
        const int sr = (drow > 0) - (drow < 0), sc = (dcol > 0) - (dcol < 0);
        const int diagonal = std::min(std::abs(drow), std::abs(dcol));
        return {a.row + sr * diagonal, a.col + sc * diagonal};
    }
    static double length(int dr, int dc) { return dr != 0 && dc != 0 ? sqrt2 : 1.0; }
    // Is the move `out` from node a, entered by the move `in`, on no least-cost
    // path? So when a path from p = a - in to n = a + out that avoids a costs
    // strictly less than p -> a -> n (docs/design.md §6). `free` and `cost`:
    // a's 3 x 3 block.
    bool pruned(unsigned free, const std::array<double, 9>& cost, int in, int out) const {
        const DetourSet& set = detours_.at[in][out];
        if (set.back) return true;
        const Direction i = motion_model[in], o = motion_model[out];
        const double cn = cost[static_cast<std::size_t>(block_bit(o.dr, o.dc))];
        // A relative margin far above the rounding of these sums: a tie is never pruned.
        const double bound = (length(i.dr, i.dc) * cost[4] + length(o.dr, o.dc) * cn) * (1.0 - 1e-12);
        for (int k = 0; k < set.count; ++k) {
            const Detour& d = set.detours[static_cast<std::size_t>(k)];
            if ((free & d.need) != d.need) continue;
            double c = d.length[0] * cost[static_cast<std::size_t>(d.entered[0])];
            if (d.steps == 2) c += d.length[1] * cost[static_cast<std::size_t>(d.entered[1])];
            if (c < bound) return true;
        }
        return false;
    }

    // Is the move `out` from node a (cost ca), entered by the move `in`, on
    // no least-cost path? So when a path from p = a - in to n = a + out that
    // avoids a costs strictly less than p -> a -> n (docs/design.md §6).
    void mark_end() { searched = std::chrono::steady_clock::now(); }

    void relax(Cell q, double g, std::int32_t parent) {
        const std::int32_t qi = grid_.index(q);
        if (!state_.improve(qi, g, parent)) return;
        open_.push(g + h_(q), g, qi);
        ++result_.generated;
    }

    // The first stop cell (or the goal) on the cardinal ray from the
    // pass-through cell y in direction (dr, dc); its distance from y in `k`.
    Cell scan(Cell y, int dr, int dc, int& k) const {
        int to;
        if (dr == 0) {
            const std::uint64_t* line = jumps_.row(y.row);
            to = dc > 0 ? CostJumpGrid::next_stop<true>(line, y.col) : CostJumpGrid::next_stop<false>(line, y.col);
            if (goal_.row == y.row && (dc > 0 ? goal_.col > y.col && goal_.col < to : goal_.col < y.col && goal_.col > to))
                to = goal_.col;
            k = std::abs(to - y.col);
            return {y.row, to};
        }
        const std::uint64_t* line = jumps_.column(y.col);
        to = dr > 0 ? CostJumpGrid::next_stop<true>(line, y.row) : CostJumpGrid::next_stop<false>(line, y.row);
        if (goal_.col == y.col && (dr > 0 ? goal_.row > y.row && goal_.row < to : goal_.row < y.row && goal_.row > to))
            to = goal_.row;
        k = std::abs(to - y.row);
        return {to, y.col};
    }

    bool stops(Cell y) const { return y == goal_ || !jumps_.pass(y.row, y.col); }

    // A cardinal ray from the node a (index ai, g ga) whose first cell costs c.
    void ray(std::int32_t ai, Cell a, double ga, int dr, int dc, double c) {
        const Cell n{a.row + dr, a.col + dc};
        ++result_.checked;
        if (stops(n)) return relax(n, ga + c, ai);
        int k;
        const Cell j = scan(n, dr, dc, k);
        result_.checked += k;
        relax(j, ga + (k + 1) * c, ai);
    }

    // A diagonal ray (or, 4-connected, a vertical one: dc == 0) from a, with
    // the cardinal rays of its components (the horizontal ones) at each cell.
    void sweep(std::int32_t ai, Cell a, double ga, int dr, int dc, double c) {
        Cell y{a.row + dr, a.col + dc};
        const double step = dc != 0 ? sqrt2 * c : c;
        for (int i = 1;; ++i) {
            ++result_.checked;
            const double gy = ga + i * step;
            if (stops(y)) return relax(y, gy, ai);
            int k;
            if (dc != 0) {
                const Cell v = scan(y, dr, 0, k);
                result_.checked += k;
                relax(v, gy + k * c, ai);
                const Cell w = scan(y, 0, dc, k);
                result_.checked += k;
                relax(w, gy + k * c, ai);
            } else {
                const Cell v = scan(y, 0, 1, k);
                result_.checked += k;
                relax(v, gy + k * c, ai);
                const Cell w = scan(y, 0, -1, k);
                result_.checked += k;
                relax(w, gy + k * c, ai);
            }
            y.row += dr;
            y.col += dc;
        }
    }

    // The waypoints: the nodes from the start, each jump's elbow between.
    std::vector<Cell> path(std::int32_t goal_index) const {
        std::vector<Cell> back;
        for (std::int32_t i = goal_index; i != SearchState::no_parent; i = state_.parent(i)) {
            const Cell q = grid_.cell(i);
            back.push_back(q);
            const std::int32_t p = state_.parent(i);
            if (p == SearchState::no_parent) break;
            const Cell a = grid_.cell(p);
            const Cell turn = elbow(a, q);
            if (turn != a && turn != q) back.push_back(turn);
        }
        return {back.rbegin(), back.rend()};
    }

    const Grid& grid_;
    const Costs& costs_;
    const CostJumpGrid& jumps_;
    NodeTable& state_;
    RadixOpenList& open_;
    Cell goal_;
    std::int32_t goal_index_;
    DiagonalRule rule_;
    const DetourTable& detours_;
    const detail::MoveTable& moves_;
    const H& h_;
    Result& result_;

  public:
    std::chrono::steady_clock::time_point searched{};
};

}  // namespace jps_cost_detail

// jps_cost over `grid` with `costs` (none: every cell costs 1) and their
// jump flags `jumps` (CostJumpGrid(grid, costs)).
inline Result jps_cost_search(const Grid& grid, const CellCosts& costs, const CostJumpGrid& jumps, Workspace& ws,
                              Cell start, Cell goal, const Options& options) {
    return with_heuristic(options, goal, 1.0, [&](auto heuristic) {
        const auto run = [&](const auto& cell_costs) {
            Result result;
            jps_cost_detail::Search<decltype(heuristic), std::decay_t<decltype(cell_costs)>> search(
                grid, cell_costs, jumps, ws, goal, options, heuristic, result);
            Result out = search.run(start, options);
            ws.searched = search.searched;
            return out;
        };
        if (costs.codes.data != nullptr) return run(costs.codes);
        if (costs.floats.data != nullptr) return run(costs.floats);
        return run(UniformCosts{});
    });
}

}  // namespace rmb
