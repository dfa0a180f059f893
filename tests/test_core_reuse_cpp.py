"""The C++ interface of bounds and reuse, compiled warning-free (-Wall -Wextra -Wpedantic -Werror):

* Options::cancel set from another thread stops a search with status cancelled;
* rmb::PlannerPool gives a reshaped grid (same bytes, other shape) tables of its own;
* rmb::plan_batch cancelled by its keep_going hook returns with every query
  either planned or cancelled, its threads joined.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

SOURCE = r"""
#include <rmb/astar.hpp>
#include <rmb/reuse.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#define CHECK(x) do { if (!(x)) { std::printf("FAILED %s line %d\n", #x, __LINE__); return 1; } } while (0)

int main() {
    // A large open grid: dijkstra corner to corner expands every cell.
    rmb::GridMatrix big = rmb::GridMatrix::Zero(1500, 1500);
    rmb::Planner planner(big);
    rmb::Options options;
    options.algorithm = rmb::Algorithm::dijkstra;
    const rmb::Result full = planner.plan({0, 0}, {1499, 1499}, options);
    CHECK(full.found() && full.expanded > 1000000);

    std::atomic<bool> cancel{true};  // already set: stopped at the first checkpoint
    options.cancel = &cancel;
    rmb::Result r = planner.plan({0, 0}, {1499, 1499}, options);
    CHECK(r.status == rmb::Status::cancelled && !r && r.waypoints.empty() && r.expanded == 0);
    CHECK(rmb::to_string(r.status) == "cancelled");

    cancel = false;  // set from another thread while the search runs
    std::thread setter([&] { std::this_thread::sleep_for(std::chrono::milliseconds(5)); cancel = true; });
    r = planner.plan({0, 0}, {1499, 1499}, options);
    setter.join();
    // Either it finished within 5 ms (a fast machine) or it was cancelled; never a partial path.
    CHECK(r.found() ? r.cost == full.cost : (r.status == rmb::Status::cancelled && r.waypoints.empty()));
    options.cancel = nullptr;

    options.max_expansions = 10;
    r = planner.plan({0, 0}, {1499, 1499}, options);
    CHECK(r.status == rmb::Status::expansion_limit && r.expanded == 10);
    options.max_expansions = 0;

    // A pooled planner's tables do not survive a reshape of the same bytes.
    rmb::GridMatrix wide = rmb::GridMatrix::Zero(3, 300);
    rmb::PlannerPool pool;
    rmb::Options jps;
    jps.algorithm = rmb::Algorithm::jps_plus;
    CHECK(pool.plan(wide, {0, 0}, {2, 299}, jps).found());
    const Eigen::Map<const rmb::GridMatrix> tall(wide.data(), 300, 3);
    r = pool.plan(tall, {0, 0}, {299, 2}, jps);
    rmb::Options astar;
    astar.algorithm = rmb::Algorithm::astar;
    CHECK(r.found() && std::abs(r.cost - rmb::plan(tall, {0, 0}, {299, 2}, astar).cost) < 1e-9);

    // plan_batch: a hook that gives up at once cancels the batch.
    std::vector<rmb::Cell> starts(200, rmb::Cell{0, 0}), goals(200, rmb::Cell{1499, 1499});
    int polls = 0;
    const auto results = rmb::plan_batch(planner, starts, goals, options, 2, [&] { ++polls; return false; },
                                         std::chrono::milliseconds(1));
    CHECK(results.size() == 200);
    std::size_t cancelled = 0;
    for (const auto& x : results) {
        CHECK(x.found() || (x.status == rmb::Status::cancelled && x.waypoints.empty()));
        cancelled += x.status == rmb::Status::cancelled;
    }
    CHECK(polls >= 1 && cancelled >= 190);
    // And a batch left alone equals one-by-one plans.
    std::vector<rmb::Cell> s2{{0, 0}, {5, 5}}, g2{{10, 10}, {5, 9}};
    const auto two = rmb::plan_batch(planner, s2, g2, options, 2, [] { return true; });
    CHECK(two[0].cost == planner.plan(s2[0], g2[0], options).cost && two[1].cost == 4.0);
    std::printf("ok\n");
    return 0;
}
"""


def test_bounds_cancel_and_reuse_from_cpp(tmp_path: Path, cxx_command: list[str]) -> None:
    source = tmp_path / "reuse.cpp"
    source.write_text(SOURCE)
    exe = tmp_path / "reuse"
    build = subprocess.run([*cxx_command, "-pthread", str(source), "-o", str(exe)], capture_output=True, text=True)
    assert build.returncode == 0, build.stderr[-3000:]
    run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0 and run.stdout.strip() == "ok", run.stdout + run.stderr
