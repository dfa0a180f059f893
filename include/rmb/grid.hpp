// rmb/grid.hpp — the grid model every planner shares (docs/design.md §2):
// a row-major view over std::uint8_t cells (non-zero = obstacle), the
// 8-neighbourhood in the paper's motion-model order (Eq. 1), the diagonal
// rule, straight-segment traversal (supercover line) and polyline cost.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "bits.hpp"
#include "types.hpp"

namespace rmb {

using GridMatrix = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
// A read-only view over caller memory; any row stride, unit column stride.
using GridView = Eigen::Ref<const GridMatrix, 0, Eigen::OuterStride<>>;

inline constexpr double sqrt2 = 1.41421356237309504880;
// The length of a diagonal step as the searches count it: sqrt 2 rounded to
// float precision. Its multiples and sums with whole numbers stay exact in
// double (24 + 29 bits < 53), so paths of equal length get bit-equal g and f
// and ties are decided by the tie-break rule, not by rounding noise. A path's
// reported cost is still its exact Euclidean length (polyline_cost).
inline constexpr double search_sqrt2 = static_cast<double>(1.41421356237309504880f);

// The motion model of Eq. 1, in the paper's order, as (d_row, d_col):
// four cardinal moves, then four diagonal ones.
struct Direction {
    int dr;
    int dc;
};
inline constexpr std::array<Direction, 8> motion_model{{
    {+1, 0}, {0, +1}, {-1, 0}, {0, -1}, {-1, -1}, {-1, +1}, {+1, -1}, {+1, +1}}};

inline int direction_count(DiagonalRule rule) { return rule == DiagonalRule::never ? 4 : 8; }

inline double euclidean(Cell a, Cell b) {
    const double dr = a.row - b.row, dc = a.col - b.col;
    return std::sqrt(dr * dr + dc * dc);
}

// Octile distance in search units (diagonal = search_sqrt2): exact, so it
// ties exactly with g along octile-optimal paths.
inline double octile(Cell a, Cell b) {
    const int dr = std::abs(a.row - b.row), dc = std::abs(a.col - b.col);
    const int lo = dr < dc ? dr : dc, hi = dr < dc ? dc : dr;
    return search_sqrt2 * lo + (hi - lo);
}

inline double heuristic_distance(Heuristic h, Cell a, Cell b) {
    return h == Heuristic::octile ? octile(a, b) : euclidean(a, b);
}

inline double polyline_cost(const std::vector<Cell>& waypoints) {
    double cost = 0.0;
    for (std::size_t i = 1; i < waypoints.size(); ++i) cost += euclidean(waypoints[i - 1], waypoints[i]);
    return cost;
}

inline std::string cell_text(Cell c) {
    return "(" + std::to_string(c.row) + ", " + std::to_string(c.col) + ")";
}

// Flat-index access to a grid view; the hot loops of every planner go through it.
//
// Sizes: flat indices are 32-bit, so a grid has at most 2^31 - 1 cells. The
// shape is checked in 64 bits before anything is narrowed: a side of 2^32 + 5
// is refused, never read as 5.
class Grid {
  public:
    static constexpr std::int64_t max_cells = std::numeric_limits<std::int32_t>::max();

    // A cell is blocked when its byte is >= `blocked_from`: 1 for an
    // occupancy grid (non-zero = obstacle); 253 for a grid of nav2 costmap
    // codes (planner.hpp), whose free cells hold their cost code 0..252.
    explicit Grid(const GridView& view, std::uint8_t blocked_from = 1)
        : data_(view.data()), rows_(checked_side(view.rows(), view.cols())), cols_(static_cast<int>(view.cols())),
          stride_(static_cast<std::ptrdiff_t>(view.outerStride())), blocked_from_(blocked_from) {}

    int rows() const { return rows_; }
    int cols() const { return cols_; }
    std::size_t size() const { return static_cast<std::size_t>(rows_) * static_cast<std::size_t>(cols_); }
    bool inside(int r, int c) const {
        return static_cast<unsigned>(r) < static_cast<unsigned>(rows_) &&
               static_cast<unsigned>(c) < static_cast<unsigned>(cols_);
    }
    bool inside(Cell c) const { return inside(c.row, c.col); }
    bool blocked(int r, int c) const { return blocked_code(data_[r * stride_ + c]); }
    bool blocked_code(std::uint8_t v) const { return v >= blocked_from_; }
    std::uint8_t blocked_from() const { return blocked_from_; }
    // The cells of row r (0 <= r < rows()), contiguous; for scans along a row or column.
    const std::uint8_t* row_data(int r) const { return data_ + r * stride_; }
    std::ptrdiff_t stride() const { return stride_; }
    // Inside and free.
    bool free(int r, int c) const { return inside(r, c) && !blocked(r, c); }
    bool free(Cell c) const { return free(c.row, c.col); }
    std::int32_t index(Cell c) const { return static_cast<std::int32_t>(c.row) * cols_ + c.col; }
    std::int32_t index(int r, int c) const { return static_cast<std::int32_t>(r) * cols_ + c; }
    Cell cell(std::int32_t i) const { return {i / cols_, i % cols_}; }

    // May a single move go from `from` (free) to from + (dr, dc)? dr, dc in {-1, 0, 1}.
    bool step_allowed(int r, int c, int dr, int dc, DiagonalRule rule) const {
        const int nr = r + dr, nc = c + dc;
        if (!free(nr, nc)) return false;
        if (dr != 0 && dc != 0) {
            if (rule == DiagonalRule::never) return false;
            if (rule == DiagonalRule::no_corner_cut && (!free(r + dr, c) || !free(r, c + dc))) return false;
        }
        return true;
    }

    // Throws OutOfGrid / BlockedCell naming the cell; `what` is "start" or "goal".
    void require_free(Cell c, const char* what) const {
        if (!inside(c))
            throw OutOfGrid(std::string(what) + " " + cell_text(c) + " is outside the grid of shape (" +
                            std::to_string(rows_) + ", " + std::to_string(cols_) + ")");
        if (blocked(c.row, c.col)) throw BlockedCell(std::string(what) + " " + cell_text(c) + " is an obstacle");
    }

  private:
    // Throws InvalidOption for an empty grid or one with more cells than a
    // 32-bit index can name; returns the row count.
    static int checked_side(std::int64_t rows, std::int64_t cols) {
        const std::string shape = "(" + std::to_string(rows) + ", " + std::to_string(cols) + ")";
        if (rows <= 0 || cols <= 0) throw InvalidOption("the grid is empty: shape " + shape);
        if (rows > max_cells || cols > max_cells || rows * cols > max_cells) {
            const unsigned long long cells =
                static_cast<unsigned long long>(rows) * static_cast<unsigned long long>(cols);
            // 16 bytes of search state per cell a search touches (search_state.hpp).
            throw InvalidOption("the grid of shape " + shape + " has " + std::to_string(cells) +
                                " cells; at most 2^31 - 1 = " + std::to_string(max_cells) +
                                " are supported (a search over all of it would need " +
                                std::to_string((cells * 16 + (1ull << 30) - 1) >> 30) +
                                " GiB of search state); split the map or plan on a coarser grid");
        }
        return static_cast<int>(rows);
    }

    const std::uint8_t* data_;
    int rows_;
    int cols_;
    std::ptrdiff_t stride_;
    std::uint8_t blocked_from_;
};

// The sign of v: -1, 0 or +1 (the unit step from one cell towards another, per axis).
constexpr int sign(int v) { return (v > 0) - (v < 0); }

// The forced-neighbour test of jump point search under no corner cutting
// (Harabor & Grastien, AAAI 2011, adapted as jps.hpp describes), which RMB's
// openings rule uses as well: at the cell (r, c), reached by the cardinal
// step (dr, dc), the side (sr, sc) opens when the cell beside (r, c) on that
// side is free and the one beside the cell behind (r - dr, c - dc) is not —
// a path from behind reaches the side cell only through (r, c).
// `free(r, c)` is the caller's test of a cell (outside the grid: blocked).
template <class Free>
bool side_opens(const Free& free, int r, int c, int dr, int dc, int sr, int sc) {
    return free(r + sr, c + sc) && !free(r - dr + sr, c - dc + sc);
}
// Either side of the cardinal step opens at (r, c).
template <class Free>
bool a_side_opens(const Free& free, int r, int c, int dr, int dc) {
    const int sr = dc != 0 ? 1 : 0, sc = dr != 0 ? 1 : 0;  // perpendicular unit steps
    return side_opens(free, r, c, dr, dc, sr, sc) || side_opens(free, r, c, dr, dc, -sr, -sc);
}

// Per-cell traversal costs (docs/design.md §6). A move's search cost is its
// length (1, or search_sqrt2 for a diagonal) times the cost of the cell it
// enters; costs are >= 1, so the distance heuristics stay admissible.
// UniformCosts is the occupancy-only case and compiles to no load at all.
struct UniformCosts {
    static constexpr bool uniform = true;
    double at(int, int) const { return 1.0; }
};
struct GridCosts {
    static constexpr bool uniform = false;
    const float* data = nullptr;
    std::ptrdiff_t stride = 0;  // in floats
    double at(int r, int c) const { return data[r * stride + c]; }
};

// Costs of a grid of nav2 costmap codes (planner.hpp): the grid's own byte
// is the free cell's code, and a 256-entry table gives its cost, so a cell's
// blocked bit and cost are one load. `table` holds each code's float cost
// (as a float cost array would), `diagonal` search_sqrt2 times it.
struct CodeCosts {
    static constexpr bool uniform = false;
    const std::uint8_t* data = nullptr;
    std::ptrdiff_t stride = 0;
    const double* table = nullptr;     // 256 entries
    const double* diagonal = nullptr;  // 256 entries
    double at(int r, int c) const { return table[data[r * stride + c]]; }
};

// A planner's cell costs: none (uniform), a float array, or costmap codes.
struct CellCosts {
    GridCosts floats{};
    CodeCosts codes{};
    CellCosts() = default;
    CellCosts(const GridCosts& f) : floats(f) {}  // NOLINT: a float cost array is cell costs
    CellCosts(const CodeCosts& c) : codes(c) {}   // NOLINT: and so are costmap codes
    bool any() const { return floats.data != nullptr || codes.data != nullptr; }
    double at(int r, int c) const { return codes.data ? codes.at(r, c) : floats.data ? floats.at(r, c) : 1.0; }
};

// The cost of the move (dr, dc) into cell (r, c) under `costs`.
template <class Costs>
double move_cost(const Costs& costs, int r, int c, int dr, int dc) {
    const double length = dr != 0 && dc != 0 ? search_sqrt2 : 1.0;
    if constexpr (Costs::uniform) {
        return length;
    } else {
        return length * costs.at(r, c);
    }
}

// Walks the cells a straight segment between two cell centres passes through,
// in order, as a chain of moves: a cardinal step each time the segment crosses
// a cell edge, a diagonal step where it passes exactly through a cell corner.
// `visit(Cell prev, Cell next, int dr, int dc)` returns false to stop; the walk
// returns false if it was stopped. The first cell is `a` and is not visited.
template <class Visit>
bool walk_segment(Cell a, Cell b, Visit&& visit) {
    const int n_rows = std::abs(b.row - a.row), n_cols = std::abs(b.col - a.col);
    const int sr = b.row > a.row ? 1 : -1, sc = b.col > a.col ? 1 : -1;
    int ir = 0, ic = 0;
    Cell cur = a;
    while (ir < n_rows || ic < n_cols) {
        // The next row boundary is crossed at t = (1 + 2 ir) / (2 n_rows), the
        // next column boundary at t = (1 + 2 ic) / (2 n_cols): compare exactly.
        const std::int64_t t_row = static_cast<std::int64_t>(1 + 2 * ir) * n_cols;
        const std::int64_t t_col = static_cast<std::int64_t>(1 + 2 * ic) * n_rows;
        int dr = 0, dc = 0;
        if (ir < n_rows && (ic >= n_cols || t_row <= t_col)) dr = sr;
        if (ic < n_cols && (ir >= n_rows || t_col <= t_row)) dc = sc;
        const Cell next{cur.row + dr, cur.col + dc};
        if (!visit(cur, next, dr, dc)) return false;
        ir += dr != 0;
        ic += dc != 0;
        cur = next;
    }
    return true;
}

// The weighted cost a result reports for a path of waypoints (Result::weighted_cost):
// over costs, the sum over its single moves of length x the cost of the cell
// entered; without costs, its polyline length.
inline double reported_weighted_cost(const std::vector<Cell>& waypoints, const CellCosts& costs) {
    if (!costs.any()) return polyline_cost(waypoints);
    double total = 0.0;
    for (std::size_t i = 1; i < waypoints.size(); ++i)
        walk_segment(waypoints[i - 1], waypoints[i], [&](Cell, Cell next, int dr, int dc) {
            total += (dr != 0 && dc != 0 ? sqrt2 : 1.0) * costs.at(next.row, next.col);
            return true;
        });
    return total;
}

// Is the straight segment a -> b collision-free under the diagonal rule?
// Adds the cells it examines to `checked`.
inline bool segment_free(const Grid& grid, Cell a, Cell b, DiagonalRule rule, std::int64_t& checked) {
    return walk_segment(a, b, [&](Cell prev, Cell, int dr, int dc) {
        ++checked;
        return grid.step_allowed(prev.row, prev.col, dr, dc, rule);
    });
}

inline bool segment_free(const Grid& grid, Cell a, Cell b, DiagonalRule rule) {
    std::int64_t checked = 0;
    return segment_free(grid, a, b, rule, checked);
}

// Every cell a waypoint path traverses, start and goal included, as a chain of
// single moves.
inline std::vector<Cell> densify(const std::vector<Cell>& waypoints) {
    std::vector<Cell> cells;
    if (waypoints.empty()) return cells;
    cells.push_back(waypoints.front());
    for (std::size_t i = 1; i < waypoints.size(); ++i)
        walk_segment(waypoints[i - 1], waypoints[i], [&](Cell, Cell next, int, int) {
            cells.push_back(next);
            return true;
        });
    return cells;
}

}  // namespace rmb
