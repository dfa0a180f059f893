// rmb/registry.hpp — what each planner is and can do, said once (in the
// manner of OMPL's PlannerSpecs): one row per planner in `planner_specs`
// (name, description, optimality, the diagonal rules and cost handling it
// supports, whether it builds a per-grid table, which options it reads), one
// row per option in `option_specs` (kind, default, bounds), the Options
// struct those describe and `check(options, has_costs)`, which refuses what
// a planner cannot do with the typed errors of types.hpp. The bindings, the
// command line and bench_rmb read these tables instead of keeping their own
// lists; adding a planner is one row here, one enum value and its successor
// policy (docs/design.md §4, "The registry").
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "types.hpp"

namespace rmb {

// The planners, in the order of `planner_specs` (checked below).
enum class Algorithm { astar, dijkstra, bfs, dfs, rmb, jps, jps_plus, jps2, jps2_plus, jps_cost };

// The options of Options, in declaration order; a planner's row says which it reads.
enum class Option {
    algorithm, n, alpha, weight, heuristic, diagonal, complete, successors, record_expanded, max_expansions, time_limit,
    open_list, corridor
};

constexpr unsigned option_bit(Option o) { return 1u << static_cast<unsigned>(o); }
constexpr unsigned diagonal_bit(DiagonalRule d) { return 1u << static_cast<unsigned>(d); }

// The options every planner reads; a planner's row lists the others it reads.
inline constexpr unsigned every_planner_reads = option_bit(Option::algorithm) | option_bit(Option::diagonal) |
                                                option_bit(Option::record_expanded) |
                                                option_bit(Option::max_expansions) | option_bit(Option::time_limit);

// The planners that take open_list 'radix' (the radix heap needs f monotone along the search,
// search_state.hpp; astar only with weight 1, Options::validate).
constexpr bool takes_radix(Algorithm a) { return a == Algorithm::astar || a == Algorithm::dijkstra; }

// What a planner does with per-cell traversal costs (planner.hpp).
//  minimised — searches over them: an optimal planner returns the least weighted cost;
//  ignored   — plans as if there were none (every move costs its length or 1);
//  refused   — raises InvalidOption: the planner needs uniform costs.
enum class CostSupport { minimised, ignored, refused };

namespace detail {
inline constexpr NameTable<CostSupport, 3> cost_support_names{
    {{{CostSupport::minimised, "minimised"}, {CostSupport::ignored, "ignored"}, {CostSupport::refused, "refused"}}},
    "cost support"};
}  // namespace detail
inline std::string to_string(CostSupport c) { return detail::cost_support_names.to_string(c); }

struct PlannerSpec {
    Algorithm algorithm;
    std::string_view name;
    std::string_view description;
    // Returns a shortest path (least weighted cost over cell costs it
    // minimises) whenever one exists, under every diagonal rule it supports,
    // with weight = 1.
    bool optimal;
    unsigned diagonal_rules;  // diagonal_bit of each rule it supports
    CostSupport costs;
    // Builds a table per grid on its first query, which a Planner keeps
    // until `rebind` (jps: the bit-packed grid; jps_plus: the jump table).
    bool per_grid_table;
    // option_bit of each option it reads beyond those every planner reads (every_planner_reads).
    unsigned options;

    constexpr bool supports(DiagonalRule d) const { return (diagonal_rules & diagonal_bit(d)) != 0; }
    constexpr bool uses(Option o) const { return (options & option_bit(o)) != 0; }
};

namespace detail {
inline constexpr unsigned every_diagonal_rule = diagonal_bit(DiagonalRule::no_corner_cut) |
                                                diagonal_bit(DiagonalRule::allow) | diagonal_bit(DiagonalRule::never);
inline constexpr unsigned rmb_options = option_bit(Option::n) | option_bit(Option::alpha) |
                                        option_bit(Option::weight) | option_bit(Option::heuristic) |
                                        option_bit(Option::complete) | option_bit(Option::successors) |
                                        option_bit(Option::corridor);
}  // namespace detail

// The planner registry.
inline constexpr std::array<PlannerSpec, 10> planner_specs{{
    {Algorithm::astar, "astar",
     "conventional A*: 8-neighbour moves, Euclidean (or octile) heuristic; optimal", true,
     detail::every_diagonal_rule, CostSupport::minimised, false,
     option_bit(Option::heuristic) | option_bit(Option::weight) | option_bit(Option::open_list)},
    {Algorithm::dijkstra, "dijkstra", "uniform-cost search (h = 0), step costs 1 and sqrt(2); optimal", true,
     detail::every_diagonal_rule, CostSupport::minimised, false, option_bit(Option::open_list)},
    {Algorithm::bfs, "bfs", "breadth-first search, unit cost per move; fewest moves, not shortest", false,
     detail::every_diagonal_rule, CostSupport::ignored, false, 0},
    {Algorithm::dfs, "dfs", "depth-first search in motion-model order; finds a path, usually a long one", false,
     detail::every_diagonal_rule, CostSupport::ignored, false, 0},
    {Algorithm::rmb, "rmb",
     "robot motion block A* (Kabir et al.): sweeps n cells per direction, adaptive cost alpha; fast, near-optimal",
     false, detail::every_diagonal_rule, CostSupport::minimised, false, detail::rmb_options},
    {Algorithm::jps, "jps",
     "jump point search (Harabor & Grastien): long straight jumps, only jump points enter OPEN; optimal, "
     "diagonal='no_corner_cut' only",
     true, diagonal_bit(DiagonalRule::no_corner_cut), CostSupport::refused, true, option_bit(Option::heuristic)},
    {Algorithm::jps_plus, "jps_plus",
     "JPS+ (Rabin & Sturtevant): jump point search with jump distances precomputed once per grid (16 bytes per "
     "cell); optimal, diagonal='no_corner_cut' only",
     true, diagonal_bit(DiagonalRule::no_corner_cut), CostSupport::refused, true, option_bit(Option::heuristic)},
    {Algorithm::jps2, "jps2",
     "jps with intermediate pruning (Harabor & Grastien 2014): diagonal jumps generate the jump points their "
     "cardinal scans find, not the cells in between; the same costs, fewer expansions; optimal, "
     "diagonal='no_corner_cut' only",
     true, diagonal_bit(DiagonalRule::no_corner_cut), CostSupport::refused, true, option_bit(Option::heuristic)},
    {Algorithm::jps2_plus, "jps2_plus",
     "jps_plus with intermediate pruning (jps2 from the jump table, 16 bytes per cell); the same costs, fewer "
     "expansions; optimal, diagonal='no_corner_cut' only",
     true, diagonal_bit(DiagonalRule::no_corner_cut), CostSupport::refused, true, option_bit(Option::heuristic)},
    {Algorithm::jps_cost, "jps_cost",
     "jump point search over cell costs (jps_cost.hpp): jumps through regions of one cost, expands where the "
     "cost or the free space changes; optimal over costs and costmaps",
     true, detail::every_diagonal_rule, CostSupport::minimised, true, option_bit(Option::heuristic)},
}};

namespace detail {
// Row i of `table` is the one of enum value i (its `key` member), for every row.
template <class Row, std::size_t N, class Key>
constexpr bool in_enum_order(const std::array<Row, N>& table, Key Row::*key) {
    for (std::size_t i = 0; i < N; ++i)
        if (static_cast<std::size_t>(table[i].*key) != i) return false;
    return true;
}
static_assert(in_enum_order(planner_specs, &PlannerSpec::algorithm),
              "planner_specs must list every Algorithm once, in enum order");

constexpr std::array<Algorithm, planner_specs.size()> algorithms_of_specs() {
    std::array<Algorithm, planner_specs.size()> out{};
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = planner_specs[i].algorithm;
    return out;
}
}  // namespace detail

inline constexpr std::array<Algorithm, planner_specs.size()> all_algorithms = detail::algorithms_of_specs();

inline const PlannerSpec& planner_spec(Algorithm a) {
    const auto i = static_cast<std::size_t>(a);
    if (i >= planner_specs.size()) throw InvalidOption("unknown algorithm value " + std::to_string(i));
    return planner_specs[i];
}

inline std::string to_string(Algorithm a) { return std::string(planner_spec(a).name); }
template <>
inline Algorithm from_string<Algorithm>(std::string_view text) {
    for (const auto& spec : planner_specs)
        if (spec.name == text) return spec.algorithm;
    std::string allowed;
    for (const auto& spec : planner_specs) {
        if (!allowed.empty()) allowed += ", ";
        allowed += spec.name;
    }
    throw InvalidOption("unknown algorithm '" + std::string(text) + "'; expected one of: " + allowed);
}

// One line per algorithm, for `rmbcore algorithms` and `bench_rmb --help`.
inline std::string describe(Algorithm a) { return std::string(planner_spec(a).description); }

// The options of every planner. Their defaults are the member initializers
// below; their bounds the static members; `option_specs` describes both.
struct Options {
    static constexpr int min_motion_block_size = 1;
    static constexpr int max_motion_block_size = 1000000;
    static constexpr double min_alpha = 0.0;
    static constexpr double min_weight = 1.0;
    // The largest alpha and weight: beyond it g and f overflow to infinity on
    // large maps and every relaxation would compare equal.
    static constexpr double max_factor = 1e6;
    static constexpr int max_corridor = 1000000;

    Algorithm algorithm = Algorithm::rmb;
    int motion_block_size = 3;   // n of Eq. 1; used by rmb only
    double alpha = 0.007;        // adaptive-cost weight of Eq. 3; used by rmb only
    Heuristic heuristic = Heuristic::euclidean;
    DiagonalRule diagonal = DiagonalRule::no_corner_cut;
    bool complete = true;        // rmb: fall back to short moves so a path is found whenever one exists
    SuccessorRule successors = SuccessorRule::openings;  // rmb: which swept cells are successors
    double weight = 1.0;         // weighted A*: f = g + weight * h (astar, rmb); cost <= weight * optimal for astar
    bool record_expanded = false;  // fill Result::expanded_cells (for plots)
    // astar, dijkstra: the OPEN list (types.hpp, OpenListKind); auto runs the
    // fastest exact search over costs, else indexed, which pops in the heap's
    // order (the same results); `rmbcore reproduce` pins heap.
    OpenListKind open_list = OpenListKind::automatic;
    // rmb (corridor.hpp): r >= 1 follows RMB's search with an optimal one over
    // the cells within r of its path; 0 = RMB alone (the paper's search).
    int corridor = 0;
    // Bounds on one search (limits.hpp); a search stopped by one returns no
    // path with status expansion_limit, time_limit or cancelled.
    std::int64_t max_expansions = 0;  // most nodes expanded; 0 = no bound
    double time_limit_s = 0.0;        // most seconds of search (wall time); 0 = no bound
    // Set (from any thread) to stop the searches planning with these options;
    // read every few thousand expansions. Must outlive those searches.
    const std::atomic<bool>* cancel = nullptr;
    // A second flag with cancel's effect, for a caller that must stop a search
    // without touching the cancel flag it shares with others (the Python
    // binding's Ctrl-C: cpp/_core.cpp). Must outlive the searches too.
    const std::atomic<bool>* interrupt = nullptr;

    // Throws InvalidOption, naming the value, for an option out of its bounds.
    void validate() const {
        if (motion_block_size < min_motion_block_size || motion_block_size > max_motion_block_size)
            throw InvalidOption("motion block size n must be between " + std::to_string(min_motion_block_size) +
                                " and " + std::to_string(max_motion_block_size) + ", got " +
                                std::to_string(motion_block_size));
        if (!(alpha >= min_alpha && alpha <= max_factor))
            throw InvalidOption("alpha must be a number between 0 and 1e6, got " + number_text(alpha));
        if (!(weight >= min_weight && weight <= max_factor))
            throw InvalidOption("weight must be a number between 1 and 1e6, got " + number_text(weight));
        if (corridor < 0 || corridor > max_corridor)
            throw InvalidOption("corridor must be between 0 (off) and " + std::to_string(max_corridor) + ", got " +
                                std::to_string(corridor));
        if (max_expansions < 0)
            throw InvalidOption("max_expansions must be >= 0 (0: no bound), got " + std::to_string(max_expansions));
        if (!(time_limit_s >= 0.0))
            throw InvalidOption("time_limit_s must be a number >= 0 (0: no bound), got " + number_text(time_limit_s));
        // The radix heap needs f monotone along the search (search_state.hpp).
        // (indexed pops in the heap's order: the planners that do not read open_list ignore it.)
        if (open_list == OpenListKind::radix && !takes_radix(algorithm))
            throw InvalidOption("open_list 'radix' is for astar and dijkstra, not " +
                                std::string(planner_specs[static_cast<std::size_t>(algorithm)].name));
        if (open_list == OpenListKind::radix && algorithm == Algorithm::astar && weight != 1.0)
            throw InvalidOption("open_list 'radix' needs monotone f: astar with weight 1, got weight " +
                                number_text(weight));
    }
};

enum class OptionKind { choice, integer, number, flag };

namespace detail {
inline constexpr NameTable<OptionKind, 4> option_kind_names{
    {{{OptionKind::choice, "choice"}, {OptionKind::integer, "integer"}, {OptionKind::number, "number"},
      {OptionKind::flag, "flag"}}},
    "option kind"};
}  // namespace detail
inline std::string to_string(OptionKind k) { return detail::option_kind_names.to_string(k); }

// One option as the bindings and the command line see it (its name is the
// Python keyword). An integer option's default and bounds are the integer_
// fields, a number's the number_ fields (a flag's default is number_default,
// 0 or 1), a choice's default is default_choice and its values `choices()`.
// Bounds are inclusive.
struct OptionSpec {
    Option option;
    std::string_view name;
    OptionKind kind;
    std::int64_t integer_default, integer_min, integer_max;
    double number_default, number_min, number_max;
    std::string_view default_choice;
    std::string_view description;
};

namespace detail {
inline constexpr Options default_options{};

constexpr OptionSpec integer_option(Option o, std::string_view name, std::int64_t value, std::int64_t min,
                                    std::int64_t max, std::string_view description) {
    return {o, name, OptionKind::integer, value, min, max, 0, 0, 0, {}, description};
}
constexpr OptionSpec number_option(Option o, std::string_view name, double value, double min, double max,
                                   std::string_view description) {
    return {o, name, OptionKind::number, 0, 0, 0, value, min, max, {}, description};
}
constexpr OptionSpec flag_option(Option o, std::string_view name, bool value, std::string_view description) {
    return {o, name, OptionKind::flag, 0, 0, 0, value ? 1.0 : 0.0, 0, 1, {}, description};
}
constexpr OptionSpec choice_option(Option o, std::string_view name, std::string_view value,
                                   std::string_view description) {
    return {o, name, OptionKind::choice, 0, 0, 0, 0, 0, 0, value, description};
}
}  // namespace detail

inline constexpr std::array<OptionSpec, 13> option_specs{{
    detail::choice_option(Option::algorithm, "algorithm",
                          planner_specs[static_cast<std::size_t>(detail::default_options.algorithm)].name,
                          "the planner"),
    detail::integer_option(Option::n, "n", detail::default_options.motion_block_size, Options::min_motion_block_size,
                           Options::max_motion_block_size, "motion block size of RMB A* (Eq. 1), in cells"),
    detail::number_option(Option::alpha, "alpha", detail::default_options.alpha, Options::min_alpha,
                          Options::max_factor,
                          "adaptive-cost weight of RMB A* (Eq. 3); 0 gives A* over the motion block"),
    detail::number_option(Option::weight, "weight", detail::default_options.weight, Options::min_weight,
                          Options::max_factor, "heuristic weight of weighted A*: f = g + weight * h"),
    detail::choice_option(Option::heuristic, "heuristic",
                          detail::heuristic_names.name_of(detail::default_options.heuristic),
                          "the distance heuristic"),
    detail::choice_option(Option::diagonal, "diagonal",
                          detail::diagonal_names.name_of(detail::default_options.diagonal),
                          "when a diagonal step is legal"),
    detail::flag_option(Option::complete, "complete", detail::default_options.complete,
                        "RMB A*: fall back to short moves when the motion-block search runs dry, so a path is "
                        "found whenever one exists"),
    detail::choice_option(Option::successors, "successors",
                          detail::successor_names.name_of(detail::default_options.successors),
                          "RMB A*: which swept cells become successors (paper: the paper's reading)"),
    detail::flag_option(Option::record_expanded, "record_expanded", detail::default_options.record_expanded,
                        "also return the expanded cells in expansion order"),
    detail::integer_option(Option::max_expansions, "max_expansions", detail::default_options.max_expansions, 0,
                           std::numeric_limits<std::int64_t>::max(), "most nodes one search expands; 0: no bound"),
    detail::number_option(Option::time_limit, "time_limit", detail::default_options.time_limit_s, 0.0,
                          std::numeric_limits<double>::infinity(), "most seconds one search runs; 0: no bound"),
    detail::choice_option(Option::open_list, "open_list",
                          detail::open_list_names.name_of(detail::default_options.open_list),
                          "astar, dijkstra: the OPEN list (auto: over costs the fastest exact search, jps_cost or the cost search, "
                          "otherwise indexed; heap: the binary heap the paper's configurations run; "
                          "radix: a radix heap, over costs an exact bucket queue, much faster, paths of equal cost "
                          "may differ; indexed: a binary heap with decrease-key, the heap's order without stale entries, "
                          "(dijkstra: on grids of up to 2^19 cells; beyond, the heap, the same results))"),
    detail::integer_option(Option::corridor, "corridor", detail::default_options.corridor, 0, Options::max_corridor,
                           "RMB A*: then an optimal search over the cells within this many of RMB's path (never "
                           "worse than RMB's path); 0: RMB alone"),
}};

static_assert(detail::in_enum_order(option_specs, &OptionSpec::option),
              "option_specs must list every Option once, in enum order");

inline const OptionSpec& option_spec(Option o) { return option_specs.at(static_cast<std::size_t>(o)); }

// The values a choice option takes (empty for the others).
inline std::vector<std::string> choices(Option o) {
    std::vector<std::string> out;
    const auto add = [&](const auto& table) {
        for (const auto& entry : table.entries) out.emplace_back(entry.second);
    };
    switch (o) {
        case Option::algorithm:
            for (const auto& spec : planner_specs) out.emplace_back(spec.name);
            break;
        case Option::heuristic: add(detail::heuristic_names); break;
        case Option::diagonal: add(detail::diagonal_names); break;
        case Option::successors: add(detail::successor_names); break;
        case Option::open_list: add(detail::open_list_names); break;
        default: break;
    }
    return out;
}

// Throws InvalidOption, naming the value, when `spec`'s planner cannot plan
// with the diagonal rule `diagonal` or, when `has_costs`, over cell costs.
inline void require_capable(const PlannerSpec& spec, DiagonalRule diagonal, bool has_costs) {
    if (!spec.supports(diagonal)) {
        std::string rules;
        for (const auto& [rule, name] : detail::diagonal_names.entries)
            if (spec.supports(rule)) rules += (rules.empty() ? "'" : ", '") + std::string(name) + "'";
        const bool one = (spec.diagonal_rules & (spec.diagonal_rules - 1)) == 0;
        throw InvalidOption(std::string(spec.name) + " supports diagonal=" + rules + (one ? " only" : "") +
                            ", got diagonal='" + to_string(diagonal) + "'");
    }
    if (has_costs && spec.costs == CostSupport::refused) {
        std::string minimising;
        for (const auto& other : planner_specs)
            if (other.costs == CostSupport::minimised)
                minimising += (minimising.empty() ? "" : ", ") + std::string(other.name);
        const auto last = minimising.rfind(", ");
        if (last != std::string::npos) minimising.replace(last, 2, " or ");
        throw InvalidOption(std::string(spec.name) + " requires uniform costs; plan with " + minimising +
                            " over a cost grid");
    }
}

// Throws InvalidOption, naming the value, when the options are out of bounds
// or ask their planner for what its row says it cannot do (a diagonal rule it
// does not support, cell costs it refuses). `has_costs`: the grid has cell
// costs. Planner::plan runs this before every search.
inline void check(const Options& options, bool has_costs = false) {
    options.validate();
    require_capable(planner_spec(options.algorithm), options.diagonal, has_costs);
}

}  // namespace rmb
