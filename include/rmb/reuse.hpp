// rmb/reuse.hpp — reusing planners, buffers and per-grid tables across
// queries, and many queries across threads:
//
//   PlannerPool     one-off queries on grids that come and go (one pool per
//                   thread): the Planners of the last few grid sizes, their
//                   jps / jps_plus tables kept while the grid is unchanged;
//   SharedPlanner   one Planner shared by threads, each call with buffers of
//                   its own, rebindable to a changed grid;
//   plan_batch      many queries on one Planner across std::threads,
//                   cancellable from the calling thread.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "planner.hpp"
#include "registry.hpp"

namespace rmb {

// Does the algorithm read a per-grid table of the Planner? (registry.hpp)
inline bool uses_grid_tables(Algorithm a) { return planner_spec(a).per_grid_table; }

// The cells a Planner's per-grid tables were built from. The tables are a
// function of the grid's shape and of which cells are blocked, and of nothing
// else: not of the memory layout (row stride) of the view they were built
// from, nor of the options (jps and jps_plus take only the no-corner-cutting
// rule). So the snapshot keeps the shape and every cell, row by row, and a
// grid matches it when its shape and cells are equal, whatever its stride.
class GridSnapshot {
  public:
    void take(const Grid& grid) {
        rows_ = grid.rows();
        cols_ = grid.cols();
        cells_.resize(grid.size());
        const auto cols = static_cast<std::size_t>(cols_);
        for (int r = 0; r < rows_; ++r) std::memcpy(cells_.data() + r * cols, grid.row_data(r), cols);
        valid_ = true;
    }
    void clear() {
        valid_ = false;
        cells_.clear();
    }
    bool valid() const { return valid_; }
    // Same shape and the same byte in every cell (a memcmp per row).
    bool matches(const Grid& grid) const {
        if (!valid_ || grid.rows() != rows_ || grid.cols() != cols_) return false;
        const auto cols = static_cast<std::size_t>(cols_);
        for (int r = 0; r < rows_; ++r)
            if (std::memcmp(grid.row_data(r), cells_.data() + r * cols, cols) != 0) return false;
        return true;
    }

  private:
    bool valid_ = false;
    int rows_ = 0, cols_ = 0;
    std::vector<std::uint8_t> cells_;
};

// The Planners of the last `size` grid sizes (by cell count) one thread
// planned on, for one-off queries: a query then allocates and clears nothing
// proportional to the grid (a new search only bumps a generation counter).
// The search state grows with what a query touches; past `max_state_bytes`
// it is freed after the query, so one large query does not pin memory.
//
// The jps / jps_plus tables of a pooled Planner are kept while a grid of
// the same shape and cells comes back (a memcmp against a snapshot,
// microseconds, instead of a rebuild, a millisecond or more); any other grid
// gets new tables. Grids over `snapshot_max_cells` keep no snapshot: their
// tables are rebuilt on every query that needs them.
//
// Not thread-safe: one pool per thread (e.g. thread_local).
class PlannerPool {
  public:
    static constexpr std::size_t size = 2;
    static constexpr std::size_t max_state_bytes = std::size_t{64} << 20;
    static constexpr std::size_t snapshot_max_cells = std::size_t{1} << 24;

    Result plan(const GridView& view, Cell start, Cell goal, const Options& options) {
        const Grid grid(view);  // throws for an empty or oversized grid before anything changes
        const bool tabled = uses_grid_tables(options.algorithm);
        auto hit = std::find_if(entries_.begin(), entries_.end(),
                                [&](const Entry& e) { return e.cells == grid.size(); });
        if (hit != entries_.end()) {
            std::rotate(hit, hit + 1, entries_.end());  // most recently used last
            Entry& entry = entries_.back();
            // Queries that read no table keep the tables as they are: the
            // snapshot still says what they were built from, and the next
            // query that reads them checks it first.
            if (!tabled || entry.snapshot.matches(grid)) {
                entry.planner->rebind_unchanged(view);
            } else {
                entry.planner->rebind(view);
                entry.snapshot.clear();
            }
        } else {
            if (entries_.size() >= size) entries_.erase(entries_.begin());
            entries_.push_back({grid.size(), std::make_unique<Planner>(view), {}});
        }
        Entry& entry = entries_.back();
        if (tabled && !entry.snapshot.valid() && grid.size() <= snapshot_max_cells) entry.snapshot.take(grid);
        Planner& planner = *entry.planner;
        Result result = planner.plan(start, goal, options);
        if (planner.state_allocated_bytes() > max_state_bytes) planner.release_buffers();
        return result;
    }

    // Over cell costs: a fresh Planner (costs are validated per query).
    static Result plan(const GridView& view, const CostView& costs, Cell start, Cell goal, const Options& options) {
        return Planner(view, costs).plan(start, goal, options);
    }

  private:
    struct Entry {
        std::size_t cells;
        std::unique_ptr<Planner> planner;
        GridSnapshot snapshot;  // valid: the planner's tables are (or will be) built from these cells
    };
    std::vector<Entry> entries_;
};

// A Planner that threads share: each call takes a Workspace of its own from
// a small pool (the grid and costs are only read), so calls run in parallel
// and never share buffers. `rebind` waits for the calls in progress.
class SharedPlanner {
  public:
    explicit SharedPlanner(const GridView& grid) : planner_(grid) {}
    SharedPlanner(const GridView& grid, const CostView& costs) : planner_(grid, costs) {}
    SharedPlanner(const GridView& codes, const CostmapModel& model) : planner_(codes, model) {}

    Result plan(Cell start, Cell goal, const Options& options) {
        std::shared_lock<std::shared_mutex> reading(rebinding_);
        Lease lease(*this);
        return planner_.plan(start, goal, options, *lease.workspace);
    }

    // Points the planner at another grid (and drops costs and tables), as Planner::rebind.
    void rebind(const GridView& grid) {
        std::unique_lock<std::shared_mutex> writing(rebinding_);
        planner_.rebind(grid);
    }
    void rebind(const GridView& grid, const CostView& costs) {
        std::unique_lock<std::shared_mutex> writing(rebinding_);
        planner_.rebind(grid, costs);
    }

    // A changed costmap or window, as Planner::update_costmap; waits for the
    // searches in progress, and the next ones for it.
    void update_costmap(const GridView& codes) {
        std::unique_lock<std::shared_mutex> writing(rebinding_);
        planner_.update_costmap(codes);
    }
    void update_costmap(const GridView& window, int row, int col) {
        std::unique_lock<std::shared_mutex> writing(rebinding_);
        planner_.update_costmap(window, row, col);
    }
    // A copy of a costmap planner's codes, as Planner::costmap_codes holds them.
    GridMatrix costmap_codes() {
        std::shared_lock<std::shared_mutex> reading(rebinding_);
        return planner_.costmap_codes();
    }

    const Planner& planner() const { return planner_; }
    // Bytes the idle workspaces hold (Workspace::allocated_bytes).
    std::size_t state_allocated_bytes() {
        std::lock_guard<std::mutex> lock(mutex_);
        std::size_t total = 0;
        for (const auto& w : idle_) total += w->allocated_bytes();
        return total;
    }

  private:
    // Workspaces kept idle; more than this are freed when returned.
    static constexpr std::size_t max_idle = 4;

    struct Lease {
        SharedPlanner& owner;
        std::unique_ptr<Workspace> workspace;
        explicit Lease(SharedPlanner& o) : owner(o), workspace(o.take()) {}
        ~Lease() { owner.give_back(std::move(workspace)); }
        Lease(const Lease&) = delete;
        Lease& operator=(const Lease&) = delete;
    };
    std::unique_ptr<Workspace> take() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (!idle_.empty()) {
                auto w = std::move(idle_.back());
                idle_.pop_back();
                return w;
            }
        }
        return std::make_unique<Workspace>();
    }
    void give_back(std::unique_ptr<Workspace> workspace) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (idle_.size() < max_idle) idle_.push_back(std::move(workspace));
    }

    Planner planner_;
    std::shared_mutex rebinding_;
    std::mutex mutex_;
    std::vector<std::unique_ptr<Workspace>> idle_;
};

// Rethrows the exception of query `index` with "query <index>: " in front of
// its message, keeping its type (OutOfGrid, BlockedCell, InvalidOption);
// other exceptions unchanged.
[[noreturn]] inline void rethrow_for_query(const std::exception_ptr& error, std::size_t index) {
    const std::string prefix = "query " + std::to_string(index) + ": ";
    try {
        std::rethrow_exception(error);
    } catch (const OutOfGrid& e) {
        throw OutOfGrid(prefix + e.what());
    } catch (const BlockedCell& e) {
        throw BlockedCell(prefix + e.what());
    } catch (const InvalidOption& e) {
        throw InvalidOption(prefix + e.what());
    }
}

// Most threads plan_batch starts per core.
inline constexpr std::size_t max_batch_threads_per_core = 4;

// Query i from starts[i] to goals[i] on `planner`, across `threads`
// std::threads (0 = one per core, at most max_batch_threads_per_core per
// core, never more than the queries). The Planner is shared read-only (its
// per-grid tables are built once, by the first query that needs them); each
// thread owns one Workspace and takes queries one at a time, so uneven
// queries balance. A query's result does not depend on the thread that ran
// it: the results equal one-by-one Planner::plan calls.
//
// The calling thread runs no query: it calls `keep_going()` every `poll`
// while the threads work. When that returns false, the batch is cancelled:
// the searches in progress stop within a checkpoint of limits.hpp (status
// cancelled), no further query starts (its status is cancelled too), every
// thread is joined and the results so far are returned. Options::cancel,
// when set, cancels the batch the same way. A thread the system cannot
// start is not used; if none can be, the calling thread runs the queries
// (and is not polled). The first query that threw is rethrown (naming the
// query, rethrow_for_query) once every thread is joined.
template <class KeepGoing>
std::vector<Result> plan_batch(const Planner& planner, const std::vector<Cell>& starts,
                               const std::vector<Cell>& goals, const Options& options, std::size_t threads,
                               KeepGoing&& keep_going, std::chrono::milliseconds poll = std::chrono::milliseconds(20)) {
    if (starts.size() != goals.size())
        throw InvalidOption("starts and goals differ in length: " + std::to_string(starts.size()) + " and " +
                            std::to_string(goals.size()));
    options.validate();
    const std::size_t count = starts.size();
    std::vector<Result> results(count);
    if (count == 0) return results;
    const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
    std::size_t workers = threads > 0 ? threads : cores;
    workers = std::max<std::size_t>(1, std::min({workers, count, max_batch_threads_per_core * cores}));

    std::atomic<bool> cancel{false};
    Options batch_options = options;
    batch_options.cancel = &cancel;
    const std::atomic<bool>* caller_cancel = options.cancel;
    const auto stopped = [&] {
        return cancel.load(std::memory_order_relaxed) ||
               (caller_cancel != nullptr && caller_cancel->load(std::memory_order_relaxed));
    };

    std::atomic<std::size_t> next{0};
    std::atomic<bool> failed{false};
    std::vector<std::exception_ptr> errors(count);           // one slot per query
    std::vector<std::exception_ptr> worker_errors(workers);  // one slot per thread
    std::mutex mutex;
    std::condition_variable done;
    std::size_t finished = 0;
    const auto work = [&](std::size_t worker) {
        try {
            Workspace workspace;
            for (;;) {
                const std::size_t i = next.fetch_add(1);
                if (i >= count || failed) break;
                if (stopped()) {
                    cancel = true;  // so the searches in progress see it too
                    results[i].status = Status::cancelled;
                    results[i].cost = results[i].weighted_cost = std::numeric_limits<double>::infinity();
                    continue;  // mark the rest cancelled
                }
                try {
                    results[i] = planner.plan(starts[i], goals[i], batch_options, workspace);
                } catch (...) {
                    errors[i] = std::current_exception();
                    failed = true;
                }
            }
        } catch (...) {  // e.g. std::bad_alloc outside a query
            worker_errors[worker] = std::current_exception();
            failed = true;
        }
        std::lock_guard<std::mutex> lock(mutex);
        ++finished;
        done.notify_all();
    };

    std::vector<std::thread> pool;
    pool.reserve(workers);
    for (std::size_t t = 0; t < workers; ++t) {
        try {
            pool.emplace_back(work, t);
        } catch (const std::system_error&) {
            break;  // no more threads to be had: run with those started
        }
    }
    if (pool.empty()) {
        work(0);
    } else {
        std::unique_lock<std::mutex> lock(mutex);
        while (!done.wait_for(lock, poll, [&] { return finished == pool.size(); })) {
            lock.unlock();
            bool go_on = true;
            try {
                go_on = keep_going() && !stopped();
            } catch (...) {
                go_on = false;
            }
            if (!go_on) cancel = true;
            lock.lock();
        }
    }
    for (auto& thread : pool) thread.join();
    for (std::size_t i = 0; i < count; ++i)
        if (errors[i]) rethrow_for_query(errors[i], i);
    for (const auto& error : worker_errors)
        if (error) std::rethrow_exception(error);
    return results;
}

}  // namespace rmb
