// C++ tests of the header-only core, for users of `#include <rmb/astar.hpp>`
// (ctest; CMakeLists.txt builds them with -DRMB_BUILD_TESTS=ON).
//
//   rmb_tests GROUP [MOVINGAI_DIR]
//
// GROUP is one of: hand_drawn, registry, errors, movingai. Each check that
// fails prints its file, line and values; the program exits 1 if any did,
// 77 (ctest's "skipped") when the movingai group has no maps to read.
//
// The oracles are independent of the planners: path lengths worked out by
// hand, a plain Dijkstra over the move graph written here, and the optimal
// lengths of the MovingAI scenario files.
#include <rmb/astar.hpp>
#include <rmb/movingai.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <queue>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

int failures = 0;
int checks = 0;

#define CHECK(condition, detail)                                                                      \
    do {                                                                                              \
        ++checks;                                                                                     \
        if (!(condition)) {                                                                           \
            ++failures;                                                                               \
            std::ostringstream out_;                                                                  \
            out_ << detail;                                                                           \
            std::cerr << __FILE__ << ":" << __LINE__ << ": FAILED " #condition ": " << out_.str() << "\n"; \
        }                                                                                             \
    } while (0)

// Does `run` throw an E whose message contains `needle`?
template <class E>
bool throws_with(const std::function<void()>& run, const std::string& needle, std::string& message) {
    try {
        run();
    } catch (const E& e) {
        message = e.what();
        return message.find(needle) != std::string::npos;
    } catch (const std::exception& e) {
        message = std::string("another exception: ") + e.what();
        return false;
    }
    message = "nothing thrown";
    return false;
}

constexpr double sqrt2 = 1.4142135623730951;
constexpr double inf = std::numeric_limits<double>::infinity();

rmb::GridMatrix grid_of(const std::vector<std::string>& rows) {
    rmb::GridMatrix g(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows[0].size()));
    for (std::size_t r = 0; r < rows.size(); ++r)
        for (std::size_t c = 0; c < rows[r].size(); ++c)
            g(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = rows[r][c] == '#';
    return g;
}

// The oracle: Dijkstra over the grid's move graph under `rule`, a move
// costing its length times the cost of the cell entered (1 without costs).
double oracle_length(const rmb::GridMatrix& g, rmb::Cell s, rmb::Cell t, rmb::DiagonalRule rule,
                     const rmb::CostMatrix* costs = nullptr) {
    const int rows = static_cast<int>(g.rows()), cols = static_cast<int>(g.cols());
    const auto blocked = [&](int r, int c) { return r < 0 || c < 0 || r >= rows || c >= cols || g(r, c) != 0; };
    std::vector<double> dist(static_cast<std::size_t>(rows) * cols, inf);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    dist[static_cast<std::size_t>(s.row * cols + s.col)] = 0.0;
    open.push({0.0, s.row * cols + s.col});
    while (!open.empty()) {
        const auto [d, i] = open.top();
        open.pop();
        if (d > dist[static_cast<std::size_t>(i)]) continue;
        const int r = i / cols, c = i % cols;
        if (r == t.row && c == t.col) return d;
        for (int dr = -1; dr <= 1; ++dr)
            for (int dc = -1; dc <= 1; ++dc) {
                if ((dr == 0 && dc == 0) || blocked(r + dr, c + dc)) continue;
                const bool diagonal = dr != 0 && dc != 0;
                if (diagonal && rule == rmb::DiagonalRule::never) continue;
                if (diagonal && rule == rmb::DiagonalRule::no_corner_cut && (blocked(r + dr, c) || blocked(r, c + dc)))
                    continue;
                const double step = (diagonal ? sqrt2 : 1.0) * (costs ? (*costs)(r + dr, c + dc) : 1.0);
                const int j = (r + dr) * cols + c + dc;
                if (d + step < dist[static_cast<std::size_t>(j)]) {
                    dist[static_cast<std::size_t>(j)] = d + step;
                    open.push({d + step, j});
                }
            }
    }
    return inf;
}

bool close(double a, double b, double tolerance = 1e-6) {
    if (std::isinf(a) || std::isinf(b)) return a == b;
    return std::abs(a - b) <= tolerance * std::max(1.0, std::abs(b));
}

rmb::Options options_for(rmb::Algorithm a, rmb::DiagonalRule rule) {
    rmb::Options o;
    o.algorithm = a;
    o.diagonal = rule;
    return o;
}

const std::array<rmb::DiagonalRule, 3> every_rule{rmb::DiagonalRule::no_corner_cut, rmb::DiagonalRule::allow,
                                                  rmb::DiagonalRule::never};

// ---------------------------------------------------------------- hand-drawn grids

struct HandDrawn {
    const char* name;
    std::vector<std::string> rows;
    rmb::Cell start, goal;
    double no_corner_cut, allow, never;  // the shortest length under each rule, worked out by hand
};

void test_hand_drawn() {
    const std::vector<HandDrawn> cases{
        {"open 5x7", {".......", ".......", ".......", ".......", "......."}, {0, 0}, {4, 6},
         4 * sqrt2 + 2, 4 * sqrt2 + 2, 10},
        {"wall with gaps above and below", {".......", "...#...", "...#...", "...#...", "......."}, {2, 0}, {2, 6},
         4 * sqrt2 + 2, 4 * sqrt2 + 2, 10},
        // The only way through is a diagonal between two blocked corners.
        {"diagonal squeeze", {".#", "#."}, {0, 0}, {1, 1}, inf, sqrt2, inf},
        // A U-shaped trap open to the left: the goal is behind its back wall. Without corner
        // cutting the way out runs (2,0), (1,0), (0,0), along row 0 to (0,5), then down to the
        // goal; cutting corners it turns at (0,1) and (0,4) instead.
        {"bug trap",
         {"........", ".####...", "....#...", ".S..#.G.", "....#...", ".####...", "........"},
         {3, 1}, {3, 6}, 2 * sqrt2 + 9, 4 * sqrt2 + 5, 13},
        {"walled off", {"..#..", "..#..", "..#.."}, {1, 0}, {1, 4}, inf, inf, inf},
        {"start is goal", {"..", ".."}, {1, 1}, {1, 1}, 0, 0, 0},
    };
    for (const auto& k : cases) {
        const rmb::GridMatrix g = grid_of(k.rows);
        const std::array<double, 3> expected{k.no_corner_cut, k.allow, k.never};
        for (std::size_t i = 0; i < every_rule.size(); ++i) {
            const auto rule = every_rule[i];
            // The oracle agrees with the hand-worked length (so both are right).
            const double oracle = oracle_length(g, k.start, k.goal, rule);
            CHECK(close(oracle, expected[i]), k.name << " " << rmb::to_string(rule) << ": oracle " << oracle
                                                     << ", by hand " << expected[i]);
            rmb::Planner planner(g);
            for (const auto& spec : rmb::planner_specs) {
                if (!spec.supports(rule)) continue;
                const rmb::Result r = planner.plan(k.start, k.goal, options_for(spec.algorithm, rule));
                const std::string label = std::string(k.name) + " " + std::string(spec.name) + " " + rmb::to_string(rule);
                CHECK(r.found() == std::isfinite(expected[i]), label << ": status " << rmb::to_string(r.status));
                if (!r.found()) continue;
                CHECK(r.waypoints.front() == k.start && r.waypoints.back() == k.goal, label << ": ends");
                if (spec.optimal)
                    CHECK(close(r.cost, expected[i]), label << ": cost " << r.cost << ", shortest " << expected[i]);
                else
                    CHECK(r.cost >= expected[i] - 1e-9, label << ": cost " << r.cost << " below the shortest "
                                                             << expected[i]);
                // Every move of the path is legal under the rule.
                const auto cells = rmb::densify(r.waypoints);
                for (std::size_t j = 1; j < cells.size(); ++j) {
                    const int dr = cells[j].row - cells[j - 1].row, dc = cells[j].col - cells[j - 1].col;
                    CHECK(rmb::Grid(g).step_allowed(cells[j - 1].row, cells[j - 1].col, dr, dc, rule),
                          label << ": illegal move at step " << j);
                }
            }
        }
    }
}

// ---------------------------------------------------------------- the registry

rmb::GridMatrix random_grid(std::mt19937& rng, int rows, int cols, double density) {
    std::bernoulli_distribution blocked(density);
    rmb::GridMatrix g(rows, cols);
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) g(r, c) = blocked(rng);
    return g;
}

rmb::Cell random_free(std::mt19937& rng, const rmb::GridMatrix& g) {
    std::uniform_int_distribution<int> row(0, static_cast<int>(g.rows()) - 1), col(0, static_cast<int>(g.cols()) - 1);
    for (;;) {
        const rmb::Cell c{row(rng), col(rng)};
        if (!g(c.row, c.col)) return c;
    }
}

void test_registry() {
    // The table and the enum agree, names round-trip, and every row's claims are consistent.
    CHECK(rmb::planner_specs.size() == rmb::all_algorithms.size(), "rows " << rmb::planner_specs.size());
    for (const auto& spec : rmb::planner_specs) {
        CHECK(rmb::from_string<rmb::Algorithm>(spec.name) == spec.algorithm, spec.name);
        CHECK(rmb::to_string(spec.algorithm) == spec.name, spec.name);
        CHECK(rmb::describe(spec.algorithm) == spec.description, spec.name);
        CHECK(spec.diagonal_rules != 0, spec.name << " supports no diagonal rule");
    }
    for (const auto& option : rmb::option_specs)
        if (option.kind == rmb::OptionKind::integer)
            CHECK(option.integer_min <= option.integer_default && option.integer_default <= option.integer_max,
                  option.name);
        else if (option.kind == rmb::OptionKind::number)
            CHECK(option.number_min <= option.number_default && option.number_default <= option.number_max,
                  option.name);
        else if (option.kind == rmb::OptionKind::choice)
            CHECK(!rmb::choices(option.option).empty(), option.name);

    // Every planner plans under each rule it supports and refuses the others;
    // optimal planners match the oracle, the others are never shorter; costs
    // are minimised, ignored or refused as the row says.
    std::mt19937 rng(15);
    std::uniform_real_distribution<float> cost(1.0f, 6.0f);
    for (int trial = 0; trial < 30; ++trial) {
        const rmb::GridMatrix g = random_grid(rng, 17 + trial % 5, 23 + trial % 7, 0.3);
        rmb::CostMatrix costs(g.rows(), g.cols());
        for (Eigen::Index r = 0; r < g.rows(); ++r)
            for (Eigen::Index c = 0; c < g.cols(); ++c) costs(r, c) = cost(rng);
        const rmb::Cell s = random_free(rng, g), t = random_free(rng, g);
        rmb::Planner plain(g), weighted(g, costs);
        for (const auto rule : every_rule) {
            const double best = oracle_length(g, s, t, rule);
            const double best_weighted = oracle_length(g, s, t, rule, &costs);
            for (const auto& spec : rmb::planner_specs) {
                const rmb::Options options = options_for(spec.algorithm, rule);
                const std::string label = std::string(spec.name) + " " + rmb::to_string(rule) + " trial " +
                                          std::to_string(trial);
                std::string message;
                if (!spec.supports(rule)) {
                    CHECK(throws_with<rmb::InvalidOption>([&] { plain.plan(s, t, options); },
                                                          "got diagonal='" + rmb::to_string(rule) + "'", message),
                          label << ": " << message);
                    continue;
                }
                rmb::check(options);  // does not throw
                const rmb::Result r = plain.plan(s, t, options);
                CHECK(r.found() == std::isfinite(best), label << ": status " << rmb::to_string(r.status));
                if (r.found() && spec.optimal)
                    CHECK(close(r.cost, best), label << ": cost " << r.cost << ", oracle " << best);
                if (r.found() && !spec.optimal)
                    CHECK(r.cost >= best - 1e-9, label << ": cost " << r.cost << " below the oracle's " << best);
                switch (spec.costs) {
                    case rmb::CostSupport::refused:
                        CHECK(throws_with<rmb::InvalidOption>([&] { weighted.plan(s, t, options); },
                                                              "requires uniform costs", message),
                              label << ": " << message);
                        break;
                    case rmb::CostSupport::ignored: {
                        const rmb::Result w = weighted.plan(s, t, options);
                        CHECK(w.waypoints == r.waypoints && w.expanded == r.expanded, label << ": costs changed it");
                        break;
                    }
                    case rmb::CostSupport::minimised: {
                        const rmb::Result w = weighted.plan(s, t, options);
                        CHECK(w.found() == r.found(), label);
                        if (w.found() && spec.optimal)
                            CHECK(close(w.weighted_cost, best_weighted, 1e-5),
                                  label << ": weighted cost " << w.weighted_cost << ", oracle " << best_weighted);
                        if (w.found() && !spec.optimal)
                            CHECK(w.weighted_cost >= best_weighted * (1 - 1e-6), label << ": below the oracle");
                        break;
                    }
                }
            }
        }
    }
}

// ---------------------------------------------------------------- errors

void test_errors() {
    const rmb::GridMatrix g = grid_of({"....", ".#..", "...."});
    rmb::Planner planner(g);
    const rmb::Options defaults;
    std::string message;
    CHECK(throws_with<rmb::OutOfGrid>([&] { planner.plan({3, 0}, {0, 0}, defaults); }, "start (3, 0)", message),
          message);
    CHECK(throws_with<rmb::OutOfGrid>([&] { planner.plan({0, 0}, {0, -1}, defaults); }, "goal (0, -1)", message),
          message);
    CHECK(throws_with<std::out_of_range>([&] { planner.plan({0, 9}, {0, 0}, defaults); }, "(0, 9)", message),
          "OutOfGrid is an std::out_of_range: " << message);
    CHECK(throws_with<rmb::BlockedCell>([&] { planner.plan({1, 1}, {0, 0}, defaults); }, "start (1, 1)", message),
          message);
    CHECK(throws_with<std::invalid_argument>([&] { planner.plan({0, 0}, {1, 1}, defaults); }, "goal (1, 1)", message),
          "BlockedCell is an std::invalid_argument: " << message);

    const auto invalid = [&](rmb::Options o, const std::string& value) {
        CHECK(throws_with<rmb::InvalidOption>([&] { planner.plan({0, 0}, {2, 3}, o); }, value, message),
              "expected '" << value << "' in: " << message);
        CHECK(throws_with<rmb::InvalidOption>([&] { rmb::check(o); }, value, message), message);
    };
    rmb::Options o;
    o.motion_block_size = 0;
    invalid(o, "got 0");
    o = {};
    o.motion_block_size = rmb::Options::max_motion_block_size + 1;
    invalid(o, "got " + std::to_string(rmb::Options::max_motion_block_size + 1));
    o = {};
    o.alpha = -0.25;
    invalid(o, "got -0.25");
    o = {};
    o.alpha = std::nan("");
    invalid(o, "got nan");
    o = {};
    o.weight = 0.5;
    invalid(o, "got 0.5");
    o = {};
    o.max_expansions = -3;
    invalid(o, "got -3");
    o = {};
    o.algorithm = rmb::Algorithm::jps;
    o.diagonal = rmb::DiagonalRule::allow;
    invalid(o, "got diagonal='allow'");
    CHECK(throws_with<rmb::InvalidOption>([&] { rmb::from_string<rmb::Algorithm>("walk"); }, "'walk'", message),
          message);
    CHECK(throws_with<rmb::InvalidOption>([&] { rmb::from_string<rmb::DiagonalRule>("sometimes"); }, "'sometimes'",
                                          message),
          message);

    // Bad costs: the cell and the value are named.
    rmb::CostMatrix costs = rmb::CostMatrix::Ones(3, 4);
    costs(2, 3) = 0.5f;
    CHECK(throws_with<rmb::InvalidOption>([&] { rmb::Planner p(g, costs); }, "cost 0.5 at (2, 3)", message), message);
    costs(2, 3) = 1.0f;
    rmb::Planner weighted(g, costs);
    rmb::Options jps;
    jps.algorithm = rmb::Algorithm::jps_plus;
    CHECK(throws_with<rmb::InvalidOption>([&] { weighted.plan({0, 0}, {2, 3}, jps); }, "jps_plus requires uniform costs",
                                          message),
          message);

    // No path is a result, not an exception.
    const rmb::GridMatrix walled = grid_of({".#.", ".#.", ".#."});
    const rmb::Result none = rmb::plan(walled, {0, 0}, {0, 2});
    CHECK(!none && none.status == rmb::Status::no_path && std::isinf(none.cost) && none.waypoints.empty(),
          rmb::to_string(none.status));
}

// ---------------------------------------------------------------- MovingAI scenarios

int test_movingai(const std::string& folder) {
    namespace fs = std::filesystem;
    std::vector<fs::path> maps;
    if (!folder.empty() && fs::is_directory(folder))
        for (const auto& entry : fs::directory_iterator(folder))
            if (entry.path().extension() == ".map" && fs::exists(entry.path().string() + ".scen"))
                maps.push_back(entry.path());
    if (maps.empty()) {
        std::cout << "skipped: no MovingAI maps with .scen files in '" << folder
                  << "' (pass the folder, e.g. ../shared/datasets/movingai)\n";
        return 77;
    }
    std::sort(maps.begin(), maps.end());
    long queries = 0;
    for (const auto& path : maps) {
        const auto map = rmb::movingai::read_map(path.string());
        const auto scenarios = rmb::movingai::read_scen(path.string() + ".scen", &map);
        rmb::Planner planner(map.cells);
        const std::size_t step = std::max<std::size_t>(1, scenarios.size() / 40);  // 40 spread over the buckets
        for (std::size_t i = 0; i < scenarios.size(); i += step) {
            const auto& q = scenarios[i];
            const double tolerance = std::max(1e-3 * q.optimal_length, 0.006);  // lengths are printed rounded
            ++queries;
            for (const auto& spec : rmb::planner_specs) {
                if (spec.algorithm == rmb::Algorithm::bfs || spec.algorithm == rmb::Algorithm::dfs) continue;  // slow, long
                const rmb::Result r = planner.plan(q.start, q.goal, options_for(spec.algorithm,
                                                                                rmb::DiagonalRule::no_corner_cut));
                const std::string label = path.filename().string() + ":" + std::to_string(q.line) + " " +
                                          std::string(spec.name);
                CHECK(r.found(), label << ": " << rmb::to_string(r.status));
                if (spec.optimal)
                    CHECK(std::abs(r.cost - q.optimal_length) <= tolerance,
                          label << ": cost " << r.cost << ", optimal " << q.optimal_length);
                else
                    CHECK(r.cost >= q.optimal_length - tolerance,
                          label << ": cost " << r.cost << " below the optimal " << q.optimal_length);
            }
        }
    }
    std::cout << maps.size() << " maps, " << queries << " scenarios\n";
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    const std::string group = argc > 1 ? argv[1] : "";
    try {
        if (group == "hand_drawn") {
            test_hand_drawn();
        } else if (group == "registry") {
            test_registry();
        } else if (group == "errors") {
            test_errors();
        } else if (group == "movingai") {
            const int status = test_movingai(argc > 2 ? argv[2] : "");
            if (status == 77) return 77;
        } else {
            std::cerr << "usage: rmb_tests hand_drawn|registry|errors|movingai [MOVINGAI_DIR]\n";
            return 2;
        }
    } catch (const std::exception& e) {
        std::cerr << group << ": unexpected exception: " << e.what() << "\n";
        return 1;
    }
    std::cout << group << ": " << checks - failures << " of " << checks << " checks passed\n";
    return failures == 0 ? 0 : 1;
}
