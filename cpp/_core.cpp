// rmbcore._core — the pybind11 binding of the header-only core in include/rmb/.
// The only file that knows about Python. Grids arrive as numpy arrays of one
// byte per cell (bool, uint8 or int8) with unit column stride; they are
// viewed, never copied (the Python layer converts anything else). The GIL is
// released while a search runs.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <rmb/astar.hpp>

#include <algorithm>
#include <atomic>
#include <climits>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <system_error>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace py = pybind11;

namespace {

using GridMap = Eigen::Map<const rmb::GridMatrix, 0, Eigen::OuterStride<>>;
using CostMap = Eigen::Map<const rmb::CostMatrix, 0, Eigen::OuterStride<>>;

// Checks a numpy array is a 2-D one-byte grid with unit column stride and
// returns a view over its memory.
GridMap grid_view(const py::array& array) {
    if (array.ndim() != 2)
        throw rmb::InvalidOption("the grid must be 2-D, got " + std::to_string(array.ndim()) + " dimensions");
    if (array.itemsize() != 1 || (array.dtype().kind() != 'b' && array.dtype().kind() != 'u' &&
                                  array.dtype().kind() != 'i'))
        throw rmb::InvalidOption("the native grid must be bool, uint8 or int8, got dtype " +
                                 std::string(py::str(array.dtype())));
    if (array.strides(1) != 1 || array.strides(0) < array.shape(1))
        throw rmb::InvalidOption("the native grid must be row-major with unit column stride");
    return GridMap(static_cast<const std::uint8_t*>(array.data()), array.shape(0), array.shape(1),
                   Eigen::OuterStride<>(array.strides(0)));
}

// Checks `costs` is None or a 2-D float32 array with unit column stride and
// returns a view over its memory (the Python layer converts other dtypes).
std::optional<CostMap> cost_view(const py::object& costs) {
    if (costs.is_none()) return std::nullopt;
    if (!py::isinstance<py::array>(costs))
        throw rmb::InvalidOption("costs must be a numpy array or None, got " +
                                 std::string(py::str(py::type::of(costs).attr("__name__"))));
    const auto array = py::reinterpret_borrow<py::array>(costs);
    if (array.ndim() != 2)
        throw rmb::InvalidOption("the costs must be 2-D, got " + std::to_string(array.ndim()) + " dimensions");
    if (!array.dtype().is(py::dtype::of<float>()))
        throw rmb::InvalidOption("the native costs must be float32, got dtype " + std::string(py::str(array.dtype())));
    if (array.strides(1) != static_cast<py::ssize_t>(sizeof(float)) || array.strides(0) % sizeof(float) != 0 ||
        array.strides(0) < array.shape(1) * static_cast<py::ssize_t>(sizeof(float)))
        throw rmb::InvalidOption("the native costs must be row-major with unit column stride");
    return CostMap(static_cast<const float*>(array.data()), array.shape(0), array.shape(1),
                   Eigen::OuterStride<>(array.strides(0) / static_cast<py::ssize_t>(sizeof(float))));
}

std::unique_ptr<rmb::Planner> make_planner(const GridMap& grid, const std::optional<CostMap>& costs) {
    if (costs) return std::make_unique<rmb::Planner>(grid, *costs);
    return std::make_unique<rmb::Planner>(grid);
}

rmb::Options make_options(const std::string& algorithm, int n, double alpha, const std::string& heuristic,
                          const std::string& diagonal, bool complete, double weight, bool record_expanded,
                          const std::string& successors, long long max_expansions, double time_limit_s) {
    rmb::Options options;
    options.algorithm = rmb::from_string<rmb::Algorithm>(algorithm);
    options.motion_block_size = n;
    options.alpha = alpha;
    options.heuristic = rmb::from_string<rmb::Heuristic>(heuristic);
    options.diagonal = rmb::from_string<rmb::DiagonalRule>(diagonal);
    options.complete = complete;
    options.weight = weight;
    options.record_expanded = record_expanded;
    options.successors = rmb::from_string<rmb::SuccessorRule>(successors);
    options.max_expansions = max_expansions;
    options.time_limit_s = time_limit_s;
    options.validate();
    return options;
}

// The registry's rows (registry.hpp) as Python dicts.
py::list planner_rows() {
    py::list rows;
    for (const auto& spec : rmb::planner_specs) {
        py::list diagonal, options;
        for (const auto& rule : rmb::choices(rmb::Option::diagonal))
            if (spec.supports(rmb::from_string<rmb::DiagonalRule>(rule))) diagonal.append(rule);
        for (const auto& option : rmb::option_specs)
            if (spec.uses(option.option)) options.append(std::string(option.name));
        py::dict row;
        row["name"] = std::string(spec.name);
        row["description"] = std::string(spec.description);
        row["optimal"] = spec.optimal;
        row["diagonal"] = py::tuple(diagonal);
        row["costs"] = rmb::to_string(spec.costs);
        row["per_grid_table"] = spec.per_grid_table;
        row["options"] = py::tuple(options);
        rows.append(row);
    }
    return rows;
}

py::list option_rows() {
    py::list rows;
    for (const auto& spec : rmb::option_specs) {
        py::dict row;
        row["name"] = std::string(spec.name);
        row["kind"] = rmb::to_string(spec.kind);
        row["description"] = std::string(spec.description);
        row["choices"] = py::tuple(py::cast(rmb::choices(spec.option)));
        switch (spec.kind) {
            case rmb::OptionKind::choice:
                row["default"] = std::string(spec.default_choice);
                row["min"] = py::none();
                row["max"] = py::none();
                break;
            case rmb::OptionKind::integer:
                row["default"] = spec.integer_default;
                row["min"] = spec.integer_min;
                row["max"] = spec.integer_max;
                break;
            case rmb::OptionKind::number:
                row["default"] = spec.number_default;
                row["min"] = spec.number_min;
                row["max"] = spec.number_max;
                break;
            case rmb::OptionKind::flag:
                row["default"] = spec.number_default != 0.0;
                row["min"] = py::none();
                row["max"] = py::none();
                break;
        }
        rows.append(row);
    }
    return rows;
}

py::array_t<std::int32_t> cells_to_array(const std::vector<rmb::Cell>& cells) {
    py::array_t<std::int32_t> out({static_cast<py::ssize_t>(cells.size()), static_cast<py::ssize_t>(2)});
    auto view = out.mutable_unchecked<2>();
    for (std::size_t i = 0; i < cells.size(); ++i) {
        view(i, 0) = cells[i].row;
        view(i, 1) = cells[i].col;
    }
    return out;
}

// A coordinate pair as a cell. A value beyond int range is outside every grid
// (a grid has at most 2^31 - 1 cells): it maps to INT_MIN or INT_MAX, both
// outside, so the grid's own check refuses it; nothing is clamped into range.
rmb::Cell to_cell(const std::pair<long long, long long>& rc) {
    const auto narrow = [](long long v) {
        return static_cast<int>(v < INT_MIN ? INT_MIN : (v > INT_MAX ? INT_MAX : v));
    };
    return {narrow(rc.first), narrow(rc.second)};
}

// A planner bound to one numpy grid (and its costs), keeping the arrays
// alive. Safe to share between Python threads: the GIL is released during a
// search, and each concurrent call takes a Workspace of its own from a small
// pool (the grid and costs are only read), so calls run in parallel and never
// share buffers.
class PyPlanner {
  public:
    PyPlanner(py::array grid, py::object costs) : array_(std::move(grid)), costs_(std::move(costs)) {
        planner_ = make_planner(grid_view(array_), cost_view(costs_));
    }

    rmb::Result plan(std::pair<long long, long long> start, std::pair<long long, long long> goal,
                     const rmb::Options& options) {
        py::gil_scoped_release release;
        std::unique_ptr<rmb::Workspace> workspace = take();
        struct Return {
            PyPlanner* self;
            std::unique_ptr<rmb::Workspace>& workspace;
            ~Return() { self->give_back(std::move(workspace)); }
        } give_back_on_exit{this, workspace};
        return planner_->plan(to_cell(start), to_cell(goal), options, *workspace);
    }
    py::tuple shape() const { return py::make_tuple(planner_->grid().rows(), planner_->grid().cols()); }
    bool has_costs() const { return planner_->has_costs(); }
    std::size_t state_bytes_per_cell() const { return rmb::Planner::state_bytes_per_cell(); }
    std::size_t state_allocated_bytes() {
        std::lock_guard<std::mutex> lock(mutex_);
        std::size_t total = 0;
        for (const auto& w : idle_) total += w->state.allocated_bytes();
        return total;
    }

  private:
    // Workspaces kept idle; more than this are freed when returned.
    static constexpr std::size_t max_idle = 4;

    std::unique_ptr<rmb::Workspace> take() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (!idle_.empty()) {
                auto w = std::move(idle_.back());
                idle_.pop_back();
                return w;
            }
        }
        return std::make_unique<rmb::Workspace>();
    }
    void give_back(std::unique_ptr<rmb::Workspace> workspace) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (idle_.size() < max_idle) idle_.push_back(std::move(workspace));
    }

    py::array array_;
    py::object costs_;
    std::unique_ptr<rmb::Planner> planner_;
    std::mutex mutex_;
    std::vector<std::unique_ptr<rmb::Workspace>> idle_;
};

// plan() without a Planner object: each thread keeps the native planners of
// the last `pool_size` grid sizes (by cell count) it planned on, so a query
// allocates and clears nothing proportional to the grid — a new search only
// bumps a generation counter. The search state grows with what a query
// touches; past `pool_max_state_bytes` it is freed after the query, so one
// large query does not pin memory.
constexpr std::size_t pool_size = 2;
constexpr std::size_t pool_max_state_bytes = std::size_t{64} << 20;
constexpr std::size_t snapshot_max_cells = std::size_t{1} << 24;

rmb::Result plan_pooled(const py::array& grid, std::pair<long long, long long> start,
                        std::pair<long long, long long> goal, const rmb::Options& options, const py::object& costs) {
    const GridMap view = grid_view(grid);
    const std::optional<CostMap> cost = cost_view(costs);
    py::gil_scoped_release release;
    if (cost) return rmb::Planner(view, *cost).plan(to_cell(start), to_cell(goal), options);
    const std::size_t cells = static_cast<std::size_t>(view.rows()) * static_cast<std::size_t>(view.cols());

    struct Entry {
        std::size_t cells;
        std::unique_ptr<rmb::Planner> planner;
        // A copy of the cells the planner's jps / jps_plus tables were built
        // from: the same cells again (memcmp, microseconds) keep the tables,
        // which take a millisecond or more to build.
        std::vector<std::uint8_t> snapshot;
    };
    thread_local std::vector<Entry> pool;  // most recently used last
    const bool tabled = rmb::planner_spec(options.algorithm).per_grid_table;
    const auto same_cells = [&](const std::vector<std::uint8_t>& snapshot) {
        if (snapshot.size() != cells) return false;
        const auto cols = static_cast<std::size_t>(view.cols());
        for (Eigen::Index r = 0; r < view.rows(); ++r)
            if (std::memcmp(view.data() + r * view.outerStride(), snapshot.data() + r * cols, cols) != 0)
                return false;
        return true;
    };
    auto hit = std::find_if(pool.begin(), pool.end(), [&](const Entry& e) { return e.cells == cells; });
    if (hit != pool.end()) {
        std::rotate(hit, hit + 1, pool.end());
        Entry& entry = pool.back();
        if (tabled && same_cells(entry.snapshot)) {
            entry.planner->rebind_unchanged(view);
        } else {
            entry.planner->rebind(view);
            entry.snapshot.clear();
        }
    } else {
        auto planner = std::make_unique<rmb::Planner>(view);
        if (pool.size() >= pool_size) pool.erase(pool.begin());
        pool.push_back({cells, std::move(planner), {}});
    }
    if (tabled && pool.back().snapshot.empty() && cells <= snapshot_max_cells) {
        auto& snapshot = pool.back().snapshot;
        snapshot.resize(cells);
        const auto cols = static_cast<std::size_t>(view.cols());
        for (Eigen::Index r = 0; r < view.rows(); ++r)
            std::memcpy(snapshot.data() + r * cols, view.data() + r * view.outerStride(), cols);
    }
    rmb::Planner& planner = *pool.back().planner;
    rmb::Result result = planner.plan(to_cell(start), to_cell(goal), options);
    if (planner.state_allocated_bytes() > pool_max_state_bytes) planner.release_buffers();
    return result;
}

std::vector<rmb::Cell> cells_of(const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& a,
                                const char* what) {
    if (a.ndim() != 2 || a.shape(1) != 2)
        throw rmb::InvalidOption(std::string(what) + " must be an (N, 2) array of (row, col) cells");
    std::vector<rmb::Cell> cells(static_cast<std::size_t>(a.shape(0)));
    auto view = a.unchecked<2>();
    for (std::size_t i = 0; i < cells.size(); ++i)
        cells[i] = to_cell({view(i, 0), view(i, 1)});
    return cells;
}

// Rethrows the exception of query `index` with "query <index>: " in front of
// its message, keeping its type.
[[noreturn]] void rethrow_for_query(std::exception_ptr error, std::size_t index) {
    const std::string prefix = "query " + std::to_string(index) + ": ";
    try {
        std::rethrow_exception(error);
    } catch (const rmb::OutOfGrid& e) {
        throw rmb::OutOfGrid(prefix + e.what());
    } catch (const rmb::BlockedCell& e) {
        throw rmb::BlockedCell(prefix + e.what());
    } catch (const rmb::InvalidOption& e) {
        throw rmb::InvalidOption(prefix + e.what());
    }
}

// Many queries on one grid across `threads` std::threads (0 = all cores), the
// GIL released. The threads share one rmb::Planner (read-only) and each owns
// one Workspace, reused for every query it takes; queries are handed out one
// at a time, so uneven queries balance. A query's result does not depend on
// which thread ran it or what it ran before, so the results equal one-by-one
// plan() calls. Per-grid tables (jps's bit grids, jps_plus's jump table)
// are the shared Planner's: built once for the batch, by the first query
// that needs them, and read by every thread. Threads are capped at
// `max_threads_per_core` per core; a thread the system cannot start is simply
// not used (at least the calling thread runs), and every started thread is
// joined before returning.
constexpr std::size_t max_threads_per_core = 4;

std::vector<rmb::Result> plan_many(const py::array& grid,
                                   const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& starts,
                                   const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& goals,
                                   const rmb::Options& options, long long threads, const py::object& costs) {
    const GridMap view = grid_view(grid);
    const std::vector<rmb::Cell> from = cells_of(starts, "starts"), to = cells_of(goals, "goals");
    if (from.size() != to.size())
        throw rmb::InvalidOption("starts and goals differ in length: " + std::to_string(from.size()) + " and " +
                                 std::to_string(to.size()));
    if (threads < 0 || threads > 4096)
        throw rmb::InvalidOption("threads must be between 0 (all cores) and 4096, got " + std::to_string(threads));
    options.validate();
    const std::unique_ptr<rmb::Planner> planner = make_planner(view, cost_view(costs));
    const std::size_t count = from.size();
    std::vector<rmb::Result> results(count);
    if (count == 0) return results;
    const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
    std::size_t workers = threads > 0 ? static_cast<std::size_t>(threads) : cores;
    workers = std::max<std::size_t>(1, std::min({workers, count, max_threads_per_core * cores}));

    py::gil_scoped_release release;
    std::atomic<std::size_t> next{0};
    std::atomic<bool> failed{false};
    std::vector<std::exception_ptr> errors(count);       // one slot per query
    std::vector<std::exception_ptr> worker_errors(workers);  // one slot per thread
    const auto work = [&](std::size_t worker) {
        try {
            rmb::Workspace workspace;
            for (;;) {
                const std::size_t i = next.fetch_add(1);
                if (i >= count || failed) return;
                try {
                    results[i] = planner->plan(from[i], to[i], options, workspace);
                } catch (...) {
                    errors[i] = std::current_exception();
                    failed = true;
                }
            }
        } catch (...) {  // e.g. std::bad_alloc outside a query
            worker_errors[worker] = std::current_exception();
            failed = true;
        }
    };
    std::vector<std::thread> pool;
    pool.reserve(workers - 1);
    for (std::size_t t = 1; t < workers; ++t) {
        try {
            pool.emplace_back(work, t);
        } catch (const std::system_error&) {
            break;  // no more threads to be had: run with those started
        }
    }
    work(0);
    for (auto& thread : pool) thread.join();
    for (std::size_t i = 0; i < count; ++i)
        if (errors[i]) rethrow_for_query(errors[i], i);
    for (const auto& error : worker_errors)
        if (error) std::rethrow_exception(error);
    // Failed with no error recorded cannot happen; keep the results whole regardless.
    return results;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
    m.doc() = "rmbcore native core: RMB A*, A*, Dijkstra, BFS and DFS on occupancy grids";

    static py::exception<rmb::OutOfGrid> out_of_grid(m, "OutOfGridError", PyExc_IndexError);
    static py::exception<rmb::BlockedCell> blocked_cell(m, "BlockedCellError", PyExc_ValueError);
    static py::exception<rmb::InvalidOption> invalid_option(m, "InvalidOptionError", PyExc_ValueError);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const rmb::OutOfGrid& e) {
            py::set_error(out_of_grid, e.what());
        } catch (const rmb::BlockedCell& e) {
            py::set_error(blocked_cell, e.what());
        } catch (const rmb::InvalidOption& e) {
            py::set_error(invalid_option, e.what());
        }
    });

    py::list algorithms;
    for (const auto& spec : rmb::planner_specs)
        algorithms.append(py::make_tuple(std::string(spec.name), std::string(spec.description)));
    m.attr("ALGORITHMS") = algorithms;
    m.attr("HEURISTICS") = py::tuple(py::cast(rmb::choices(rmb::Option::heuristic)));
    m.attr("DIAGONAL_RULES") = py::tuple(py::cast(rmb::choices(rmb::Option::diagonal)));
    m.attr("SUCCESSOR_RULES") = py::tuple(py::cast(rmb::choices(rmb::Option::successors)));
    m.attr("PLANNERS") = planner_rows();
    m.attr("OPTIONS") = option_rows();

    const rmb::Options defaults{};
    py::class_<rmb::Options>(m, "Options")
        .def(py::init(&make_options), py::arg("algorithm") = rmb::to_string(defaults.algorithm),
             py::arg("n") = defaults.motion_block_size, py::arg("alpha") = defaults.alpha,
             py::arg("heuristic") = rmb::to_string(defaults.heuristic),
             py::arg("diagonal") = rmb::to_string(defaults.diagonal), py::arg("complete") = defaults.complete,
             py::arg("weight") = defaults.weight, py::arg("record_expanded") = defaults.record_expanded,
             py::arg("successors") = rmb::to_string(defaults.successors),
             py::arg("max_expansions") = defaults.max_expansions, py::arg("time_limit_s") = defaults.time_limit_s)
        .def_property_readonly("algorithm", [](const rmb::Options& o) { return rmb::to_string(o.algorithm); })
        .def_readonly("n", &rmb::Options::motion_block_size)
        .def_readonly("alpha", &rmb::Options::alpha)
        .def_property_readonly("heuristic", [](const rmb::Options& o) { return rmb::to_string(o.heuristic); })
        .def_property_readonly("diagonal", [](const rmb::Options& o) { return rmb::to_string(o.diagonal); })
        .def_readonly("complete", &rmb::Options::complete)
        .def_readonly("weight", &rmb::Options::weight)
        .def_readonly("record_expanded", &rmb::Options::record_expanded)
        .def_property_readonly("successors", [](const rmb::Options& o) { return rmb::to_string(o.successors); })
        .def_readonly("max_expansions", &rmb::Options::max_expansions)
        .def_readonly("time_limit_s", &rmb::Options::time_limit_s);

    py::class_<rmb::Result>(m, "RawResult")
        .def_property_readonly("status", [](const rmb::Result& r) { return rmb::to_string(r.status); })
        .def_property_readonly("waypoints", [](const rmb::Result& r) { return cells_to_array(r.waypoints); })
        .def_property_readonly("expanded_cells",
                               [](const rmb::Result& r) { return cells_to_array(r.expanded_cells); })
        .def_readonly("cost", &rmb::Result::cost)
        .def_readonly("expanded", &rmb::Result::expanded)
        .def_readonly("generated", &rmb::Result::generated)
        .def_readonly("checked", &rmb::Result::checked)
        .def_readonly("fallbacks", &rmb::Result::fallbacks)
        .def_readonly("weighted_cost", &rmb::Result::weighted_cost)
        .def_readonly("time_s", &rmb::Result::time_s);

    py::class_<PyPlanner>(m, "Planner")
        .def(py::init<py::array, py::object>(), py::arg("grid"), py::arg("costs") = py::none())
        .def("plan", &PyPlanner::plan, py::arg("start"), py::arg("goal"), py::arg("options"))
        .def_property_readonly("shape", &PyPlanner::shape)
        .def_property_readonly("has_costs", &PyPlanner::has_costs)
        .def_property_readonly("state_bytes_per_cell", &PyPlanner::state_bytes_per_cell)
        .def_property_readonly("state_allocated_bytes", &PyPlanner::state_allocated_bytes);

    m.def(
        "check", [](const rmb::Options& options, bool has_costs) { rmb::check(options, has_costs); },
        py::arg("options"), py::arg("has_costs") = false,
        "Raise InvalidOptionError when the options' planner cannot plan with them (registry.hpp).");

    m.def("plan", &plan_pooled, py::arg("grid"), py::arg("start"), py::arg("goal"), py::arg("options"),
          py::arg("costs") = py::none(),
          "One query with this thread's pooled search buffers for the grid's size.");
    m.def("plan_many", &plan_many, py::arg("grid"), py::arg("starts"), py::arg("goals"), py::arg("options"),
          py::arg("threads") = 0, py::arg("costs") = py::none(), "Many queries on one grid across threads (0 = all cores), GIL released.");

    m.def(
        "densify",
        [](const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& path) {
            return cells_to_array(rmb::densify(cells_of(path, "a path")));
        },
        py::arg("path"), "Every cell a waypoint path traverses, as a chain of single moves.");

    m.def(
        "segment_free",
        [](py::array grid, std::pair<long long, long long> a, std::pair<long long, long long> b,
           const std::string& diagonal) {
            const rmb::Grid g(grid_view(grid));
            const rmb::Cell ca = to_cell(a), cb = to_cell(b);
            if (!g.free(ca) || !g.free(cb)) return false;
            return rmb::segment_free(g, ca, cb, rmb::from_string<rmb::DiagonalRule>(diagonal));
        },
        py::arg("grid"), py::arg("a"), py::arg("b"), py::arg("diagonal") = "no_corner_cut",
        "Is the straight segment between two cell centres collision-free under the diagonal rule?");
}
