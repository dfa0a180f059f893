// rmbcore._core — the pybind11 binding of the header-only core in include/rmb/.
// The only file that knows about Python. Grids arrive as numpy arrays of one
// byte per cell (bool, uint8 or int8) with unit column stride; they are
// viewed, never copied (the Python layer converts anything else). The GIL is
// released while a search runs.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <rmb/astar.hpp>
#include <rmb/distance.hpp>
#include <rmb/reuse.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <csignal>
#ifndef _WIN32
#include <dlfcn.h>
#endif
#include <memory>
#include <cstring>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace py = pybind11;

namespace {

using GridMap = Eigen::Map<const rmb::GridMatrix, 0, Eigen::OuterStride<>>;
using CostMap = Eigen::Map<const rmb::CostMatrix, 0, Eigen::OuterStride<>>;

// The row stride, in elements, of a 2-D array whose columns are adjacent in memory (row-major,
// rows possibly padded); throws InvalidOption naming `what` otherwise. A dimension of length 1 has
// no stride to check (numpy calls a 1-row array contiguous whatever its row stride).
py::ssize_t row_stride(const py::array& array, py::ssize_t itemsize, const std::string& what) {
    const bool columns_adjacent = array.shape(1) <= 1 || array.strides(1) == itemsize;
    const bool rows_apart = array.shape(0) <= 1 ||
                            (array.strides(0) % itemsize == 0 && array.strides(0) >= array.shape(1) * itemsize);
    if (!columns_adjacent || !rows_apart)
        throw rmb::InvalidOption("the native " + what + " must be row-major with unit column stride");
    return array.shape(0) <= 1 ? std::max<py::ssize_t>(array.shape(1), 1) : array.strides(0) / itemsize;
}

// Checks a numpy array is a 2-D one-byte grid with unit column stride and
// returns a view over its memory.
GridMap grid_view(const py::array& array) {
    if (array.ndim() != 2)
        throw rmb::InvalidOption("the grid must be 2-D, got " + std::to_string(array.ndim()) + " dimensions");
    if (array.itemsize() != 1 || (array.dtype().kind() != 'b' && array.dtype().kind() != 'u' &&
                                  array.dtype().kind() != 'i'))
        throw rmb::InvalidOption("the native grid must be bool, uint8 or int8, got dtype " +
                                 std::string(py::str(array.dtype())));
    return GridMap(static_cast<const std::uint8_t*>(array.data()), array.shape(0), array.shape(1),
                   Eigen::OuterStride<>(row_stride(array, 1, "grid")));
}

// Checks a numpy array is a 2-D uint8 array of costmap codes with unit
// column stride and returns a view over its memory.
GridMap code_view(const py::array& array, const char* what) {
    if (array.ndim() != 2)
        throw rmb::InvalidOption(std::string("the ") + what + " must be 2-D, got " + std::to_string(array.ndim()) +
                                 " dimensions");
    if (!array.dtype().is(py::dtype::of<std::uint8_t>()))
        throw rmb::InvalidOption(std::string("the native ") + what + " must be uint8 codes, got dtype " +
                                 std::string(py::str(array.dtype())));
    return GridMap(static_cast<const std::uint8_t*>(array.data()), array.shape(0), array.shape(1),
                   Eigen::OuterStride<>(row_stride(array, 1, what)));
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
    return CostMap(static_cast<const float*>(array.data()), array.shape(0), array.shape(1),
                   Eigen::OuterStride<>(row_stride(array, sizeof(float), "costs")));
}

// A cancellation flag Python holds and sets from any thread (rmbcore.CancelToken):
// a search given it reads it at the checkpoints of limits.hpp (docs/design.md §3, "Status").
struct CancelToken {
    std::atomic<bool> flag{false};
};

// `options` with the token's flag as its cancellation flag (none: `options` as they are).
rmb::Options with_cancel(const rmb::Options& options, const CancelToken* token) {
    rmb::Options copy = options;
    if (token != nullptr) copy.cancel = &token->flag;
    return copy;
}

// Ctrl-C during one search of the main thread (plan, Planner.plan; docs/design.md §3, "Status").
// The search runs with the GIL released, so Python's SIGINT handler only runs once it ends. While
// the main thread searches, a C handler chained before Python's (which it then calls) sets the
// search's interrupt flag (Options::interrupt, its own: a CancelToken the caller gave is never
// written, so a token shared with other threads' searches is neither set nor cleared by Ctrl-C).
// The search stops at its next checkpoint and, the GIL taken back, the pending KeyboardInterrupt
// is raised. The handler goes in over Python's own C handler only (one that chains to
// no other, so no chain loops back to it; never over SIG_DFL, SIG_IGN or another library's, which
// may chain to it anyway): when the main thread searches, looked at with sigaction before each
// search (a system call, about a microsecond), since Python's signal.signal puts its own back at
// any time. It is armed only while Python's SIGINT handler is signal.default_int_handler, the one
// that raises KeyboardInterrupt: a handler of the program's own (one that logs and goes on) is left
// to run after the search, which is not cut short.
#ifndef _WIN32
std::atomic<bool> sigint_armed{false};                    // the main thread is searching
std::atomic<bool> sigint_flag{false};                     // its search's interrupt flag
struct sigaction sigint_previous {};                      // Python's handler
unsigned long main_thread_ident = 0;
py::object* python_getsignal = nullptr;                   // signal.getsignal (kept for the process)
py::object* python_default_int_handler = nullptr;         // signal.default_int_handler

void on_sigint(int sig, siginfo_t* info, void* context) {
    if (sigint_armed.load()) sigint_flag.store(true);
    if (sigint_previous.sa_flags & SA_SIGINFO)
        sigint_previous.sa_sigaction(sig, info, context);
    else if (sigint_previous.sa_handler != SIG_DFL && sigint_previous.sa_handler != SIG_IGN)
        sigint_previous.sa_handler(sig);
}

// Is `handler` code of the Python interpreter itself (its signal module's handler)?
bool in_python(void* handler) {
    Dl_info where{}, python{};
    return dladdr(handler, &where) != 0 && dladdr(reinterpret_cast<void*>(&PyErr_CheckSignals), &python) != 0 &&
           where.dli_fbase == python.dli_fbase;
}

bool sigint_handler_installed() {  // the GIL held
    if (!(*python_getsignal)(SIGINT).is(*python_default_int_handler)) return false;
    struct sigaction current {};
    if (sigaction(SIGINT, nullptr, &current) != 0) return false;
    if (current.sa_flags & SA_SIGINFO) {
        if (current.sa_sigaction == &on_sigint) return true;
        return false;  // not Python's
    }
    if (current.sa_handler == SIG_DFL || current.sa_handler == SIG_IGN ||
        !in_python(reinterpret_cast<void*>(current.sa_handler)))
        return false;
    sigint_previous = current;
    struct sigaction ours = current;
    ours.sa_sigaction = &on_sigint;
    ours.sa_flags = current.sa_flags | SA_SIGINFO;
    return sigaction(SIGINT, &ours, nullptr) == 0;
}

// Points `options.interrupt` at the flag SIGINT sets, for one search; the GIL held.
class SigintCancels {
  public:
    explicit SigintCancels(rmb::Options& options) {
        if (PyThread_get_thread_ident() != main_thread_ident || !sigint_handler_installed()) return;
        sigint_flag.store(false);
        options.interrupt = &sigint_flag;
        armed_ = true;
        sigint_armed.store(true);
    }
    SigintCancels(const SigintCancels&) = delete;
    SigintCancels& operator=(const SigintCancels&) = delete;
    ~SigintCancels() {
        if (armed_) sigint_armed.store(false);
    }
    // After the search, the GIL held: raises the KeyboardInterrupt of a SIGINT that stopped it.
    void raise_if_interrupted() {
        if (!armed_) return;
        armed_ = false;
        sigint_armed.store(false);
        if (sigint_flag.exchange(false) && PyErr_CheckSignals() != 0) throw py::error_already_set();
    }

  private:
    bool armed_ = false;
};
#else
class SigintCancels {  // Windows: Ctrl-C is acted on when the search ends
  public:
    explicit SigintCancels(rmb::Options&) {}
    void raise_if_interrupted() {}
};
#endif

rmb::Options make_options(const std::string& algorithm, int n, double alpha, const std::string& heuristic,
                          const std::string& diagonal, bool complete, double weight, bool record_expanded,
                          const std::string& successors, long long max_expansions, double time_limit_s,
                          const std::string& open_list, int corridor) {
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
    options.open_list = rmb::from_string<rmb::OpenListKind>(open_list);
    options.corridor = corridor;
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

std::unique_ptr<rmb::SharedPlanner> make_shared_planner(const GridMap& grid, const std::optional<CostMap>& costs) {
    if (costs) return std::make_unique<rmb::SharedPlanner>(grid, *costs);
    return std::make_unique<rmb::SharedPlanner>(grid);
}

// A planner bound to one numpy grid (and its costs), keeping the arrays
// alive; threads may share it (rmb::SharedPlanner), the GIL released while
// a search runs. `rebind` points it at another grid (and costs).
class PyPlanner {
  public:
    PyPlanner(py::array grid, py::object costs) : array_(std::move(grid)), costs_(std::move(costs)) {
        planner_ = make_shared_planner(grid_view(array_), cost_view(costs_));
    }
    // A costmap planner: the core copies the codes (one byte per cell).
    PyPlanner(const py::array& codes, double cost_travel_multiplier, int unknown) {
        rmb::CostmapModel model;
        model.cost_travel_multiplier = cost_travel_multiplier;
        model.unknown = unknown;
        planner_ = std::make_unique<rmb::SharedPlanner>(code_view(codes, "costmap"), model);
    }
    // A changed costmap, or the window of it from (row, col) on. Waits for
    // the searches running on this planner, and they for it.
    void update_costmap(const py::array& codes, long long row, long long col, bool window) {
        const GridMap view = code_view(codes, window ? "costmap window" : "costmap");
        py::gil_scoped_release release;  // waits for the searches in progress
        if (window) {
            const auto narrow = [](long long v) {
                return static_cast<int>(v < INT_MIN ? INT_MIN : (v > INT_MAX ? INT_MAX : v));
            };
            planner_->update_costmap(view, narrow(row), narrow(col));
        } else {
            planner_->update_costmap(view);
        }
    }
    bool is_costmap() const { return planner_->planner().is_costmap(); }
    // A copy of the costmap as the planner holds it (codes 0..252 free, 254 blocked).
    py::array_t<std::uint8_t> costmap_codes() {
        rmb::GridMatrix codes;
        {
            py::gil_scoped_release release;
            codes = planner_->costmap_codes();
        }
        py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(codes.rows()), static_cast<py::ssize_t>(codes.cols())});
        std::memcpy(out.mutable_data(), codes.data(), static_cast<std::size_t>(codes.size()));
        return out;
    }

    rmb::Result plan(std::pair<long long, long long> start, std::pair<long long, long long> goal,
                     const rmb::Options& options, const CancelToken* cancel) {
        rmb::Options bounded = with_cancel(options, cancel);
        SigintCancels sigint(bounded);
        rmb::Result result;
        {
            py::gil_scoped_release release;
            result = planner_->plan(to_cell(start), to_cell(goal), bounded);
        }
        sigint.raise_if_interrupted();
        return result;
    }
    void rebind(py::array grid, py::object costs) {
        const GridMap view = grid_view(grid);
        const std::optional<CostMap> cost = cost_view(costs);
        {
            py::gil_scoped_release release;  // waits for the searches in progress
            if (cost) planner_->rebind(view, *cost);
            else planner_->rebind(view);
        }
        array_ = std::move(grid);
        costs_ = std::move(costs);
    }
    py::tuple shape() const { return py::make_tuple(planner_->planner().grid().rows(), planner_->planner().grid().cols()); }
    bool has_costs() const { return planner_->planner().has_costs(); }
    std::size_t state_bytes_per_cell() const { return rmb::Planner::state_bytes_per_cell(); }
    std::size_t state_allocated_bytes() { return planner_->state_allocated_bytes(); }

  private:
    py::array array_;
    py::object costs_;
    std::unique_ptr<rmb::SharedPlanner> planner_;
};

// plan() without a Planner object: this thread's rmb::PlannerPool.
rmb::Result plan_pooled(const py::array& grid, std::pair<long long, long long> start,
                        std::pair<long long, long long> goal, const rmb::Options& options, const py::object& costs,
                        const CancelToken* cancel) {
    const GridMap view = grid_view(grid);
    const std::optional<CostMap> cost = cost_view(costs);
    rmb::Options bounded = with_cancel(options, cancel);
    SigintCancels sigint(bounded);
    rmb::Result result;
    {
        py::gil_scoped_release release;
        thread_local rmb::PlannerPool pool;
        result = cost ? rmb::PlannerPool::plan(view, *cost, to_cell(start), to_cell(goal), bounded)
                      : pool.plan(view, to_cell(start), to_cell(goal), bounded);
    }
    sigint.raise_if_interrupted();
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

// Many queries on one grid: rmb::plan_batch with the GIL released. The
// calling thread checks for signals every 20 ms; a KeyboardInterrupt (or
// any exception a signal handler raises) cancels the batch, which joins its
// threads, and is then raised. A set `cancel` token cancels the batch too
// (rmb::plan_batch's Options::cancel), without an exception.
std::vector<rmb::Result> plan_many(const py::array& grid,
                                   const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& starts,
                                   const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& goals,
                                   const rmb::Options& options, long long threads, const py::object& costs,
                                   const CancelToken* cancel) {
    const GridMap view = grid_view(grid);
    const std::vector<rmb::Cell> from = cells_of(starts, "starts"), to = cells_of(goals, "goals");
    if (threads < 0 || threads > 4096)
        throw rmb::InvalidOption("threads must be between 0 (all cores) and 4096, got " + std::to_string(threads));
    const std::optional<CostMap> cost = cost_view(costs);
    const rmb::Planner planner = cost ? rmb::Planner(view, *cost) : rmb::Planner(view);
    bool interrupted = false;
    std::vector<rmb::Result> results;
    {
        py::gil_scoped_release release;
        results = rmb::plan_batch(planner, from, to, with_cancel(options, cancel), static_cast<std::size_t>(threads), [&] {
            if (interrupted) return false;  // the error stays set until raised below
            py::gil_scoped_acquire acquire;
            interrupted = PyErr_CheckSignals() != 0;
            return !interrupted;
        });
    }
    if (interrupted) throw py::error_already_set();
    return results;
}

// The distance transform and nav2's inflation codes (distance.hpp), GIL released.

// A 2-D one-byte array with unit column stride (bool, uint8 or int8) as rows
// of bytes; `what` names it in the error.
rmb::ByteRows byte_rows(const py::array& array, const std::string& what) {
    if (array.ndim() != 2)
        throw rmb::InvalidOption("the " + what + " must be 2-D, got " + std::to_string(array.ndim()) + " dimensions");
    if (array.itemsize() != 1 || (array.dtype().kind() != 'b' && array.dtype().kind() != 'u' &&
                                  array.dtype().kind() != 'i'))
        throw rmb::InvalidOption("the native " + what + " must be bool, uint8 or int8, got dtype " +
                                 std::string(py::str(array.dtype())));
    return {static_cast<const std::uint8_t*>(array.data()), row_stride(array, 1, what)};
}

// byte_rows of an optional array of the grid's shape.
std::optional<rmb::ByteRows> optional_rows(const py::object& value, const py::array& grid, const std::string& what) {
    if (value.is_none()) return std::nullopt;
    const auto array = py::reinterpret_borrow<py::array>(value);
    const rmb::ByteRows rows = byte_rows(array, what);
    if (array.shape(0) != grid.shape(0) || array.shape(1) != grid.shape(1))
        throw rmb::InvalidOption("the " + what + " has shape (" + std::to_string(array.shape(0)) + ", " +
                                 std::to_string(array.shape(1)) + "), the grid (" + std::to_string(grid.shape(0)) +
                                 ", " + std::to_string(grid.shape(1)) + ")");
    return rows;
}

py::array_t<double> squared_distance_transform(const py::array& blocked) {
    const rmb::ByteRows rows = byte_rows(blocked, "grid");
    const py::ssize_t h = blocked.shape(0), w = blocked.shape(1);
    py::array_t<double> out({h, w});
    double* data = out.mutable_data();
    py::gil_scoped_release release;
    rmb::squared_distance_transform(h, w, rows, data);
    return out;
}

py::array_t<bool> within_squared_distance(const py::array& blocked, std::int64_t max_squared) {
    const rmb::ByteRows rows = byte_rows(blocked, "grid");
    if (max_squared < 0) throw rmb::InvalidOption("max_squared must be >= 0, got " + std::to_string(max_squared));
    const py::ssize_t h = blocked.shape(0), w = blocked.shape(1);
    py::array_t<bool> out({h, w});
    auto* data = reinterpret_cast<std::uint8_t*>(out.mutable_data());
    py::gil_scoped_release release;
    rmb::within_squared_distance(h, w, rows, max_squared, data);
    return out;
}

using ByteVector = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;

py::array_t<std::uint8_t> inflation_codes(const py::array& occupancy, const py::object& unknown,
                                          const py::object& static_values, const py::object& static_codes,
                                          const ByteVector& table, std::int64_t reach, double resolution,
                                          double inscribed, double inflation, double scaling, double touch,
                                          bool inflate_unknown) {
    rmb::CostmapLayers layers;
    layers.occupancy = byte_rows(occupancy, "occupancy");
    const auto unknown_rows = optional_rows(unknown, occupancy, "unknown mask");
    const auto static_rows = optional_rows(static_values, occupancy, "static layer");
    std::optional<ByteVector> static_table;
    if (static_rows) {
        static_table = static_codes.cast<ByteVector>();
        if (static_table->ndim() != 1 || static_table->size() != 256)
            throw rmb::InvalidOption("the static layer's codes must be 256 values, got " +
                                     std::to_string(static_table->size()));
        layers.static_values = &*static_rows;
        layers.static_codes = static_table->data();
    }
    if (unknown_rows) layers.unknown = &*unknown_rows;
    layers.inflate_unknown = inflate_unknown;
    if (table.ndim() != 1 || table.size() < 1)
        throw rmb::InvalidOption("the inflation code table must be 1-D and non-empty");
    if (reach < 0) throw rmb::InvalidOption("reach must be >= 0, got " + std::to_string(reach));
    rmb::InflationRule rule;
    rule.table = table.data();
    rule.table_size = table.size();
    rule.reach = reach;
    rule.resolution = resolution;
    rule.inscribed = inscribed;
    rule.inflation = inflation;
    rule.scaling = scaling;
    rule.touch = touch;
    const py::ssize_t h = occupancy.shape(0), w = occupancy.shape(1);
    py::array_t<std::uint8_t> out({h, w});
    std::uint8_t* data = out.mutable_data();
    py::gil_scoped_release release;
    rmb::inflation_codes(h, w, layers, rule, data);
    return out;
}

py::tuple traversal_from_codes(const py::array& codes, const ByteVector& blocked_of,
                               const py::array_t<float, py::array::c_style | py::array::forcecast>& cost_of) {
    const rmb::ByteRows rows = byte_rows(codes, "costmap codes");
    if (blocked_of.ndim() != 1 || blocked_of.size() != 256 || cost_of.ndim() != 1 || cost_of.size() != 256)
        throw rmb::InvalidOption("the code tables must have 256 entries each");
    const py::ssize_t h = codes.shape(0), w = codes.shape(1);
    py::array_t<bool> grid({h, w});
    py::array_t<float> costs({h, w});
    auto* grid_data = reinterpret_cast<std::uint8_t*>(grid.mutable_data());
    float* cost_data = costs.mutable_data();
    {
        py::gil_scoped_release release;
        rmb::traversal_from_codes(h, w, rows, blocked_of.data(), cost_of.data(), grid_data, cost_data);
    }
    return py::make_tuple(grid, costs);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
    m.doc() = "rmbcore native core: RMB A*, A*, Dijkstra, BFS and DFS on occupancy grids";
#ifndef _WIN32
    main_thread_ident = py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();
    const py::module_ signal_module = py::module_::import("signal");
    python_getsignal = new py::object(signal_module.attr("getsignal"));  // never freed: lives as the process
    python_default_int_handler = new py::object(signal_module.attr("default_int_handler"));
#endif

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
    m.attr("OPEN_LISTS") = py::tuple(py::cast(rmb::choices(rmb::Option::open_list)));
    m.attr("PLANNERS") = planner_rows();
    m.attr("OPTIONS") = option_rows();
    py::list every_reads, radix;
    for (const auto& spec : rmb::option_specs)
        if (rmb::every_planner_reads & rmb::option_bit(spec.option)) every_reads.append(std::string(spec.name));
    for (const auto& spec : rmb::planner_specs)
        if (rmb::takes_radix(spec.algorithm)) radix.append(std::string(spec.name));
    m.attr("EVERY_PLANNER_READS") = py::tuple(every_reads);
    m.attr("RADIX_ALGORITHMS") = py::tuple(radix);

    const rmb::Options defaults{};
    py::class_<rmb::Options>(m, "Options")
        .def(py::init(&make_options), py::arg("algorithm") = rmb::to_string(defaults.algorithm),
             py::arg("n") = defaults.motion_block_size, py::arg("alpha") = defaults.alpha,
             py::arg("heuristic") = rmb::to_string(defaults.heuristic),
             py::arg("diagonal") = rmb::to_string(defaults.diagonal), py::arg("complete") = defaults.complete,
             py::arg("weight") = defaults.weight, py::arg("record_expanded") = defaults.record_expanded,
             py::arg("successors") = rmb::to_string(defaults.successors),
             py::arg("max_expansions") = defaults.max_expansions, py::arg("time_limit_s") = defaults.time_limit_s,
             py::arg("open_list") = rmb::to_string(defaults.open_list), py::arg("corridor") = defaults.corridor)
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
        .def_readonly("time_limit_s", &rmb::Options::time_limit_s)
        .def_property_readonly("open_list", [](const rmb::Options& o) { return rmb::to_string(o.open_list); })
        .def_readonly("corridor", &rmb::Options::corridor);

    py::class_<CancelToken>(m, "CancelToken", "A thread-safe cancellation flag; see rmbcore.CancelToken.")
        .def(py::init<>())
        .def("cancel", [](CancelToken& t) { t.flag.store(true); }, "Stop the searches given this token.")
        .def("reset", [](CancelToken& t) { t.flag.store(false); }, "Clear the flag, for the next searches.")
        .def_property_readonly("cancelled", [](const CancelToken& t) { return t.flag.load(); });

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
        .def_readonly("time_s", &rmb::Result::time_s)
        .def_readonly("search_time_s", &rmb::Result::search_time_s);

    py::class_<PyPlanner>(m, "Planner")
        .def(py::init<py::array, py::object>(), py::arg("grid"), py::arg("costs") = py::none())
        .def(py::init<const py::array&, double, int>(), py::arg("codes"), py::arg("cost_travel_multiplier"),
             py::arg("unknown"))
        .def("plan", &PyPlanner::plan, py::arg("start"), py::arg("goal"), py::arg("options"),
             py::arg("cancel") = nullptr)
        .def("update_costmap", &PyPlanner::update_costmap, py::arg("codes"), py::arg("row"), py::arg("col"),
             py::arg("window"))
        .def_property_readonly("is_costmap", &PyPlanner::is_costmap)
        .def("costmap_codes", &PyPlanner::costmap_codes)
        .def("rebind", &PyPlanner::rebind, py::arg("grid"), py::arg("costs") = py::none())
        .def_property_readonly("shape", &PyPlanner::shape)
        .def_property_readonly("has_costs", &PyPlanner::has_costs)
        .def_property_readonly("state_bytes_per_cell", &PyPlanner::state_bytes_per_cell)
        .def_property_readonly("state_allocated_bytes", &PyPlanner::state_allocated_bytes);

    m.def(
        "check", [](const rmb::Options& options, bool has_costs) { rmb::check(options, has_costs); },
        py::arg("options"), py::arg("has_costs") = false,
        "Raise InvalidOptionError when the options' planner cannot plan with them (registry.hpp).");

    m.def("plan", &plan_pooled, py::arg("grid"), py::arg("start"), py::arg("goal"), py::arg("options"),
          py::arg("costs") = py::none(), py::arg("cancel") = nullptr,
          "One query with this thread's pooled search buffers for the grid's size.");
    m.def("plan_many", &plan_many, py::arg("grid"), py::arg("starts"), py::arg("goals"), py::arg("options"),
          py::arg("threads") = 0, py::arg("costs") = py::none(), py::arg("cancel") = nullptr, "Many queries on one grid across threads (0 = all cores), GIL released.");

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
    m.def("squared_distance_transform", &squared_distance_transform, py::arg("blocked"),
          "Exact squared Euclidean distance (cells) from every cell to the nearest non-zero one, float64; "
          "inf everywhere when none is (distance.hpp).");
    m.def("within_squared_distance", &within_squared_distance, py::arg("blocked"), py::arg("max_squared"),
          "bool grid: is the squared distance to the nearest non-zero cell at most max_squared?");
    m.def("inflation_codes", &inflation_codes, py::arg("occupancy"), py::arg("unknown"), py::arg("static_values"),
          py::arg("static_codes"), py::arg("table"), py::arg("reach"), py::arg("resolution"), py::arg("inscribed"),
          py::arg("inflation"), py::arg("scaling"), py::arg("touch"), py::arg("inflate_unknown"),
          "nav2's static and inflation layers as uint8 codes (rmbcore.costmap; distance.hpp).");
    m.def("traversal_from_codes", &traversal_from_codes, py::arg("codes"), py::arg("blocked_of"), py::arg("cost_of"),
          "(bool grid, float32 costs) of a costmap's codes from tables of the 256 codes (rmbcore.traversal_costs).");
}
