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
// jump point. The table knows no goal: at query time a jump also stops where
// the goal lies on its ray (cardinal), or where it reaches the goal's row or
// column with the goal in plain sight along the cardinal ray from there
// (diagonal). The successors are then exactly those of online JPS, so JPS+
// finds the same paths with the same expansions (only `checked` differs: it
// counts table look-ups).
//
// Memory: 8 x 2 bytes = 16 bytes per cell (grids of at most 32,767 rows and
// columns). Building it is two passes over the grid per direction: about
// 1-3 ms on a 512 x 512 map. A Planner builds it on the first jps_plus query
// and keeps it until `rebind`; one-off `plan()` calls build it every time.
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
        distances_.assign(grid.size(), Distances{});
        for (int d = 0; d < 4; ++d) build_cardinal(grid, d);
        for (int d = 4; d < 8; ++d) build_diagonal(grid, d);
        build_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }

    // Signed distance from cell `index` in direction `d` (motion-model order).
    int distance(std::int32_t index, int d) const { return distances_[static_cast<std::size_t>(index)][d]; }
    int rows() const { return rows_; }
    int cols() const { return cols_; }
    double build_seconds() const { return build_seconds_; }
    static constexpr std::size_t bytes_per_cell() { return sizeof(Distances); }

    // motion_model index of (dr, dc).
    static int direction_index(int dr, int dc) {
        if (dc == 0) return dr > 0 ? 0 : 2;
        if (dr == 0) return dc > 0 ? 1 : 3;
        return dr < 0 ? (dc < 0 ? 4 : 5) : (dc < 0 ? 6 : 7);
    }

  private:
    using Distances = std::array<std::int16_t, 8>;

    // Cells in the order that visits q + dir before q: rows against dr,
    // columns against dc.
    template <class Visit>
    void against(int dr, int dc, Visit&& visit) const {
        for (int k = 0; k < rows_; ++k) {
            const int r = dr > 0 ? rows_ - 1 - k : k;
            for (int m = 0; m < cols_; ++m) visit(r, dc > 0 ? cols_ - 1 - m : m);
        }
    }

    void build_cardinal(const Grid& grid, int d) {
        const auto [dr, dc] = motion_model[d];
        const int sr = dc != 0 ? 1 : 0, sc = dr != 0 ? 1 : 0;  // a side of the ray
        against(dr, dc, [&](int r, int c) {
            if (grid.blocked(r, c)) return;
            const int nr = r + dr, nc = c + dc;
            int value = 0;
            if (grid.free(nr, nc)) {
                // Forced at the next cell: a side cell is free, the one beside it behind is blocked.
                const bool forced = (grid.free(nr + sr, nc + sc) && !grid.free(r + sr, c + sc)) ||
                                    (grid.free(nr - sr, nc - sc) && !grid.free(r - sr, c - sc));
                const int next = distances_[static_cast<std::size_t>(grid.index(nr, nc))][d];
                value = forced ? 1 : (next > 0 ? next + 1 : next - 1);
            }
            distances_[static_cast<std::size_t>(grid.index(r, c))][d] = static_cast<std::int16_t>(value);
        });
    }

    void build_diagonal(const Grid& grid, int d) {
        const auto [dr, dc] = motion_model[d];
        const int vertical = direction_index(dr, 0), horizontal = direction_index(0, dc);
        against(dr, dc, [&](int r, int c) {
            if (grid.blocked(r, c)) return;
            int value = 0;
            if (grid.step_allowed(r, c, dr, dc, DiagonalRule::no_corner_cut)) {
                const Distances& next = distances_[static_cast<std::size_t>(grid.index(r + dr, c + dc))];
                value = next[vertical] > 0 || next[horizontal] > 0 ? 1 : (next[d] > 0 ? next[d] + 1 : next[d] - 1);
            }
            distances_[static_cast<std::size_t>(grid.index(r, c))][d] = static_cast<std::int16_t>(value);
        });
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

    bool free(int r, int c) const { return grid_.free(r, c); }

    Cell cardinal(int r, int c, int dr, int dc, std::int64_t& checked) const {
        ++checked;
        const int value = table_.distance(grid_.index(r, c), JumpTable::direction_index(dr, dc));
        // The goal on this ray, ahead: its distance, else 0.
        const int to_goal = dr == 0 ? (goal_.row == r ? (goal_.col - c) * dc : 0)
                                    : (goal_.col == c ? (goal_.row - r) * dr : 0);
        if (to_goal > 0 && to_goal <= (value > 0 ? value : -value)) return goal_;
        return value > 0 ? Cell{r + dr * value, c + dc * value} : jps_detail::no_cell;
    }

    Cell diagonal(int r, int c, int dr, int dc, std::int64_t& checked) const {
        ++checked;
        const int value = table_.distance(grid_.index(r, c), JumpTable::direction_index(dr, dc));
        const int reach = value > 0 ? value : -value;
        // The first stop: the table's jump point, or where the goal comes into view.
        int stop = value > 0 ? value : reach + 1;
        const int to_row = (goal_.row - r) * dr, to_col = (goal_.col - c) * dc;
        if (to_row >= 1 && to_row < stop && sees_goal(r + dr * to_row, c + dc * to_row, 0, dc, checked))
            stop = to_row;
        if (to_col >= 1 && to_col < stop && sees_goal(r + dr * to_col, c + dc * to_col, dr, 0, checked))
            stop = to_col;
        return stop <= reach ? Cell{r + dr * stop, c + dc * stop} : jps_detail::no_cell;
    }

    // Is the octile path from (r, c) to the goal, its diagonal run first,
    // free? Sets `elbow` to the cell where it turns. Walks from jump point to
    // jump point along each run.
    bool goal_in_view(int r, int c, Cell& elbow, std::int64_t& checked) const {
        const int sr = jps_detail::sign(goal_.row - r), sc = jps_detail::sign(goal_.col - c);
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

    // From (r, c), on the goal's row or column: is the goal (r, c) itself, or
    // ahead in direction (dr, dc) with every cell up to it free?
    bool sees_goal(int r, int c, int dr, int dc, std::int64_t& checked) const {
        const int ahead = dr == 0 ? (goal_.col - c) * dc : (goal_.row - r) * dr;
        if (ahead == 0) return true;
        if (ahead < 0) return false;
        ++checked;
        const int value = table_.distance(grid_.index(r, c), JumpTable::direction_index(dr, dc));
        return ahead <= (value > 0 ? value : -value);
    }

    const Grid& grid_;
    const JumpTable& table_;
    Cell goal_;
};

// JPS+ with the table of `grid` (JumpTable(grid)).
inline Result jps_plus_search(const Grid& grid, Workspace& ws, const JumpTable& table, Cell start, Cell goal,
                              const Options& options) {
    jps_detail::require_no_corner_cut("jps_plus", options);
    return jump_point_search(grid, ws, TableJumps(grid, table, goal), start, goal, options);
}

}  // namespace rmb
