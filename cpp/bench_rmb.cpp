// bench_rmb — runs the planners of the registry over a directory of MovingAI
// maps and scenarios, one CSV row per (map, scenario, algorithm, n).
//
//   ./bench_rmb --maps DIR [--algorithms astar,rmb,...] [--n 1..6] [--alpha A]
//               [--diagonal RULE] [--heuristic H] [--limit K] [--check] [--timer plan|search]
//               [--out FILE.csv]
//
// time_ns is, with --timer plan (the default), Result::time_s: Planner::plan's
// search call, path reconstruction included; with --timer search,
// Result::search_time_s: from the start of the search (OPEN cleared, the start
// pushed) until the goal is settled or no path is proven, path reconstruction
// and result building excluded -- the span warthog's search timer covers.
//
// --check exits non-zero when a planner the registry calls optimal
// (registry.hpp; `bench_rmb --help` lists them) differs from the scenario's optimal length by more than max(1e-3 * ref, 0.006).
// Per-grid tables (jps's bit-packed grid, jps_plus's jump table) are built
// before a map's queries, untimed; their build time and size go to stderr as
// "bench_rmb: table MAP NAME build_ms X bytes_per_cell Y".
//
// Exit status: 0 done, 1 --check found a mismatch, 2 bad input, 3 the rows
// could not be written (to the --out file or standard output; the message
// names it): a full disk never passes for a complete run.
#include <rmb/astar.hpp>
#include <rmb/movingai.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// The rows could not be written.
struct WriteError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct Config {
    fs::path maps;
    std::vector<rmb::Algorithm> algorithms{rmb::all_algorithms.begin(), rmb::all_algorithms.end()};
    std::vector<int> block_sizes{1, 2, 3, 4, 5, 6};
    rmb::Options base;
    long limit = -1;  // scenarios per map; -1 = all
    bool check = false;
    bool search_timer = false;  // --timer search
    std::string out;
};

const char* usage =
    "usage: bench_rmb --maps DIR [--algorithms LIST] [--n SIZES] [--alpha A]\n"
    "                 [--diagonal no_corner_cut|allow|never] [--heuristic euclidean|octile]\n"
    "                 [--successors paper|openings] [--open-list L] [--limit K] [--check] [--timer plan|search]\n"
    "                 [--out FILE.csv]\n"
    "  --maps DIR        directory of MovingAI *.map files with their *.map.scen\n"
    "  --algorithms LIST comma-separated (default: all)\n"
    "  --n SIZES         motion block sizes for rmb: 3, 1,3,5 or 1..6 (default 1..6)\n"
    "  --alpha A         adaptive-cost weight for rmb (default 0.007)\n"
    "  --successors R    rmb successor rule: paper (the paper's reading) or openings (default)\n"
    "  --open-list L     astar and dijkstra's OPEN list: heap (default), radix or indexed\n"
    "  --limit K         first K scenarios of each map, spread evenly over the file (default: all)\n"
    "  --check           exit 1 if an optimal planner differs from the optimal length\n"
    "  --timer T         the span time_ns covers: plan (default) = the planner's search call,\n"
    "                    path reconstruction included; search = the search alone, from clearing\n"
    "                    OPEN to the goal settled (or no path), reconstruction and result\n"
    "                    building excluded (the span warthog's search timer covers)\n"
    "  --out FILE.csv    write rows there (default: standard output)\n";

std::vector<std::string> split(const std::string& text, char sep) {
    std::vector<std::string> parts;
    std::stringstream in(text);
    for (std::string part; std::getline(in, part, sep);)
        if (!part.empty()) parts.push_back(part);
    return parts;
}

int parse_int_arg(const std::string& flag, const std::string& text) {
    try {
        std::size_t used = 0;
        const int value = std::stoi(text, &used);
        if (used == text.size()) return value;
    } catch (const std::exception&) {
    }
    throw UsageError(flag + " expects an integer, got '" + text + "'");
}

constexpr long long max_sizes = 1000;

void check_size(int v) {
    if (v < 1 || v > rmb::Options::max_motion_block_size)
        throw UsageError("--n sizes must be between 1 and " + std::to_string(rmb::Options::max_motion_block_size) +
                         ", got " + std::to_string(v));
}

std::vector<int> parse_sizes(const std::string& text) {
    std::vector<int> sizes;
    for (const auto& part : split(text, ',')) {
        const auto dots = part.find("..");
        if (dots == std::string::npos) {
            sizes.push_back(parse_int_arg("--n", part));
        } else {
            const int lo = parse_int_arg("--n", part.substr(0, dots)), hi = parse_int_arg("--n", part.substr(dots + 2));
            if (hi < lo) throw UsageError("--n range '" + part + "' is empty");
            check_size(lo);
            check_size(hi);  // hi <= max_motion_block_size: the loop below cannot overflow
            if (static_cast<long long>(hi) - lo + 1 > max_sizes)
                throw UsageError("--n range '" + part + "' has " + std::to_string(static_cast<long long>(hi) - lo + 1) +
                                 " sizes; at most " + std::to_string(max_sizes));
            for (int v = lo; v <= hi; ++v) sizes.push_back(v);
        }
        if (static_cast<long long>(sizes.size()) > max_sizes)
            throw UsageError("--n lists more than " + std::to_string(max_sizes) + " sizes");
    }
    if (sizes.empty()) throw UsageError("--n needs at least one size");
    for (int v : sizes) check_size(v);
    return sizes;
}

// A planner's row of the registry, as --help lists it.
std::string capabilities(const rmb::PlannerSpec& spec) {
    std::string text = std::string(spec.description) + "\n      optimal " + (spec.optimal ? "yes" : "no") +
                       "; diagonal";
    for (const auto& rule : rmb::choices(rmb::Option::diagonal))
        if (spec.supports(rmb::from_string<rmb::DiagonalRule>(rule))) text += " " + rule;
    text += "; costs " + rmb::to_string(spec.costs);
    if (spec.per_grid_table) text += "; per-grid table";
    std::string options;
    for (const auto& option : rmb::option_specs)
        if (spec.uses(option.option)) options += (options.empty() ? "" : ",") + std::string(option.name);
    return text + "; options " + (options.empty() ? "-" : options);
}

Config parse_args(int argc, char** argv) {
    Config config;
    bool algorithms_given = false;
    config.base.heuristic = rmb::Heuristic::euclidean;
    for (int i = 1; i < argc; ++i) {
        const std::string flag = argv[i];
        const auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw UsageError(flag + " needs a value");
            return argv[++i];
        };
        if (flag == "--help" || flag == "-h") {
            std::cout << usage << "algorithms:\n";
            for (const auto& spec : rmb::planner_specs) std::cout << "  " << spec.name << " — " << capabilities(spec) << "\n";
            std::exit(0);
        } else if (flag == "--maps") {
            config.maps = value();
        } else if (flag == "--algorithms") {
            algorithms_given = true;
            config.algorithms.clear();
            for (const auto& name : split(value(), ',')) config.algorithms.push_back(rmb::from_string<rmb::Algorithm>(name));
            if (config.algorithms.empty()) throw UsageError("--algorithms needs at least one name");
        } else if (flag == "--n") {
            config.block_sizes = parse_sizes(value());
        } else if (flag == "--alpha") {
            const std::string text = value();
            try {
                std::size_t used = 0;
                config.base.alpha = std::stod(text, &used);
                if (used != text.size()) throw std::invalid_argument(text);
            } catch (const std::exception&) {
                throw UsageError("--alpha expects a number, got '" + text + "'");
            }
        } else if (flag == "--successors") {
            config.base.successors = rmb::from_string<rmb::SuccessorRule>(value());
        } else if (flag == "--diagonal") {
            config.base.diagonal = rmb::from_string<rmb::DiagonalRule>(value());
        } else if (flag == "--heuristic") {
            config.base.heuristic = rmb::from_string<rmb::Heuristic>(value());
        } else if (flag == "--open-list") {
            config.base.open_list = rmb::from_string<rmb::OpenListKind>(value());
        } else if (flag == "--limit") {
            config.limit = parse_int_arg("--limit", value());
            if (config.limit < 1) throw UsageError("--limit must be >= 1");
        } else if (flag == "--check") {
            config.check = true;
        } else if (flag == "--timer") {
            const std::string timer = value();
            if (timer != "plan" && timer != "search")
                throw UsageError("--timer expects plan or search, got '" + timer + "'");
            config.search_timer = timer == "search";
        } else if (flag == "--out") {
            config.out = value();
        } else {
            throw UsageError("unknown argument '" + flag + "'");
        }
    }
    if (config.maps.empty()) throw UsageError("--maps DIR is required");
    if (!fs::is_directory(config.maps)) throw UsageError("--maps: '" + config.maps.string() + "' is not a directory");
    if (config.check && config.base.diagonal != rmb::DiagonalRule::no_corner_cut)
        throw UsageError("--check compares with MovingAI optimal lengths, which use --diagonal no_corner_cut");
    // Planners that do not support the diagonal rule leave the default list; named, they are refused.
    auto& a = config.algorithms;
    for (const auto& spec : rmb::planner_specs) {
        if (spec.supports(config.base.diagonal)) continue;
        if (algorithms_given && std::find(a.begin(), a.end(), spec.algorithm) != a.end())
            rmb::require_capable(spec, config.base.diagonal, false);
        a.erase(std::remove(a.begin(), a.end(), spec.algorithm), a.end());
    }
    if (a.empty()) throw UsageError("--algorithms needs at least one name");
    {  // the base options as astar reads them (--open-list is for astar and dijkstra only)
        rmb::Options astar = config.base;
        astar.algorithm = rmb::Algorithm::astar;
        astar.validate();
    }
    return config;
}

std::vector<rmb::movingai::Query> sample(std::vector<rmb::movingai::Query> queries, long limit) {
    if (limit < 0 || static_cast<std::size_t>(limit) >= queries.size()) return queries;
    std::vector<rmb::movingai::Query> picked;
    const double stride = static_cast<double>(queries.size()) / static_cast<double>(limit);
    for (long i = 0; i < limit; ++i) picked.push_back(queries[static_cast<std::size_t>(i * stride)]);
    return picked;
}

double median(std::vector<double> v) {
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    const std::size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

int run(const Config& config) {
    std::vector<fs::path> map_files;
    for (const auto& entry : fs::directory_iterator(config.maps))
        if (entry.is_regular_file() && entry.path().extension() == ".map") map_files.push_back(entry.path());
    std::sort(map_files.begin(), map_files.end());
    if (map_files.empty()) throw UsageError("no *.map files in '" + config.maps.string() + "'");

    std::ofstream file;
    if (!config.out.empty()) {
        file.open(config.out);
        if (!file) throw UsageError("--out: cannot write '" + config.out + "'");
    }
    std::ostream& out = config.out.empty() ? std::cout : file;
    const std::string destination = config.out.empty() ? "standard output" : "'" + config.out + "'";
    // A stream that failed stays failed: checked after each map and once
    // everything is flushed (and the file closed), so no lost row goes unnoticed.
    const auto require_written = [&] {
        if (!out) throw WriteError("cannot write the rows to " + destination + " (disk full?)");
    };
    out << "map,id,bucket,algorithm,n,status,cost,ref_cost,expanded,generated,checked,time_ns,fallbacks\n";
    out.precision(10);

    struct Summary {
        std::vector<double> time_ms, expanded;
        long found = 0, rows = 0;
    };
    std::map<std::string, Summary> summary;
    long mismatches = 0, queries_run = 0;

    for (const auto& map_path : map_files) {
        const fs::path scen_path = map_path.string() + ".scen";
        if (!fs::exists(scen_path)) {
            std::cerr << "bench_rmb: skipping " << map_path.string() << ": no " << scen_path.filename().string() << "\n";
            continue;
        }
        const auto map = rmb::movingai::read_map(map_path.string());
        const auto queries = sample(rmb::movingai::read_scen(scen_path.string(), &map), config.limit);
        rmb::Planner planner(map.cells);
        const std::string map_name = map_path.filename().string();
        const auto uses = [&](rmb::Algorithm a) {
            return std::find(config.algorithms.begin(), config.algorithms.end(), a) != config.algorithms.end();
        };
        const double cells = static_cast<double>(planner.grid().size());
        if (uses(rmb::Algorithm::jps) || uses(rmb::Algorithm::jps2)) {
            const auto t0 = std::chrono::steady_clock::now();
            const auto bytes = static_cast<double>(planner.bit_grids().bytes());
            const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            std::fprintf(stderr, "bench_rmb: table %s jps build_ms %.3f bytes_per_cell %.3f\n", map_name.c_str(), ms,
                         bytes / cells);
        }
        if (uses(rmb::Algorithm::jps_plus) || uses(rmb::Algorithm::jps2_plus)) {
            const auto& table = planner.jump_table();
            std::fprintf(stderr, "bench_rmb: table %s jps_plus build_ms %.3f bytes_per_cell %zu\n", map_name.c_str(),
                         table.build_seconds() * 1e3, table.bytes_per_cell());
        }
        queries_run += static_cast<long>(queries.size());
        for (std::size_t id = 0; id < queries.size(); ++id) {
            const auto& q = queries[id];
            for (const auto algorithm : config.algorithms) {
                const bool sized = algorithm == rmb::Algorithm::rmb;
                for (const int n : sized ? config.block_sizes : std::vector<int>{1}) {
                    rmb::Options options = config.base;
                    options.algorithm = algorithm;
                    options.motion_block_size = n;
                    // --open-list is for the planners that read it (astar, dijkstra).
                    if (!rmb::planner_spec(algorithm).uses(rmb::Option::open_list))
                        options.open_list = rmb::OpenListKind::heap;
                    rmb::Result r;
                    try {
                        r = planner.plan(q.start, q.goal, options);
                    } catch (const std::invalid_argument& e) {
                        throw rmb::movingai::FormatError(scen_path.string() + ":" + std::to_string(q.line) + ": " +
                                                         e.what());
                    }
                    const std::string label = rmb::to_string(algorithm) + (sized ? " n=" + std::to_string(n) : "");
                    const double seconds = config.search_timer ? r.search_time_s : r.time_s;
                    out << map_name << ',' << id << ',' << q.bucket << ',' << rmb::to_string(algorithm) << ',' << n
                        << ',' << rmb::to_string(r.status) << ',' << r.cost << ',' << q.optimal_length << ','
                        << r.expanded << ',' << r.generated << ',' << r.checked << ','
                        << static_cast<long long>(std::llround(seconds * 1e9)) << ',' << r.fallbacks << '\n';
                    auto& s = summary[label];
                    ++s.rows;
                    s.found += r.found();
                    s.time_ms.push_back(seconds * 1e3);
                    s.expanded.push_back(static_cast<double>(r.expanded));
                    if (config.check && rmb::planner_spec(algorithm).optimal) {
                        const double tolerance = std::max(1e-3 * q.optimal_length, 0.006);
                        if (!r.found() || std::abs(r.cost - q.optimal_length) > tolerance) {
                            ++mismatches;
                            std::cerr << "bench_rmb: MISMATCH " << scen_path.string() << ":" << q.line << " "
                                      << label << " status " << rmb::to_string(r.status) << " cost " << r.cost
                                      << " optimal " << q.optimal_length << "\n";
                        }
                    }
                }
            }
        }
        require_written();
    }
    out.flush();
    if (file.is_open()) file.close();
    require_written();
    if (queries_run == 0)
        throw UsageError("no scenarios in '" + config.maps.string() + "': every *.map needs its *.map.scen beside it");
    std::fprintf(stderr, "%-14s %8s %8s %14s %14s\n", "algorithm", "queries", "found", "median ms", "median expanded");
    for (const auto& [label, s] : summary)
        std::fprintf(stderr, "%-14s %8ld %8ld %14.4f %14.0f\n", label.c_str(), s.rows, s.found, median(s.time_ms),
                     median(s.expanded));
    if (config.check) {
        std::fprintf(stderr, "bench_rmb: check %s: %ld mismatches\n", mismatches ? "FAILED" : "passed", mismatches);
        return mismatches ? 1 : 0;
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        return run(parse_args(argc, argv));
    } catch (const UsageError& e) {
        std::cerr << "bench_rmb: " << e.what() << "\n" << usage;
        return 2;
    } catch (const WriteError& e) {
        std::cerr << "bench_rmb: " << e.what() << "\n";
        return 3;
    } catch (const std::exception& e) {
        std::cerr << "bench_rmb: " << e.what() << "\n";
        return 2;
    }
}
