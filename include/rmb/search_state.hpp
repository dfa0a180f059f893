// rmb/search_state.hpp — per-cell search state (g, parent, seen/closed) and the
// OPEN list, written once for every planner.
//
// The state is sized to the grid once and reused across queries: a generation
// counter marks which cells the current search has touched, so starting a new
// search costs O(1), not a full-grid clear. 16 bytes per cell: g (8),
// parent (4), stamp (4), stored together so a cell's state is one memory
// access (one cache line) in the hot loops.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

namespace rmb {

class SearchState {
  public:
    static constexpr std::int32_t no_parent = -1;

    void resize(std::size_t cells) {
        if (nodes_.size() != cells) {
            nodes_.assign(cells, Node{0.0, no_parent, 0u});
            generation_ = 0;
        }
    }

    // Starts a new search: every cell becomes unseen.
    void begin() {
        if (generation_ >= max_generation) {
            for (auto& node : nodes_) node.stamp = 0u;
            generation_ = 0;
        }
        ++generation_;
    }

    bool seen(std::int32_t i) const { return (nodes_[i].stamp >> 1) == generation_; }
    bool closed(std::int32_t i) const { return nodes_[i].stamp == ((generation_ << 1) | 1u); }
    // g of a seen cell; +inf for an unseen one.
    double g(std::int32_t i) const { return seen(i) ? nodes_[i].g : std::numeric_limits<double>::infinity(); }
    std::int32_t parent(std::int32_t i) const { return nodes_[i].parent; }

    void set(std::int32_t i, double g, std::int32_t parent) { nodes_[i] = Node{g, parent, generation_ << 1}; }
    void close(std::int32_t i) { nodes_[i].stamp = (generation_ << 1) | 1u; }
    void reopen(std::int32_t i) { nodes_[i].stamp = generation_ << 1; }

    std::size_t bytes_per_cell() const { return sizeof(Node); }
    // A hint that cell i's state is needed soon.
    void prefetch(std::int32_t i) const {
#if defined(__GNUC__) || defined(__clang__)
        __builtin_prefetch(&nodes_[static_cast<std::size_t>(i)]);
#else
        (void)i;
#endif
    }

  private:
    struct Node {
        double g;
        std::int32_t parent;
        std::uint32_t stamp;
    };
    static_assert(sizeof(Node) == 16, "search state: 16 bytes per cell");
    static constexpr std::uint32_t max_generation = (1u << 31) - 2;
    std::vector<Node> nodes_;
    std::uint32_t generation_ = 0;
};

// One OPEN entry (24 bytes). Ties on f go to the larger g (the deeper node),
// then to the earlier push, so the order is fully deterministic. `seq` counts
// the pushes of one search; 2^32 of them would need 96 GiB of OPEN, so 32
// bits never wrap.
struct OpenEntry {
    double f;
    double g;
    std::uint32_t seq;
    std::int32_t index;
};

struct OpenEntryLater {
    bool operator()(const OpenEntry& a, const OpenEntry& b) const {
        if (a.f != b.f) return a.f > b.f;
        if (a.g != b.g) return a.g < b.g;
        return a.seq > b.seq;
    }
};

// std::priority_queue with lazy deletion: stale entries stay and are skipped
// when popped. The container is kept between searches.
class OpenList {
  public:
    void clear() {
        auto container = std::move(queue_).take();
        container.clear();
        queue_ = Queue(OpenEntryLater{}, std::move(container));
        seq_ = 0;
    }
    void push(double f, double g, std::int32_t index) { queue_.push({f, g, seq_++, index}); }
    bool empty() const { return queue_.empty(); }
    OpenEntry pop() {
        OpenEntry top = queue_.top();
        queue_.pop();
        return top;
    }

  private:
    struct Queue : std::priority_queue<OpenEntry, std::vector<OpenEntry>, OpenEntryLater> {
        using Base = std::priority_queue<OpenEntry, std::vector<OpenEntry>, OpenEntryLater>;
        using Base::Base;
        // Hands the storage back so its capacity survives a clear.
        std::vector<OpenEntry> take() && { return std::move(this->c); }
    };
    Queue queue_;
    std::uint32_t seq_ = 0;
};

}  // namespace rmb
