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
#include <exception>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace py = pybind11;

namespace {

using GridMap = Eigen::Map<const rmb::GridMatrix, 0, Eigen::OuterStride<>>;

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

rmb::Options make_options(const std::string& algorithm, int n, double alpha, const std::string& heuristic,
                          const std::string& diagonal, bool complete, double weight, bool record_expanded) {
    rmb::Options options;
    options.algorithm = rmb::from_string<rmb::Algorithm>(algorithm);
    options.motion_block_size = n;
    options.alpha = alpha;
    options.heuristic = rmb::from_string<rmb::Heuristic>(heuristic);
    options.diagonal = rmb::from_string<rmb::DiagonalRule>(diagonal);
    options.complete = complete;
    options.weight = weight;
    options.record_expanded = record_expanded;
    options.validate();
    return options;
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

std::vector<rmb::Cell> array_to_cells(const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& a) {
    if (a.ndim() != 2 || a.shape(1) != 2)
        throw rmb::InvalidOption("a path must be an (N, 2) array of (row, col) cells");
    std::vector<rmb::Cell> cells(static_cast<std::size_t>(a.shape(0)));
    auto view = a.unchecked<2>();
    for (std::size_t i = 0; i < cells.size(); ++i)
        cells[i] = {static_cast<int>(view(i, 0)), static_cast<int>(view(i, 1))};
    return cells;
}

rmb::Cell to_cell(const std::pair<long long, long long>& rc) {
    // Coordinates beyond int range are outside any grid; clamp so the grid's
    // own check reports them (with the clamped value visible in the message
    // only when that large).
    const auto clamp = [](long long v) {
        return static_cast<int>(v < -(1LL << 30) ? -(1LL << 30) : (v > (1LL << 30) ? (1LL << 30) : v));
    };
    return {clamp(rc.first), clamp(rc.second)};
}

// A planner bound to one numpy grid, keeping the array alive.
class PyPlanner {
  public:
    explicit PyPlanner(py::array grid) : array_(std::move(grid)), planner_(grid_view(array_)) {}

    rmb::Result plan(std::pair<long long, long long> start, std::pair<long long, long long> goal,
                     const rmb::Options& options) {
        py::gil_scoped_release release;
        return planner_.plan(to_cell(start), to_cell(goal), options);
    }
    py::tuple shape() const { return py::make_tuple(planner_.grid().rows(), planner_.grid().cols()); }
    std::size_t state_bytes_per_cell() const { return planner_.state_bytes_per_cell(); }

  private:
    py::array array_;
    rmb::Planner planner_;
};

// plan() without a Planner object: each thread keeps the native planners of
// the last `pool_size` grid sizes (by cell count) it planned on, so a query
// allocates and clears nothing proportional to the grid — a new search only
// bumps a generation counter. Grids above `pool_max_cells` (16 bytes of state
// per cell) get temporary buffers, so one large query does not pin memory.
constexpr std::size_t pool_size = 2;
constexpr std::size_t pool_max_cells = std::size_t{1} << 24;

rmb::Result plan_pooled(const py::array& grid, std::pair<long long, long long> start,
                        std::pair<long long, long long> goal, const rmb::Options& options) {
    const GridMap view = grid_view(grid);
    py::gil_scoped_release release;
    const std::size_t cells = static_cast<std::size_t>(view.rows()) * static_cast<std::size_t>(view.cols());
    if (cells > pool_max_cells) return rmb::Planner(view).plan(to_cell(start), to_cell(goal), options);

    struct Entry {
        std::size_t cells;
        std::unique_ptr<rmb::Planner> planner;
    };
    thread_local std::vector<Entry> pool;  // most recently used last
    auto hit = std::find_if(pool.begin(), pool.end(), [&](const Entry& e) { return e.cells == cells; });
    if (hit != pool.end()) {
        std::rotate(hit, hit + 1, pool.end());
        pool.back().planner->rebind(view);
    } else {
        auto planner = std::make_unique<rmb::Planner>(view);
        if (pool.size() >= pool_size) pool.erase(pool.begin());
        pool.push_back({cells, std::move(planner)});
    }
    return pool.back().planner->plan(to_cell(start), to_cell(goal), options);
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
// GIL released. Each thread owns one rmb::Planner, reused for every query it
// takes; queries are handed out one at a time, so uneven queries balance.
// jps_plus builds its jump table once for the batch; the threads share it.
// A query's result does not depend on which thread ran it or what it ran
// before, so the results equal one-by-one plan() calls.
std::vector<rmb::Result> plan_many(const py::array& grid,
                                   const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& starts,
                                   const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& goals,
                                   const rmb::Options& options, long long threads) {
    const GridMap view = grid_view(grid);
    const std::vector<rmb::Cell> from = cells_of(starts, "starts"), to = cells_of(goals, "goals");
    if (from.size() != to.size())
        throw rmb::InvalidOption("starts and goals differ in length: " + std::to_string(from.size()) + " and " +
                                 std::to_string(to.size()));
    if (threads < 0 || threads > 4096)
        throw rmb::InvalidOption("threads must be between 0 (all cores) and 4096, got " + std::to_string(threads));
    options.validate();
    const std::size_t count = from.size();
    std::vector<rmb::Result> results(count);
    if (count == 0) return results;
    std::size_t workers = threads > 0 ? static_cast<std::size_t>(threads) : std::thread::hardware_concurrency();
    workers = std::max<std::size_t>(1, std::min(workers, count));

    py::gil_scoped_release release;
    // jps_plus: one jump table for the batch, shared read-only by every thread's planner.
    std::shared_ptr<const rmb::JumpTable> jump_table;
    if (options.algorithm == rmb::Algorithm::jps_plus && options.diagonal == rmb::DiagonalRule::no_corner_cut)
        jump_table = std::make_shared<const rmb::JumpTable>(rmb::Grid(view));
    std::atomic<std::size_t> next{0};
    std::vector<std::exception_ptr> errors(count);
    std::atomic<bool> failed{false};
    const auto work = [&]() {
        std::unique_ptr<rmb::Planner> planner;
        try {
            planner = std::make_unique<rmb::Planner>(view);
            if (jump_table) planner->share_jump_table(jump_table);
        } catch (...) {
            errors[0] = std::current_exception();
            failed = true;
            return;
        }
        for (;;) {
            const std::size_t i = next.fetch_add(1);
            if (i >= count || failed) return;
            try {
                results[i] = planner->plan(from[i], to[i], options);
            } catch (...) {
                errors[i] = std::current_exception();
                failed = true;
            }
        }
    };
    std::vector<std::thread> pool;
    pool.reserve(workers - 1);
    for (std::size_t t = 1; t < workers; ++t) pool.emplace_back(work);
    work();
    for (auto& thread : pool) thread.join();
    for (std::size_t i = 0; i < count; ++i)
        if (errors[i]) rethrow_for_query(errors[i], i);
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
    for (const auto a : rmb::all_algorithms) algorithms.append(py::make_tuple(rmb::to_string(a), rmb::describe(a)));
    m.attr("ALGORITHMS") = algorithms;
    m.attr("HEURISTICS") = py::make_tuple("euclidean", "octile");
    m.attr("DIAGONAL_RULES") = py::make_tuple("no_corner_cut", "allow", "never");

    py::class_<rmb::Options>(m, "Options")
        .def(py::init(&make_options), py::arg("algorithm") = "rmb", py::arg("n") = 3, py::arg("alpha") = 0.007,
             py::arg("heuristic") = "euclidean", py::arg("diagonal") = "no_corner_cut", py::arg("complete") = true,
             py::arg("weight") = 1.0, py::arg("record_expanded") = false)
        .def_property_readonly("algorithm", [](const rmb::Options& o) { return rmb::to_string(o.algorithm); })
        .def_readonly("n", &rmb::Options::motion_block_size)
        .def_readonly("alpha", &rmb::Options::alpha)
        .def_property_readonly("heuristic", [](const rmb::Options& o) { return rmb::to_string(o.heuristic); })
        .def_property_readonly("diagonal", [](const rmb::Options& o) { return rmb::to_string(o.diagonal); })
        .def_readonly("complete", &rmb::Options::complete)
        .def_readonly("weight", &rmb::Options::weight)
        .def_readonly("record_expanded", &rmb::Options::record_expanded);

    py::class_<rmb::Result>(m, "RawResult")
        .def_property_readonly("status", [](const rmb::Result& r) { return rmb::to_string(r.status); })
        .def_property_readonly("waypoints", [](const rmb::Result& r) { return cells_to_array(r.waypoints); })
        .def_property_readonly("expanded_cells",
                               [](const rmb::Result& r) { return cells_to_array(r.expanded_cells); })
        .def_readonly("cost", &rmb::Result::cost)
        .def_readonly("expanded", &rmb::Result::expanded)
        .def_readonly("generated", &rmb::Result::generated)
        .def_readonly("checked", &rmb::Result::checked)
        .def_readonly("time_s", &rmb::Result::time_s);

    py::class_<PyPlanner>(m, "Planner")
        .def(py::init<py::array>(), py::arg("grid"))
        .def("plan", &PyPlanner::plan, py::arg("start"), py::arg("goal"), py::arg("options"))
        .def_property_readonly("shape", &PyPlanner::shape)
        .def_property_readonly("state_bytes_per_cell", &PyPlanner::state_bytes_per_cell);

    m.def("plan", &plan_pooled, py::arg("grid"), py::arg("start"), py::arg("goal"), py::arg("options"),
          "One query with this thread's pooled search buffers for the grid's size.");
    m.def("plan_many", &plan_many, py::arg("grid"), py::arg("starts"), py::arg("goals"), py::arg("options"),
          py::arg("threads") = 0, "Many queries on one grid across threads (0 = all cores), GIL released.");

    m.def(
        "densify",
        [](const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& path) {
            return cells_to_array(rmb::densify(array_to_cells(path)));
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
