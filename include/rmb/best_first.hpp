// rmb/best_first.hpp — the one best-first search loop every informed planner
// runs: OPEN, search state, the stopping rule and path reconstruction, written
// once. What differs between planners — which cells are successors of an
// expanded node and what a move costs — is a *successor policy* the loop is
// templated on (the design of warthog's unidirectional_search), so A* pays for
// no sweep, goal capture or fallback branch of RMB's, and a new successor rule
// or cell costs plug in at one place.
//
// A successor policy provides (the engine owns OPEN and the search state; a
// policy generates successors and reads the state, it never writes it):
//   double h(Cell q) const
//       the heuristic term of f = g + h;
//   template <class Relax> bool expand(const Expansion& node, Relax& relax, Result& result)
//       relax the successors of the node being expanded (counting the cells
//       it examines in result.checked); true ends the search with the goal,
//       settled;
//   template <class Refill> bool exhausted(Refill& refill, Result& result)
//       OPEN ran dry: add nodes to it through `refill` and return true to go
//       on (RMB's openings phase and completeness fallback), or false;
//   void finish(std::vector<Cell>& waypoints)
//       adjust the found path (RMB's goal-capture elbow, JPS's goal turn);
//   Status unreached(Workspace& ws)
//       the status when OPEN stays dry (after the search; it may use the
//       workspace's buffers, e.g. for a flood fill);
//   static constexpr bool keeps_closed_list
//       record the expanded nodes, in order, for `Refill::expanded_nodes`;
//   static constexpr bool holds_pushes (optional, false when absent)
//       hold an expansion's pushes onto OPEN back until the search goes on
//       (DeferredPushes): worth it where the goal is taken from OPEN right
//       after the expansion that reached it (the neighbour policy of A*); a
//       policy that settles the goal itself (JPS) ends the search in that
//       expansion, with few pushes before it.
// `Relax` is relax(index, cell, g, tag = 0) -> bool: pushes the cell with that
// g (and a one-bit tag the policy reads back when it expands the cell), the
// node being expanded as its parent, when it improves on the cell's g and
// the cell is not closed. `Refill` is below.
//
// Bounds (limits.hpp): before each expansion the loop checks the options'
// max_expansions, time_limit_s and cancel flag, one integer compare per
// expansion; a search stopped by one returns no path.
//
// Order of OPEN: least f, then greatest g, then least cell index (search_state.hpp).
// Counting (types.hpp): expanded = nodes taken from OPEN and expanded, the goal
// excluded; generated = pushes onto OPEN, the start included.
#pragma once

#include <cstdint>
#include <type_traits>
#include <utility>
#include <vector>

#include "grid.hpp"
#include "limits.hpp"
#include "workspace.hpp"

namespace rmb {

template <class Open>
Open& open_list_of(Workspace& ws) {
    if constexpr (std::is_same_v<Open, RadixOpenList>) {
        return ws.radix_open;
    } else if constexpr (std::is_same_v<Open, IndexedOpenList>) {
        return ws.indexed_open;
    } else if constexpr (std::is_same_v<Open, QuadOpenList>) {
        return ws.quad_open;
    } else {
        return ws.open;
    }
}

// The node being expanded, as a policy sees it.
struct Expansion {
    std::int32_t index;
    Cell cell;
    double g;
    double f;
    unsigned tag;          // the tag the node was relaxed with
    std::int32_t parent;   // SearchState::no_parent for the start
};

// What a policy may do when OPEN runs dry (Successors::exhausted): read the
// nodes expanded so far and have the engine push nodes onto OPEN. Every push
// is counted in Result::generated. OPEN is empty when a policy refills it,
// so a radix heap starts afresh there (its keys need not exceed the last popped).
template <class Successors, class Open = OpenList>
class Refill {
  public:
    Refill(Workspace& ws, Result& result, const Successors& successors)
        : ws_(ws), result_(result), successors_(successors) {}

    // The nodes expanded so far, in expansion order (when the policy keeps_closed_list).
    const std::vector<std::int32_t>& expanded_nodes() const { return ws_.expanded_nodes; }
    double g(std::int32_t i) const { return ws_.state.g(i); }
    std::int32_t parent(std::int32_t i) const { return ws_.state.parent(i); }

    // Pushes cell q (index qi) with g, parent and tag when g improves on the
    // cell's and the cell is not closed, as relax does; true if pushed.
    bool push(std::int32_t qi, Cell q, double g, std::int32_t parent, unsigned tag) {
        if (!ws_.state.improves(qi, g)) return false;
        ws_.state.set(qi, g, parent, tag);
        open().push(g + successors_.h(q), g, qi);
        ++result_.generated;
        return true;
    }
    // Reopens the expanded node i and pushes it again with its g.
    void reopen(std::int32_t i, Cell cell) {
        ws_.state.reopen(i);
        const double g = ws_.state.g(i);
        open().push(g + successors_.h(cell), g, i);
        ++result_.generated;
    }

  private:
    Open& open() {
        Open& o = open_list_of<Open>(ws_);
        if (o.empty()) o.clear();
        return o;
    }
    Workspace& ws_;
    Result& result_;
    const Successors& successors_;
};

// The pushes onto OPEN of one expansion, held back in order until the search
// goes on. They are all no earlier than the node the engine keeps beside
// OPEN (`next` in best_first_search), so OPEN's next node does not depend on
// them, and flushed before any other operation on OPEN, so the heap sees its
// operations in the order of the relaxations.
template <class Open>
class DeferredPushes {
  public:
    explicit DeferredPushes(Open& open) : open_(open) {}
    RMB_INLINE void add(const OpenEntry& e) {
        if (RMB_UNLIKELY(count_ == capacity)) flush_full();
        entries_[count_++] = e;
    }
    void flush() {
        for (int k = 0; k < count_; ++k) open_.push(entries_[k]);
        count_ = 0;
    }

  private:
    RMB_NOINLINE void flush_full() { flush(); }

    static constexpr int capacity = 8;
    Open& open_;
    int count_ = 0;
    OpenEntry entries_[capacity];  // not zeroed: only the first count_ are read
};

template <class Successors, class = void>
struct holds_pushes : std::false_type {};
template <class Successors>
struct holds_pushes<Successors, std::void_t<decltype(Successors::holds_pushes)>>
    : std::bool_constant<Successors::holds_pushes> {};

// OPEN is `Open`: OpenList (the binary heap, the default), QuadOpenList (a
// 4-ary heap in the same order, the JPS family's: jps.hpp),
// RadixOpenList (Options::open_list = radix for astar and dijkstra, whose f
// is monotone; RMB's first search with a corridor, corridor.hpp) or
// IndexedOpenList (Options::open_list = indexed; astar and dijkstra): there a
// cell reached again with a smaller g moves up in OPEN instead of being
// pushed again, so no stale entry is ever popped, and the nodes come out in
// OpenList's order, so the results are the same. Result::generated counts
// the relaxations that improved a cell's g (pushes, and decreases in
// IndexedOpenList). IndexedOpenList is for policies that never refill OPEN.
template <class Successors, class Open = OpenList>
Result best_first_search(const Grid& grid, Workspace& ws, Cell start, Cell goal, const Options& options,
                         Successors& successors) {
    constexpr bool indexed = std::is_same_v<Open, IndexedOpenList>;
    constexpr bool hold = holds_pushes<Successors>::value;
    static_assert(!indexed || !Successors::keeps_closed_list,
                  "the indexed OPEN list is for policies that never refill OPEN");
    Result result;  // every return below returns it: built in the caller's place (no move)
    SearchLimits limits(options);
    auto& state = ws.state;
    Open& open = open_list_of<Open>(ws);
    state.begin();
    open.clear();
    if constexpr (Successors::keeps_closed_list) ws.expanded_nodes.clear();

    const std::int32_t goal_index = grid.index(goal);
    if (ws.cell_of.cols() != static_cast<std::uint32_t>(grid.cols())) ws.cell_of = CellOfIndex(grid);
    const CellOfIndex& cell_of = ws.cell_of;
    // The loop's moving parts, together: the relax step below refers to them
    // through one reference, not one each.
    struct Frontier {
        OpenEntry expanding, next;
        std::int32_t current;
        bool has_next;
    } f{{}, {}, grid.index(start), false};
    // The successor that would be OPEN's next top, kept beside OPEN instead of
    // pushed and popped at once. An entry no later than the node being
    // expanded (the least in OPEN when popped) is no later than anything in
    // OPEN, so taking the best such successor next is exactly what OPEN would
    // do: on an open map most expansions save a push and a pop. (With
    // IndexedOpenList a cell decreased in OPEN since may come before it.)
    static constexpr OpenEntryLater later{};
    // The pushes of the expansion under way wait, in order, until the search
    // goes on (DeferredPushes): when the node taken next is the goal (the
    // last expansion of every search that finds a path, the only one of a
    // short query) the search ends without them.
    DeferredPushes<Open> deferred(open);  // unused (and not built) unless `hold`
    const auto relax = [&](std::int32_t qi, Cell q, double g, unsigned tag = 0) RMB_LAMBDA_INLINE {
        if (!state.improves(qi, g)) return false;
        [[maybe_unused]] const bool queued = indexed && state.seen(qi);  // seen and not closed: in OPEN
        state.set(qi, g, f.current, tag);
        const OpenEntry e = Open::entry(g + successors.h(q), g, qi);
        ++result.generated;
        if constexpr (indexed) {
            if (queued) {
                if constexpr (hold) deferred.flush();
                open.decrease(e);
                return true;
            }
        }
        if (f.has_next ? later(f.next, e) : !later(e, f.expanding)) {
            if (f.has_next) {
                if constexpr (hold) {
                    deferred.add(f.next);
                } else {
                    open.push(f.next);
                }
            }
            f.next = e;
            f.has_next = true;
        } else {
            if constexpr (hold) {
                deferred.add(e);
            } else {
                open.push(e);
            }
        }
        return true;
    };
    const auto found = [&]() {
        ws.mark_searched();
        result.status = Status::found;
        result.waypoints = reconstruct(grid, state, goal_index);
        successors.finish(result.waypoints);
    };

    // The start waits beside OPEN, as the next node to expand (OPEN is empty):
    // no push and pop for it.
    state.set(f.current, 0.0, SearchState::no_parent);
    f.next = Open::entry(successors.h(start), 0.0, f.current);
    f.has_next = true;
    ++result.generated;

    for (;;) {
        bool next_first = f.has_next;
        if constexpr (indexed) next_first = f.has_next && (open.empty() || !later(f.next, open.top()));
        if (next_first) {
            f.expanding = f.next;
            f.has_next = false;
            if constexpr (hold) {
                if (f.expanding.index != goal_index) deferred.flush();  // the goal next: the search ends here
            }
        } else {
            if constexpr (hold) deferred.flush();
            if constexpr (indexed) {
                if (f.has_next) {
                    open.push(f.next);
                    f.has_next = false;
                }
            }
            if (open.empty()) {
                if constexpr (!indexed) {
                    Refill<Successors, Open> refill(ws, result, successors);
                    if (successors.exhausted(refill, result)) continue;
                }
                break;
            }
            f.expanding = open.pop();
        }
        const OpenEntry& entry = f.expanding;
        // A stale entry (its cell since reached with a smaller g) has a larger
        // f than the cell's current entry, so it pops after the cell is closed.
        if constexpr (!indexed) {
            if (state.closed(entry.index)) continue;
        }
        if (entry.index == goal_index) {
            found();
            return result;
        }
        if (limits.reached(result.expanded, result.status)) return result;
        f.current = entry.index;
        const SearchState::Closed closed = state.close_seen(f.current);
        if constexpr (Successors::keeps_closed_list) ws.expanded_nodes.push_back(f.current);
        ++result.expanded;
        Expansion node{f.current, cell_of(f.current), closed.g, entry.f, closed.tag, closed.parent};
        if (options.record_expanded) result.expanded_cells.push_back(node.cell);
        if (successors.expand(node, relax, result)) {
            found();
            return result;
        }
    }
    result.status = successors.unreached(ws);
    ws.mark_searched();
    return result;
}

// Heuristic terms f - g, each scaled by the weight of weighted A*.
struct ZeroHeuristic {
    double operator()(Cell) const { return 0.0; }
};
struct EuclideanHeuristic {
    Cell goal;
    double weight;
    double operator()(Cell q) const { return weight * euclidean(q, goal); }
};
struct OctileHeuristic {
    Cell goal;
    double weight;
    double operator()(Cell q) const { return weight * octile(q, goal); }
};

// Calls `run(heuristic)` with the heuristic functor the options ask for,
// scaled by `weight`, so the search loop is compiled once per heuristic with
// no branch in it. (Dijkstra uses ZeroHeuristic directly.)
template <class Run>
RMB_INLINE Result with_heuristic(const Options& options, Cell goal, double weight, Run&& run) {
    if (options.heuristic == Heuristic::octile) return run(OctileHeuristic{goal, weight});
    return run(EuclideanHeuristic{goal, weight});
}

}  // namespace rmb
