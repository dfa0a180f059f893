// rmb/workspace.hpp — the buffers a search needs, owned once per Planner and
// reused query after query, and the pieces every planner ends with: path
// reconstruction and the reachability check behind `no_path`.
#pragma once

#include <chrono>
#include <cstdint>
#include <vector>

#include "cost_search.hpp"
#include "grid.hpp"
#include "search_state.hpp"
#include "types.hpp"

namespace rmb {

// A cell index's (row, column), as Grid::cell, by a multiply instead of a
// division (Lemire, Kaser and Kurz, "Faster remainder by direct computation",
// 2019: exact for every 32-bit index and divisor): the search engine asks it
// once per expansion, and a division is tens of cycles. A Workspace keeps one
// for the width of its searches' grid (one division when the width changes).
class CellOfIndex {
  public:
    CellOfIndex() = default;
    explicit CellOfIndex(const Grid& grid) : cols_(static_cast<std::uint32_t>(grid.cols())) {
#if defined(__SIZEOF_INT128__)
        magic_ = cols_ > 1 ? ~std::uint64_t{0} / cols_ + 1 : 0;  // 0: one column, the row is the index
#endif
    }
    Cell operator()(std::int32_t i) const {
        const auto n = static_cast<std::uint32_t>(i);
#if defined(__SIZEOF_INT128__)
        __extension__ typedef unsigned __int128 Wide;
        const auto q = magic_ ? static_cast<std::uint32_t>((static_cast<Wide>(magic_) * n) >> 64) : n;
#else
        const std::uint32_t q = n / cols_;
#endif
        return {static_cast<int>(q), static_cast<int>(n - q * cols_)};
    }

    std::uint32_t cols() const { return cols_; }

  private:
    std::uint32_t cols_ = 1;
    std::uint64_t magic_ = 0;
};

struct Workspace {
    SearchState state;
    OpenList open;
    QuadOpenList quad_open;                     // the JPS family's OPEN (jps.hpp)
    RadixOpenList radix_open;                   // for Options::open_list = radix
    CostSearchBuffers cost;                     // astar / dijkstra over costs, radix (cost_search.hpp)
    IndexedOpenList indexed_open;               // for Options::open_list = indexed
    std::vector<std::int32_t> expanded_nodes;  // closed list, in expansion order
    std::vector<std::int32_t> frontier;        // FIFO / LIFO for bfs, dfs and the flood fill
    // RMB's corridor search (corridor.hpp): a byte grid of the planner's shape,
    // corridor_outside everywhere but the current corridor's cells, and those cells.
    static constexpr std::uint8_t corridor_outside = 255;
    std::vector<std::uint8_t> corridor;
    std::vector<std::int32_t> corridor_cells;
    // When the last search itself ended (the goal settled or the frontier
    // dry), before its path was reconstructed: the end of Result::search_time_s.
    std::chrono::steady_clock::time_point searched{};
    CellOfIndex cell_of;  // for the width of the last search's grid (best_first_search)

    void mark_searched() { searched = std::chrono::steady_clock::now(); }

    // Bytes held now by the buffers that grow with the searches: the search
    // state, the cost search's g field, the indexed OPEN list's positions and
    // heap, the corridor grid.
    std::size_t allocated_bytes() const {
        return state.allocated_bytes() + cost.allocated_bytes() + indexed_open.allocated_bytes() +
               corridor.capacity() + corridor_cells.capacity() * sizeof(std::int32_t);
    }
    // Frees them (a Planner can shed the memory of a long query); the next
    // search allocates what it touches again.
    void release() {
        state.release();
        cost.release();
        indexed_open.release();
        corridor = {};
        corridor_cells = {};
    }

    void prepare(const Grid& grid) {
        state.resize(grid.size());
        indexed_open.resize(grid.size());
    }
};

// Waypoints from start to `goal_index` through the parent links of the
// current search.
inline std::vector<Cell> reconstruct(const Grid& grid, const SearchState& state, std::int32_t goal_index) {
    std::size_t length = 0;
    for (std::int32_t i = goal_index; i != SearchState::no_parent; i = state.parent(i)) ++length;
    std::vector<Cell> path(length);  // one allocation, filled from the goal back
    for (std::int32_t i = goal_index; i != SearchState::no_parent; i = state.parent(i)) path[--length] = grid.cell(i);
    return path;
}

// Is `goal` reachable from `start` by single moves under the diagonal rule?
// Starts a new generation of `ws.state`: call it only once a search is over.
inline bool reachable(const Grid& grid, Workspace& ws, Cell start, Cell goal, DiagonalRule rule) {
    auto& state = ws.state;
    auto& stack = ws.frontier;
    state.begin();
    stack.clear();
    const std::int32_t goal_index = grid.index(goal);
    state.set(grid.index(start), 0.0, SearchState::no_parent);
    stack.push_back(grid.index(start));
    const int directions = direction_count(rule);
    while (!stack.empty()) {
        const std::int32_t i = stack.back();
        stack.pop_back();
        if (i == goal_index) return true;
        const Cell c = grid.cell(i);
        for (int d = 0; d < directions; ++d) {
            const auto [dr, dc] = motion_model[d];
            if (!grid.step_allowed(c.row, c.col, dr, dc, rule)) continue;
            const std::int32_t j = grid.index(c.row + dr, c.col + dc);
            if (state.seen(j)) continue;
            state.set(j, 0.0, i);
            stack.push_back(j);
        }
    }
    return false;
}

}  // namespace rmb
