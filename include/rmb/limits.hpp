// rmb/limits.hpp — bounded and cancellable search: the one check every
// search loop makes against Options::max_expansions, Options::time_limit_s
// and Options::cancel (or Options::interrupt).
//
//   SearchLimits limits(options);
//   ... per expansion, before expanding a node:
//   if (limits.reached(result.expanded, result.status)) return result;  // no path
//
// The cost per expansion is one integer compare. The clock and the
// cancellation flag are read only at checkpoints, every `check_interval`
// expansions (and at the first), so a time limit or a cancellation is acted
// on within that many expansions; an expansion limit is exact: a search
// stopped by it expanded exactly max_expansions nodes. The time counted is
// the search's own, from the construction of the SearchLimits (a per-grid
// table a query builds first, jps_plus's jump table, is not counted).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <limits>

#include "registry.hpp"  // Options

namespace rmb {

class SearchLimits {
  public:
    static constexpr std::int64_t check_interval = 1024;

    RMB_INLINE explicit SearchLimits(const Options& options)
        : max_expansions_(options.max_expansions),
          time_limit_s_(options.time_limit_s),
          cancel_(options.cancel),
          interrupt_(options.interrupt),
          polled_(options.cancel != nullptr || options.interrupt != nullptr || options.time_limit_s > 0.0) {
        next_ = polled_ ? 0 : (max_expansions_ > 0 ? max_expansions_ : never);
        if (time_limit_s_ > 0.0) start_clock();
    }

    // Is the search to stop before expanding another node, `expanded` nodes
    // expanded so far? Then `status` says why.
    bool reached(std::int64_t expanded, Status& status) {
        if (expanded < next_) return false;
        return check(expanded, status);
    }

  private:
    static constexpr std::int64_t never = std::numeric_limits<std::int64_t>::max();

    // Out of line: a search without a time limit pays no clock read and no call.
    RMB_NOINLINE void start_clock() { start_ = std::chrono::steady_clock::now(); }

    RMB_NOINLINE bool check(std::int64_t expanded, Status& status) {
        if (max_expansions_ > 0 && expanded >= max_expansions_) {
            status = Status::expansion_limit;
            return true;
        }
        if ((cancel_ != nullptr && cancel_->load(std::memory_order_relaxed)) ||
            (interrupt_ != nullptr && interrupt_->load(std::memory_order_relaxed))) {
            status = Status::cancelled;
            return true;
        }
        if (time_limit_s_ > 0.0 &&
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() >= time_limit_s_) {
            status = Status::time_limit;
            return true;
        }
        next_ = polled_ ? expanded + check_interval : never;
        if (max_expansions_ > 0 && max_expansions_ < next_) next_ = max_expansions_;
        return false;
    }

    std::int64_t max_expansions_;
    double time_limit_s_;
    const std::atomic<bool>* cancel_;
    const std::atomic<bool>* interrupt_;
    bool polled_;  // a clock or flag to read at checkpoints
    std::int64_t next_;
    std::chrono::steady_clock::time_point start_{};
};

}  // namespace rmb
