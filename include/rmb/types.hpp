// rmb/types.hpp — the vocabulary every planner shares: cells, the algorithm
// registry, options, results and the errors a caller can provoke.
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

namespace rmb {

struct Cell {
    int row = 0;
    int col = 0;
    friend bool operator==(Cell a, Cell b) { return a.row == b.row && a.col == b.col; }
    friend bool operator!=(Cell a, Cell b) { return !(a == b); }
};

// The algorithm registry. The bindings, the command line and bench_rmb read
// this list instead of keeping their own.
enum class Algorithm { astar, dijkstra, bfs, dfs, rmb, jps, jps_plus };

inline constexpr std::array<Algorithm, 7> all_algorithms{
    Algorithm::astar, Algorithm::dijkstra, Algorithm::bfs, Algorithm::dfs, Algorithm::rmb, Algorithm::jps,
    Algorithm::jps_plus};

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

    std::string to_string(Enum value) const {
        for (const auto& [e, name] : entries)
            if (e == value) return std::string(name);
        throw InvalidOption(std::string("unknown ") + kind + " value");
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

inline constexpr NameTable<Algorithm, 7> algorithm_names{
    {{{Algorithm::astar, "astar"},
      {Algorithm::dijkstra, "dijkstra"},
      {Algorithm::bfs, "bfs"},
      {Algorithm::dfs, "dfs"},
      {Algorithm::rmb, "rmb"},
      {Algorithm::jps, "jps"},
      {Algorithm::jps_plus, "jps_plus"}}},
    "algorithm"};
inline constexpr NameTable<Heuristic, 2> heuristic_names{
    {{{Heuristic::euclidean, "euclidean"}, {Heuristic::octile, "octile"}}}, "heuristic"};
inline constexpr NameTable<DiagonalRule, 3> diagonal_names{
    {{{DiagonalRule::no_corner_cut, "no_corner_cut"},
      {DiagonalRule::allow, "allow"},
      {DiagonalRule::never, "never"}}},
    "diagonal rule"};
inline constexpr NameTable<SuccessorRule, 2> successor_names{
    {{{SuccessorRule::paper, "paper"}, {SuccessorRule::openings, "openings"}}}, "successor rule"};
inline constexpr NameTable<Status, 6> status_names{
    {{{Status::found, "found"},
      {Status::no_path, "no_path"},
      {Status::not_found, "not_found"},
      {Status::expansion_limit, "expansion_limit"},
      {Status::time_limit, "time_limit"},
      {Status::cancelled, "cancelled"}}},
    "status"};
}  // namespace detail

inline std::string to_string(Algorithm a) { return detail::algorithm_names.to_string(a); }
inline std::string to_string(Heuristic h) { return detail::heuristic_names.to_string(h); }
inline std::string to_string(DiagonalRule d) { return detail::diagonal_names.to_string(d); }
inline std::string to_string(Status s) { return detail::status_names.to_string(s); }
inline std::string to_string(SuccessorRule s) { return detail::successor_names.to_string(s); }

template <class Enum>
Enum from_string(std::string_view text);
template <>
inline Algorithm from_string<Algorithm>(std::string_view t) {
    return detail::algorithm_names.from_string(t);
}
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
inline Status from_string<Status>(std::string_view t) {
    return detail::status_names.from_string(t);
}

// One line per algorithm, for `rmbcore algorithms` and `bench_rmb --help`.
inline std::string describe(Algorithm a) {
    switch (a) {
        case Algorithm::astar:
            return "conventional A*: 8-neighbour moves, Euclidean (or octile) heuristic; optimal";
        case Algorithm::dijkstra:
            return "uniform-cost search (h = 0), step costs 1 and sqrt(2); optimal";
        case Algorithm::bfs:
            return "breadth-first search, unit cost per move; fewest moves, not shortest";
        case Algorithm::dfs:
            return "depth-first search in motion-model order; finds a path, usually a long one";
        case Algorithm::rmb:
            return "robot motion block A* (Kabir et al.): sweeps n cells per direction, "
                   "adaptive cost alpha; fast, near-optimal";
        case Algorithm::jps:
            return "jump point search (Harabor & Grastien): long straight jumps, only jump points "
                   "enter OPEN; optimal, diagonal='no_corner_cut' only";
        case Algorithm::jps_plus:
            return "JPS+ (Rabin & Sturtevant): jump point search with jump distances precomputed once per "
                   "grid (16 bytes per cell); optimal, diagonal='no_corner_cut' only";
    }
    return "";
}

struct Options {
    static constexpr int max_motion_block_size = 1000000;
    static constexpr double max_factor = 1e6;  // the largest alpha and weight
    Algorithm algorithm = Algorithm::rmb;
    int motion_block_size = 3;   // n of Eq. 1; used by rmb only
    double alpha = 0.007;        // adaptive-cost weight of Eq. 3; used by rmb only
    Heuristic heuristic = Heuristic::euclidean;
    DiagonalRule diagonal = DiagonalRule::no_corner_cut;
    bool complete = true;        // rmb: fall back to short moves so a path is found whenever one exists
    SuccessorRule successors = SuccessorRule::openings;  // rmb: which swept cells are successors
    double weight = 1.0;         // weighted A*: f = g + weight * h (astar, rmb); cost <= weight * optimal for astar
    bool record_expanded = false;  // fill Result::expanded_cells (for plots)
    // Bounds on one search (limits.hpp); a search stopped by one returns no
    // path with status expansion_limit, time_limit or cancelled.
    std::int64_t max_expansions = 0;  // most nodes expanded; 0 = no bound
    double time_limit_s = 0.0;        // most seconds of search (wall time); 0 = no bound
    // Set (from any thread) to stop the searches planning with these options;
    // read every few thousand expansions. Must outlive those searches.
    const std::atomic<bool>* cancel = nullptr;

    void validate() const {
        if (motion_block_size < 1 || motion_block_size > max_motion_block_size)
            throw InvalidOption("motion block size n must be between 1 and " +
                                std::to_string(max_motion_block_size) + ", got " +
                                std::to_string(motion_block_size));
        // Beyond max_factor, g and f overflow to infinity on large maps and
        // every relaxation would compare equal: refuse instead of answering wrongly.
        if (!(alpha >= 0.0 && alpha <= max_factor))
            throw InvalidOption("alpha must be a number between 0 and 1e6, got " + number_text(alpha));
        if (!(weight >= 1.0 && weight <= max_factor))
            throw InvalidOption("weight must be a number between 1 and 1e6, got " + number_text(weight));
        if (max_expansions < 0)
            throw InvalidOption("max_expansions must be >= 0 (0: no bound), got " + std::to_string(max_expansions));
        if (!(time_limit_s >= 0.0))
            throw InvalidOption("time_limit_s must be a number >= 0 (0: no bound), got " + number_text(time_limit_s));
    }
};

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

    bool found() const { return status == Status::found; }
    explicit operator bool() const { return found(); }
};

}  // namespace rmb
