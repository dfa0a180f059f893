// rmb/types.hpp — the vocabulary every planner shares: cells, the diagonal
// rule and other option values, results and the errors a caller can provoke.
// The algorithms, Options and what each planner can do are in registry.hpp,
// which this header brings in at its end.
//
// Conventions (docs/design.md §2 and §5):
//  * A cell is (row, col) in a row-major grid of H rows by W columns.
//  * A path is a list of waypoints, start first and goal last; its cost is
//    always the Euclidean length of the polyline through the waypoints,
//    whatever cost the planner searched with.
//  * expanded = nodes taken from OPEN and expanded (the paper's "number of
//    search cells"); the goal, once taken, ends the search and is not counted.
//    generated = pushes onto OPEN; checked = cells examined by sweeps.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

// Hints for the search loops: a branch rarely taken, a function kept out of
// line so its caller stays small enough to inline, a small one always inlined.
#if defined(__GNUC__) || defined(__clang__)
#define RMB_UNLIKELY(x) __builtin_expect(!!(x), 0)
#define RMB_NOINLINE __attribute__((noinline))
#define RMB_INLINE inline __attribute__((always_inline))
#define RMB_LAMBDA_INLINE __attribute__((always_inline))  // after a lambda's parameter list
#else
#define RMB_UNLIKELY(x) (x)
#define RMB_NOINLINE
#define RMB_INLINE inline
#define RMB_LAMBDA_INLINE
#endif

namespace rmb {

struct Cell {
    int row = 0;
    int col = 0;
    friend bool operator==(Cell a, Cell b) { return a.row == b.row && a.col == b.col; }
    friend bool operator!=(Cell a, Cell b) { return !(a == b); }
};

enum class Heuristic { euclidean, octile };

// How diagonal moves are allowed (one option for every planner):
//  no_corner_cut — a diagonal step needs both orthogonal neighbours free
//                  (the MovingAI convention; default);
//  allow         — only the destination cell is checked (PythonRobotics);
//  never         — 4-connected grid.
enum class DiagonalRule { no_corner_cut, allow, never };

// found, no_path (the goal is unreachable), not_found (strict RMB gave up
// although a path may exist), and the three ends of a bounded search
// (limits.hpp), which return no path: expansion_limit
// (Options::max_expansions), time_limit (Options::time_limit_s), cancelled
// (Options::cancel was set).
enum class Status { found, no_path, not_found, expansion_limit, time_limit, cancelled };

// Which swept cells of RMB's motion block become successors (motion_block.hpp):
//  paper    — the paper's reading (docs/design.md §3): the n-th cell of each
//             sweep, and the goal; what `rmbcore reproduce` runs;
//  openings — beyond the paper: also the last free cell of a sweep stopped
//             early and the cells where a side neighbour opens, so RMB passes
//             doors and corridors without its global fallback.
enum class SuccessorRule { paper, openings };

// The OPEN list of astar and dijkstra (search_state.hpp):
//  heap  — std::priority_queue with the tie rule of OpenEntryLater; what
//          the paper's configurations run (`rmbcore reproduce` pins it);
//  radix — beyond the paper: a radix heap over f, for astar (weight 1) and
//          dijkstra; the same optimal costs, paths of equal cost may differ;
//          over costs, the cost search of cost_search.hpp (docs/design.md §6);
//  indexed — beyond the paper: a binary heap with decrease-key, what
//          auto runs without costs; the heap's order exactly (the same expansions and
//          paths), without its stale entries (docs/design.md §6). Dijkstra
//          on grids of more than indexed_dijkstra_max_cells cells runs the
//          heap instead (the same order, so the same results): its floods
//          re-improve few cells, and there a position write, a cache miss
//          at each sift step, costs more than the stale entries it saves;
//          astar runs it on every grid (bench/results/open_lists.md).
//  auto  — the default: over cell costs, astar (weight 1) and dijkstra run
//          the fastest exact search the Planner has (planner.hpp: jps_cost
//          or the cost search, both optimal; paths of equal cost may differ
//          from the heap's); otherwise, and for the other planners, indexed.
enum class OpenListKind { heap, radix, indexed, automatic };
inline constexpr std::size_t indexed_dijkstra_max_cells = std::size_t{1} << 19;

// Thrown for a start or goal outside the grid.
class OutOfGrid : public std::out_of_range {
  public:
    using std::out_of_range::out_of_range;
};

// Thrown for a start or goal on an obstacle.
class BlockedCell : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

// Thrown for an option out of its range or an unknown name.
class InvalidOption : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

// A number as a message shows it: shortest round-trip form, never 300 digits.
inline std::string number_text(double value) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.17g", value);
    return buffer;
}

namespace detail {
template <class Enum, std::size_t N>
struct NameTable {
    std::array<std::pair<Enum, std::string_view>, N> entries;
    const char* kind;

    constexpr std::string_view name_of(Enum value) const {
        for (const auto& entry : entries)
            if (entry.first == value) return entry.second;
        return {};
    }
    std::string to_string(Enum value) const {
        const std::string_view name = name_of(value);
        if (name.empty()) throw InvalidOption(std::string("unknown ") + kind + " value");
        return std::string(name);
    }
    Enum from_string(std::string_view text) const {
        for (const auto& [e, name] : entries)
            if (name == text) return e;
        std::string allowed;
        for (const auto& entry : entries) {
            if (!allowed.empty()) allowed += ", ";
            allowed += entry.second;
        }
        throw InvalidOption("unknown " + std::string(kind) + " '" + std::string(text) +
                            "'; expected one of: " + allowed);
    }
};

inline constexpr NameTable<Heuristic, 2> heuristic_names{
    {{{Heuristic::euclidean, "euclidean"}, {Heuristic::octile, "octile"}}}, "heuristic"};
inline constexpr NameTable<DiagonalRule, 3> diagonal_names{
    {{{DiagonalRule::no_corner_cut, "no_corner_cut"},
      {DiagonalRule::allow, "allow"},
      {DiagonalRule::never, "never"}}},
    "diagonal rule"};
inline constexpr NameTable<SuccessorRule, 2> successor_names{
    {{{SuccessorRule::paper, "paper"}, {SuccessorRule::openings, "openings"}}}, "successor rule"};
inline constexpr NameTable<OpenListKind, 4> open_list_names{
    {{{OpenListKind::heap, "heap"}, {OpenListKind::radix, "radix"}, {OpenListKind::indexed, "indexed"},
      {OpenListKind::automatic, "auto"}}},
    "open list"};
inline constexpr NameTable<Status, 6> status_names{
    {{{Status::found, "found"},
      {Status::no_path, "no_path"},
      {Status::not_found, "not_found"},
      {Status::expansion_limit, "expansion_limit"},
      {Status::time_limit, "time_limit"},
      {Status::cancelled, "cancelled"}}},
    "status"};
}  // namespace detail

inline std::string to_string(Heuristic h) { return detail::heuristic_names.to_string(h); }
inline std::string to_string(DiagonalRule d) { return detail::diagonal_names.to_string(d); }
inline std::string to_string(Status s) { return detail::status_names.to_string(s); }
inline std::string to_string(SuccessorRule s) { return detail::successor_names.to_string(s); }
inline std::string to_string(OpenListKind k) { return detail::open_list_names.to_string(k); }

template <class Enum>
Enum from_string(std::string_view text);
template <>
inline Heuristic from_string<Heuristic>(std::string_view t) {
    return detail::heuristic_names.from_string(t);
}
template <>
inline DiagonalRule from_string<DiagonalRule>(std::string_view t) {
    return detail::diagonal_names.from_string(t);
}
template <>
inline SuccessorRule from_string<SuccessorRule>(std::string_view t) {
    return detail::successor_names.from_string(t);
}
template <>
inline OpenListKind from_string<OpenListKind>(std::string_view t) {
    return detail::open_list_names.from_string(t);
}
template <>
inline Status from_string<Status>(std::string_view t) {
    return detail::status_names.from_string(t);
}

struct Result {
    Status status = Status::no_path;
    std::vector<Cell> waypoints;  // start first, goal last; empty when none
    std::vector<Cell> expanded_cells;  // in expansion order, when Options::record_expanded
    double cost = 0.0;            // polyline length; +inf when no path
    // The path's cost under the cell costs (each move's length times the cost
    // of the cell it enters); equal to `cost` on a grid without costs. +inf
    // when no path.
    double weighted_cost = 0.0;
    std::int64_t expanded = 0;
    std::int64_t generated = 0;
    std::int64_t checked = 0;
    std::int64_t fallbacks = 0;   // rmb: times the global completeness fallback ran (0 or 1)
    double time_s = 0.0;          // wall time of the search alone (steady_clock)
    // The part of time_s up to the end of the search proper (the goal settled,
    // or no path), path reconstruction and result building excluded: the
    // span a search timer such as warthog's covers.
    double search_time_s = 0.0;

    bool found() const { return status == Status::found; }
    explicit operator bool() const { return found(); }
};

}  // namespace rmb

// Options, Algorithm and the planner registry, built on the names above.
#include "registry.hpp"  // IWYU pragma: export
