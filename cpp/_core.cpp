// rmbcore._core — the pybind11 binding of the header-only core in include/rmb/.
// The only file that knows about Python. Grids arrive as numpy arrays of one
// byte per cell (bool, uint8 or int8) with unit column stride; they are
// viewed, never copied (the Python layer converts anything else). The GIL is
// released while a search runs.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <rmb/astar.hpp>

#include <memory>
#include <string>
#include <utility>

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
