// rmb/cost_search.hpp — astar and dijkstra over cell costs with
// open_list = radix: a search that costs little per expansion
// (docs/design.md §6, "The cost search").
//
// The general engine (best_first.hpp) serves every planner: tiled search
// state of 16 bytes a cell with parent links, OPEN entries keyed by the bits
// of f. Over costs, astar and dijkstra need much less:
//  * state: one double per cell in a flat array — +inf unseen, g when seen,
//    -g (the sign bit) once closed — so "improves and not closed" is one
//    compare (g' < state) and the closed test of a popped entry reads the same
//    8 bytes; no parent links: the path is descended from the goal through
//    the exact g field (a neighbour p with g(p) + step(p, q) == g(q), bit for
//    bit, is a predecessor on an optimal path), as NavFn descends its
//    potential. Cells written by a search are listed and reset by the next.
//  * OPEN: Dial's circular buckets over integer keys, exact (docs/design.md §6):
//      dijkstra keys a cell by floor(g): two cells whose g share a key
//      cannot improve each other (every step costs >= 1), so a key's cells
//      may be expanded in any order;
//      astar keys a cell by floor(16 (g + (15/16) h)): the scaled heuristic
//      stays consistent and every move raises f by >= 1/16, one key, so
//      again no cell improves another of its key.
//    Keys span a few units (the largest step and heuristic change): the
//    entries (4 bytes, the cell) are pushed and taken once, never moved.
//  * cells: over a costmap Planner's codes, a copy padded with a border of
//    code 255 (outside, blocked), so the 3 x 3 neighbourhood is read without
//    bounds tests; the blocked bit and the cost are the same byte and a
//    512-entry table gives the moves the diagonal rule allows for a 3 x 3
//    mask of free cells. Over float costs the same search reads the grid and
//    the cost array with bounds tests (same costs, same order, same results).
//
// Equal-cost paths may differ from the binary heap's (the tie order is
// another); costs equal the optimum. The flat state is 12 bytes a cell of the
// map (g, and the list of cells written), allocated on the first such query:
// Planners over more than cost_search_flat_max_cells cells plan with the
// tiled engine and the radix heap instead (bench/costmap_memory.py).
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

#include "grid.hpp"
#include "limits.hpp"
#include "types.hpp"

namespace rmb {

// Maps of at most this many cells get the flat state of the cost search.
inline constexpr std::size_t cost_search_flat_max_cells = std::size_t{1} << 22;
// f is keyed in units of 1 / cost_search_key_scale (<= the least step, 1).
inline constexpr double cost_search_key_scale = 1.0;
inline constexpr double cost_search_astar_key_scale = 16.0;
// The most buckets the queue may need (more: the tiled engine plans).
inline constexpr double cost_search_max_buckets = 65536.0;

// A costmap's codes with a border of 255 (outside the map) around them.
class PaddedCodes {
  public:
    static constexpr std::uint8_t outside = 255;
    void build(int rows, int cols) {
        rows_ = rows;
        cols_ = cols;
        stride_ = cols + 2;
        // 4 spare bytes: the cost search reads a row's three codes as one 32-bit word.
        data_.assign(static_cast<std::size_t>(rows + 2) * static_cast<std::size_t>(stride_) + 4, outside);
    }
    bool empty() const { return data_.empty(); }
    void clear() {
        data_.clear();
        data_.shrink_to_fit();
    }
    std::uint8_t* row(int r) { return data_.data() + static_cast<std::size_t>(r + 1) * stride_ + 1; }
    const std::uint8_t* data() const { return data_.data(); }
    int stride() const { return stride_; }
    int rows() const { return rows_; }
    int cols() const { return cols_; }

  private:
    std::vector<std::uint8_t> data_;
    int rows_ = 0, cols_ = 0, stride_ = 0;
};

// The buffers of the cost search, one set per Workspace.
class CostSearchBuffers {
  public:
    // Sizes the state for `cells` cells and makes every cell unseen.
    void begin(std::size_t cells) {
        constexpr double unseen = std::numeric_limits<double>::infinity();
        if (g_.size() != cells) {
            g_.assign(cells, unseen);
            touched_.assign(cells, 0);  // each cell is listed at most once a search
        } else if (touched_count_ > cells / 8) {
            std::fill(g_.begin(), g_.end(), unseen);
        } else {
            for (std::size_t k = 0; k < touched_count_; ++k) g_[static_cast<std::size_t>(touched_[k])] = unseen;
        }
        touched_count_ = 0;
    }
    double* g() { return g_.data(); }
    const double* g() const { return g_.data(); }
    // Lists a cell the search saw for the first time.
    void touch(std::int32_t i) { touched_[touched_count_++] = i; }
    std::size_t allocated_bytes() const {
        return g_.capacity() * sizeof(double) + touched_.capacity() * sizeof(std::int32_t);
    }
    void release() {
        g_ = {};
        touched_ = {};
        touched_count_ = 0;
        buckets_ = {};
        bits_ = {};
    }

    std::vector<std::vector<std::int32_t>> buckets_;
    std::vector<std::uint64_t> bits_;

  private:
    std::vector<double> g_;
    std::vector<std::int32_t> touched_;
    std::size_t touched_count_ = 0;
};

// Dial's circular buckets over monotone integer keys spanning less than the
// bucket count: bucket key mod count holds the cells pushed with that key,
// taken last in, first out; a bit per bucket finds the next non-empty one.
class BucketQueue {
  public:
    explicit BucketQueue(CostSearchBuffers& buffers, std::size_t span) : b_(buffers.buckets_), bits_(buffers.bits_) {
        std::size_t n = 64;
        while (n < span) n <<= 1;
        if (b_.size() != n) b_.resize(n);
        for (auto& bucket : b_) bucket.clear();
        bits_.assign(n / 64, 0);
        mask_ = n - 1;
    }
    bool empty() const { return size_ == 0; }
    // key >= the key of the last cell taken (a key rounded below it is taken at it).
    void push(std::uint64_t key, std::int32_t index) {
        if (key < current_) key = current_;
        const std::size_t b = key & mask_;
        b_[b].push_back(index);
        bits_[b >> 6] |= 1ull << (b & 63);
        ++size_;
    }
    std::int32_t pop() {
        std::size_t b = current_ & mask_;
        if (b_[b].empty()) {
            // The next non-empty bucket after b, cyclically.
            const std::size_t words = bits_.size();
            std::size_t w = b >> 6;
            std::uint64_t m = bits_[w] & (~0ull << (b & 63));
            std::size_t steps = 0;
            while (m == 0) {
                w = (w + 1) & (words - 1);
                m = bits_[w];
                ++steps;
            }
            const std::size_t next = (w << 6) | static_cast<std::size_t>(__builtin_ctzll(m));
            current_ += (next - b) & mask_;
            (void)steps;
            b = next;
        }
        std::vector<std::int32_t>& bucket = b_[b];
        const std::int32_t top = bucket.back();
        bucket.pop_back();
        if (bucket.empty()) bits_[b >> 6] &= ~(1ull << (b & 63));
        --size_;
        return top;
    }

  private:
    std::vector<std::vector<std::int32_t>>& b_;
    std::vector<std::uint64_t>& bits_;
    std::size_t mask_ = 0;
    std::size_t size_ = 0;
    std::uint64_t current_ = 0;
};

namespace detail {
// Bit (dr + 1) * 3 + (dc + 1) of a 3 x 3 mask.
constexpr unsigned mask_bit(int dr, int dc) { return 1u << ((dr + 1) * 3 + (dc + 1)); }

// For each 3 x 3 mask of free cells: the directions of the motion model a
// move may take under the rule (bit d for motion_model[d]).
struct MoveTable {
    std::array<std::uint8_t, 512> allowed{};
    std::array<std::uint8_t, 512> in_grid{};  // how many of the directions' cells are in the grid
};
inline MoveTable make_move_table(DiagonalRule rule) {
    MoveTable t;
    const int directions = direction_count(rule);
    for (unsigned m = 0; m < 512; ++m) {
        unsigned allowed = 0, count = 0;
        for (int d = 0; d < directions; ++d) {
            const auto [dr, dc] = motion_model[d];
            const unsigned dest = mask_bit(dr, dc);
            unsigned need = dest;
            if (rule == DiagonalRule::no_corner_cut && dr != 0 && dc != 0) need |= mask_bit(dr, 0) | mask_bit(0, dc);
            if ((m & need) == need) allowed |= 1u << d;
            if (m & dest) ++count;
        }
        t.allowed[m] = static_cast<std::uint8_t>(allowed);
        t.in_grid[m] = static_cast<std::uint8_t>(count);
    }
    return t;
}
inline const MoveTable& move_table(DiagonalRule rule) {
    static const MoveTable tables[3] = {make_move_table(DiagonalRule::no_corner_cut),
                                        make_move_table(DiagonalRule::allow), make_move_table(DiagonalRule::never)};
    return tables[static_cast<int>(rule)];
}
}  // namespace detail

// Cells of a costmap Planner: padded codes and the per-code step costs.
struct CodedCells {
    static constexpr std::uint8_t blocked_from = 253;  // Planner::costmap_blocked_from
    const std::uint8_t* data;  // PaddedCodes::data()
    int stride;                // cols + 2
    int rows, cols;
    const double* table;     // 256 entries: the cost of entering a cell of that code
    const double* diagonal;  // search_sqrt2 times it
    double inverse_stride;   // 1.0 / stride

    std::size_t size() const { return static_cast<std::size_t>(rows + 2) * static_cast<std::size_t>(stride); }
    std::int32_t index(Cell c) const { return (c.row + 1) * stride + c.col + 1; }
    // i / stride by a multiply: (i + 0.5) / stride lies at least 0.5 / stride
    // from an integer, far beyond the rounding of a double at these sizes.
    Cell cell(std::int32_t i) const {
        const int r = static_cast<int>((static_cast<double>(i) + 0.5) * inverse_stride);
        return {r - 1, i - r * stride - 1};
    }
    std::int32_t offset(int dr, int dc) const { return dr * stride + dc; }
    // The 3 x 3 masks of free and in-grid cells around i: each row of three
    // codes read as one 32-bit word (the padding has 4 spare bytes at its
    // end), its bytes >= 253 (blocked) and == 255 (outside) found bytewise.
    void around(std::int32_t i, Cell, unsigned& free, unsigned& inside) const {
        static_assert(blocked_from == 253 && PaddedCodes::outside == 255, "the bytewise tests below");
        const std::uint8_t* p = data + i - 1;
        unsigned blocked = 0, outside = 0;
        for (int k = 0; k < 3; ++k) {
            std::uint32_t w;
            std::memcpy(&w, p + (k - 1) * stride, sizeof w);
            const std::uint32_t low = w & 0x7F7F7F7Fu;
            // High bit of a byte x: x >= 0xFD (x >= 0x80 and its low 7 bits + 3 carry), x == 0xFF.
            blocked |= gather3(((low + 0x03030303u) & w & 0x80808080u) >> 7) << (3 * k);
            outside |= gather3(((low + 0x01010101u) & w & 0x80808080u) >> 7) << (3 * k);
        }
        free = ~blocked & 0x1FFu;
        inside = ~outside & 0x1FFu;
    }
    // Bits 0, 8 and 16 of v as bits 0, 1, 2.
    static unsigned gather3(std::uint32_t v) { return ((v * ((1u << 14) | (1u << 7) | 1u)) >> 14) & 7u; }
    double step(std::int32_t qi, int d) const { return (d < 4 ? table : diagonal)[data[qi]]; }
};

// Cells of a Planner over a float cost array (or of any Grid with GridCosts).
struct FloatCells {
    const Grid* grid;
    GridCosts costs;

    std::size_t size() const { return grid->size(); }
    std::int32_t index(Cell c) const { return grid->index(c); }
    Cell cell(std::int32_t i) const { return grid->cell(i); }
    std::int32_t offset(int dr, int dc) const { return dr * grid->cols() + dc; }
    void around(std::int32_t, Cell c, unsigned& free, unsigned& inside) const {
        free = 0;
        inside = 0;
        int bit = 0;
        for (int dr = -1; dr <= 1; ++dr)
            for (int dc = -1; dc <= 1; ++dc, ++bit) {
                if (!grid->inside(c.row + dr, c.col + dc)) continue;
                inside |= 1u << bit;
                if (!grid->blocked(c.row + dr, c.col + dc)) free |= 1u << bit;
            }
    }
    double step(std::int32_t qi, int d) const {
        const Cell q = grid->cell(qi);
        const double cost = costs.at(q.row, q.col);
        return d < 4 ? cost : search_sqrt2 * cost;  // as move_cost: length x cost
    }
};

// Do the keys of f fit the bucket queue over this map? `max_cost`: the
// largest cost of a free cell. Keys stay below 2^62 (each cell is entered at
// most once on a path) and span at most cost_search_max_buckets buckets.
inline bool cost_search_keys_fit(std::size_t cells, int rows, int cols, double max_cost) {
    const double scale = cost_search_astar_key_scale;
    const double bound = (static_cast<double>(cells) + rows + cols) * 1.5 * max_cost * scale;
    return bound < 4.0e18 && (search_sqrt2 * max_cost + 1.5) * scale + 2 <= cost_search_max_buckets;
}

// The path from start to goal_index, descended through the g field: from each
// cell, the first neighbour in motion-model order whose |g| plus the step into
// the cell gives the cell's g exactly.
template <class Cells>
std::vector<Cell> descend_g(const Cells& cells, const double* g, std::int32_t start_index, std::int32_t goal_index,
                            DiagonalRule rule) {
    const auto& moves = detail::move_table(rule);
    const int directions = direction_count(rule);
    std::array<std::int32_t, 8> offsets{};
    for (int d = 0; d < directions; ++d) offsets[d] = cells.offset(motion_model[d].dr, motion_model[d].dc);
    std::vector<std::int32_t> backwards{goal_index};
    std::int32_t q = goal_index;
    while (q != start_index) {
        const double gq = std::fabs(g[q]);
        unsigned free, inside;
        const Cell qc = cells.cell(q);
        cells.around(q, qc, free, inside);
        // p = q - dir(d) reaches q by d: the move's cells are q's neighbours
        // mirrored; mirror the mask (bit k <-> bit 8 - k) so the table applies.
        unsigned mirrored = 0;
        for (int k = 0; k < 9; ++k) mirrored |= ((free >> k) & 1u) << (8 - k);
        unsigned allowed = moves.allowed[mirrored];
        std::int32_t next = -1;
        while (allowed) {
            const int d = __builtin_ctz(allowed);
            allowed &= allowed - 1;
            const std::int32_t p = q - offsets[d];
            if (std::fabs(g[p]) + cells.step(q, d) == gq) {
                next = p;
                break;
            }
        }
        if (next < 0) break;  // cannot happen: every finite g has such a predecessor
        backwards.push_back(next);
        q = next;
    }
    std::vector<Cell> path(backwards.size());
    for (std::size_t k = 0; k < backwards.size(); ++k) path[k] = cells.cell(backwards[backwards.size() - 1 - k]);
    return path;
}

// astar (Informed) or dijkstra over `cells`, heuristic `h`.
template <bool Informed, class Cells, class H>
Result cost_search(const Cells& cells, double max_step, CostSearchBuffers& buffers, Cell start, Cell goal,
                   const Options& options, const H& h, std::chrono::steady_clock::time_point& searched) {
    Result result;
    SearchLimits limits(options);
    buffers.begin(cells.size());
    double* g = buffers.g();

    const DiagonalRule rule = options.diagonal;
    const auto& moves = detail::move_table(rule);
    const int directions = direction_count(rule);
    std::array<std::int32_t, 8> offsets{};
    std::array<int, 8> drs{}, dcs{};
    for (int d = 0; d < directions; ++d) {
        offsets[d] = cells.offset(motion_model[d].dr, motion_model[d].dc);
        drs[d] = motion_model[d].dr;
        dcs[d] = motion_model[d].dc;
    }
    const double scale = Informed ? cost_search_astar_key_scale : 1.0;
    const double h_scale = Informed ? 1.0 - 1.0 / scale : 0.0;
    BucketQueue open(buffers, static_cast<std::size_t>((max_step + (Informed ? 1.5 : 0.0)) * scale) + 2);
    const auto push = [&](std::int32_t i, double gi, Cell q) {
        if constexpr (Informed) {
            open.push(static_cast<std::uint64_t>((gi + h_scale * h(q)) * scale), i);
        } else {
            (void)q;
            open.push(static_cast<std::uint64_t>(gi), i);
        }
        ++result.generated;
    };

    const std::int32_t start_index = cells.index(start), goal_index = cells.index(goal);
    g[start_index] = 0.0;
    buffers.touch(start_index);
    push(start_index, 0.0, start);

    while (!open.empty()) {
        const std::int32_t i = open.pop();
        const double gi = g[i];
        if (std::signbit(gi)) continue;  // closed (a stale entry of a cell expanded before)
        if (i == goal_index) {
            searched = std::chrono::steady_clock::now();
            result.status = Status::found;
            result.waypoints = descend_g(cells, g, start_index, goal_index, rule);
            return result;
        }
        if (limits.reached(result.expanded, result.status)) return result;
        g[i] = -gi;
        ++result.expanded;
        Cell c{};
        if (Informed || options.record_expanded || !std::is_same_v<Cells, CodedCells>) c = cells.cell(i);
        if (options.record_expanded) result.expanded_cells.push_back(c);
        unsigned free, inside;
        cells.around(i, c, free, inside);
        result.checked += moves.in_grid[inside];
        unsigned allowed = moves.allowed[free];
        while (allowed) {
            const int d = __builtin_ctz(allowed);
            allowed &= allowed - 1;
            const std::int32_t qi = i + offsets[d];
            const double gq = gi + cells.step(qi, d);
            if (gq < g[qi]) {
                if (g[qi] == std::numeric_limits<double>::infinity()) buffers.touch(qi);
                g[qi] = gq;
                push(qi, gq, Cell{c.row + drs[d], c.col + dcs[d]});
            }
        }
    }
    searched = std::chrono::steady_clock::now();
    result.status = Status::no_path;
    return result;
}

}  // namespace rmb
