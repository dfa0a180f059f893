// rmb/jps_plus.hpp — JPS+ (Rabin & Sturtevant, "Pathfinding Architecture
// Optimizations", Game AI Pro, 2013; Harabor & Grastien, "Improving Jump Point
// Search", ICAPS 2014): the jumps of JPS (jps.hpp) precomputed once per grid,
// so a jump at query time is a table look-up instead of a scan.
//
// The table holds, for every free cell and each of the 8 directions of the
// motion model, one signed distance d:
//  * d > 0: the first jump point in that direction is d steps away;
//  * d <= 0: there is none; -d steps are free before an obstacle or the edge.
// A cardinal jump point is a cell with a forced neighbour (jps.hpp); a diagonal
// one is a cell from which a cardinal jump along either component finds a
// jump point. The table knows no goal, and the jumps need not: as online
// (OnlineJumps in jps.hpp), the goal is found by goal_in_view before any jump
// of an expansion, and when it is not in view no jump of that expansion can
// reach it. The successors are then exactly those of online JPS, so JPS+
// finds the same paths with the same expansions (only `checked` differs: it
// counts table look-ups).
//
// Memory: 8 x 2 bytes = 16 bytes per cell (grids of at most 32,767 rows and
// columns). Building it takes two passes over the grid (bench/README.md,
// "warthog" section, has the build times: a few milliseconds for a 512 x 512
// map). A Planner builds it on the first jps_plus query and keeps it until
// `rebind`; a one-off `plan()` builds it every time.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "grid.hpp"
#include "jps.hpp"
#include "workspace.hpp"

namespace rmb {

class JumpTable {
  public:
    static constexpr int max_side = 32767;

    explicit JumpTable(const Grid& grid) : rows_(grid.rows()), cols_(grid.cols()) {
        if (rows_ > max_side || cols_ > max_side)
            throw InvalidOption("jps_plus supports grids of at most " + std::to_string(max_side) +
                                " rows and columns, got shape (" + std::to_string(rows_) + ", " +
                                std::to_string(cols_) + ")");
        const auto t0 = std::chrono::steady_clock::now();
        build(grid);
        build_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }

    // Signed distance from cell `index` in direction `d` (motion-model order).
    int distance(std::int32_t index, int d) const { return distances_[static_cast<std::size_t>(index)][d]; }
    // A hint that cell `index`'s distances are needed soon.
    void prefetch(std::int32_t index) const {
#if defined(__GNUC__) || defined(__clang__)
        __builtin_prefetch(&distances_[static_cast<std::size_t>(index)]);
#else
        (void)index;
#endif
    }
    int rows() const { return rows_; }
    int cols() const { return cols_; }
    double build_seconds() const { return build_seconds_; }
    static constexpr std::size_t bytes_per_cell() { return sizeof(Distances); }

    // motion_model index of (dr, dc).
    static constexpr int direction_index(int dr, int dc) {
        if (dc == 0) return dr > 0 ? 0 : 2;
        if (dr == 0) return dc > 0 ? 1 : 3;
        return dr < 0 ? (dc < 0 ? 4 : 5) : (dc < 0 ? 6 : 7);
    }

  private:
    using Distances = std::array<std::int16_t, 8>;

    // Two passes over the rows: bottom-up for the directions that look at the
    // row below (south, south-west, south-east) with east and west, whose
    // scans stay in the row; then top-down for those that look at the row
    // above. A cell's value needs only its neighbour's in the same direction
    // (and, diagonally, the neighbour's cardinal values, done by then).
    void build(const Grid& grid) {
        distances_.assign(grid.size(), Distances{});
        // Free cells, with a blocked border: no bounds tests below.
        const int width = cols_ + 2;
        std::vector<std::uint8_t> open(static_cast<std::size_t>(rows_ + 2) * static_cast<std::size_t>(width), 0);
        for (int r = 0; r < rows_; ++r) {
            const std::uint8_t* row = grid.row_data(r);
            for (int c = 0; c < cols_; ++c) open[static_cast<std::size_t>(r + 1) * width + c + 1] = row[c] == 0;
        }
        const auto free = [&](int r, int c) { return open[static_cast<std::size_t>(r + 1) * width + c + 1] != 0; };
        const auto at = [&](int r, int c) -> Distances& {
            return distances_[static_cast<std::size_t>(r) * static_cast<std::size_t>(cols_) + c];
        };
        // The value at (r, c) in direction d = (dr, dc), from the next cell's.
        const auto cardinal = [&](int r, int c, int d) {
            const auto [dr, dc] = motion_model[d];
            const int nr = r + dr, nc = c + dc;
            if (!free(nr, nc)) return 0;
            if (a_side_opens(free, nr, nc, dr, dc)) return 1;  // a forced neighbour at the next cell
            const int next = at(nr, nc)[d];
            return next > 0 ? next + 1 : next - 1;
        };
        const auto diagonal = [&](int r, int c, int d) {
            const auto [dr, dc] = motion_model[d];
            if (!free(r + dr, c) || !free(r, c + dc) || !free(r + dr, c + dc)) return 0;
            const Distances& next = at(r + dr, c + dc);
            if (next[direction_index(dr, 0)] > 0 || next[direction_index(0, dc)] > 0) return 1;
            return next[d] > 0 ? next[d] + 1 : next[d] - 1;
        };
        const auto set = [&](int r, int c, int d, int value) { at(r, c)[d] = static_cast<std::int16_t>(value); };
        const int south = 0, east = 1, north = 2, west = 3, north_west = 4, north_east = 5, south_west = 6,
                  south_east = 7;
        for (int r = rows_ - 1; r >= 0; --r) {
            for (int c = cols_ - 1; c >= 0; --c)
                if (free(r, c)) set(r, c, east, cardinal(r, c, east));
            for (int c = 0; c < cols_; ++c)
                if (free(r, c)) set(r, c, west, cardinal(r, c, west));
            for (int c = 0; c < cols_; ++c) {
                if (!free(r, c)) continue;
                set(r, c, south, cardinal(r, c, south));
                set(r, c, south_west, diagonal(r, c, south_west));
                set(r, c, south_east, diagonal(r, c, south_east));
            }
        }
        for (int r = 0; r < rows_; ++r)
            for (int c = 0; c < cols_; ++c) {
                if (!free(r, c)) continue;
                set(r, c, north, cardinal(r, c, north));
                set(r, c, north_west, diagonal(r, c, north_west));
                set(r, c, north_east, diagonal(r, c, north_east));
            }
    }

    int rows_;
    int cols_;
    std::vector<Distances> distances_;
    double build_seconds_ = 0.0;
};

// The jumps of jump_point_search answered from a JumpTable.
class TableJumps {
  public:
    TableJumps(const Grid& grid, const JumpTable& table, Cell goal) : grid_(grid), table_(table), goal_(goal) {}

    // A jump point found: its distances are read when it is expanded.
    void prefetch(std::int32_t index) const { table_.prefetch(index); }

    // side_opens (grid.hpp) at the free cell (r, c), reached by the cardinal
    // step (dr, dc), from the cell's own table entry instead of the grid: a
    // distance is 0 exactly where the first step of its direction is not
    // free, so (r + sr, c + sc) is free when the (sr, sc) distance is not 0;
    // the cell behind, (r - dr, c - dc), is free (the step came from it), so
    // then the diagonal (sr - dr, sc - dc) is 0 exactly where its cell is
    // blocked.
    template <int dr, int dc, int sr, int sc>
    bool side_opens(int r, int c) const {
        constexpr int side = JumpTable::direction_index(sr, sc), back = JumpTable::direction_index(sr - dr, sc - dc);
        const std::int32_t i = grid_.index(r, c);
        return table_.distance(i, side) != 0 && table_.distance(i, back) == 0;
    }

    template <int dr, int dc>
    Cell cardinal(int r, int c, std::int64_t& checked) const {
        return cardinal(r, c, dr, dc, JumpTable::direction_index(dr, dc), checked);
    }
    // The same with d = JumpTable::direction_index(dr, dc).
    Cell cardinal(int r, int c, int dr, int dc, int d, std::int64_t& checked) const {
        ++checked;
        const int value = table_.distance(grid_.index(r, c), d);
        return value > 0 ? Cell{r + dr * value, c + dc * value} : jps_detail::no_cell;
    }

    template <int dr, int dc>
    Cell diagonal(int r, int c, std::int64_t& checked) const {
        return diagonal(r, c, dr, dc, JumpTable::direction_index(dr, dc), checked);
    }
    // The same with d = JumpTable::direction_index(dr, dc).
    Cell diagonal(int r, int c, int dr, int dc, int d, std::int64_t& checked) const {
        ++checked;
        const int value = table_.distance(grid_.index(r, c), d);
        return value > 0 ? Cell{r + dr * value, c + dc * value} : jps_detail::no_cell;
    }

    // The diagonal of jps2 (OnlineJumps::diagonal_pruned) from the table: on
    // from stop to stop (the table's intermediate jump points), the two
    // cardinal jumps from each.
    // (The three table directions are looked up once per ray.)
    template <int dr, int dc, class Visit>
    void diagonal_pruned(int r, int c, std::int64_t& checked, Visit&& visit) const {
        constexpr int along = JumpTable::direction_index(dr, dc), vertical = JumpTable::direction_index(dr, 0),
                      horizontal = JumpTable::direction_index(0, dc);
        for (;;) {
            const Cell x = diagonal(r, c, dr, dc, along, checked);
            if (x.row < 0) return;
            Cell q = cardinal(x.row, x.col, dr, 0, vertical, checked);
            if (q.row >= 0 && visit(q, x)) return;
            q = cardinal(x.row, x.col, 0, dc, horizontal, checked);
            if (q.row >= 0 && visit(q, x)) return;
            r = x.row;
            c = x.col;
        }
    }

    // Is the octile path from (r, c) to the goal, its diagonal run first,
    // free? Sets `elbow` to the cell where it turns. Walks from jump point to
    // jump point along each run.
    bool goal_in_view(int r, int c, Cell& elbow, std::int64_t& checked) const {
        const int sr = sign(goal_.row - r), sc = sign(goal_.col - c);
        const int k = std::min(std::abs(goal_.row - r), std::abs(goal_.col - c));
        if (!run_free(r, c, sr, sc, k, checked)) return false;
        r += sr * k;
        c += sc * k;
        elbow = {r, c};
        return r == goal_.row ? run_free(r, c, 0, sc, std::abs(goal_.col - c), checked)
                              : run_free(r, c, sr, 0, std::abs(goal_.row - r), checked);
    }

  private:
    // Are `steps` moves from (r, c) in direction (dr, dc) free?
    bool run_free(int r, int c, int dr, int dc, int steps, std::int64_t& checked) const {
        const int d = JumpTable::direction_index(dr, dc);
        while (steps > 0) {
            ++checked;
            const int value = table_.distance(grid_.index(r, c), d);
            if (steps <= (value > 0 ? value : -value)) return true;
            if (value <= 0) return false;
            r += dr * value;  // on to the jump point, which is free
            c += dc * value;
            steps -= value;
        }
        return true;
    }

    const Grid& grid_;
    const JumpTable& table_;
    Cell goal_;
};

// JPS+ with the table of `grid` (JumpTable(grid)).
inline Result jps_plus_search(const Grid& grid, Workspace& ws, const JumpTable& table, Cell start, Cell goal,
                              const Options& options) {
    require_capable(planner_spec(Algorithm::jps_plus), options.diagonal, false);
    return jump_point_search(grid, ws, TableJumps(grid, table, goal), start, goal, options);
}

// JPS+ with intermediate pruning (jps2+): the successors of jps2, the jumps
// from the table of `grid`.
inline Result jps2_plus_search(const Grid& grid, Workspace& ws, const JumpTable& table, Cell start, Cell goal,
                               const Options& options) {
    require_capable(planner_spec(Algorithm::jps2_plus), options.diagonal, false);
    return jump_point_search<true>(grid, ws, TableJumps(grid, table, goal), start, goal, options);
}

}  // namespace rmb
