// rmb/search_state.hpp — per-cell search state (g, parent, seen/closed) and the
// OPEN list, written once for every planner.
//
// Memory grows with the search, not with the map. The state of a cell is 16
// bytes — g (8), parent (4), stamp (4: generation, a tag bit, closed), together so a cell's state is one
// memory access in the hot loops — kept in tiles of 1,024 consecutive cells
// (16 KiB) that are allocated the first time a search writes into them. Until
// then a tile reads as "unseen" through one shared blank tile, so reads never
// branch on allocation. A 20000 x 20000 map costs 3 MiB of tile pointers up
// front; a query that touches 1 % of it allocates about what it touches.
//
// Tiles are kept between queries: a generation counter marks which cells the
// current search has touched, so starting a new search is O(1), not a clear.
//
// A new tile is neither allocated nor cleared one by one: tiles are cut from
// chunks of 64 that the kernel maps zeroed on demand (TilePool), so the first
// write into a tile costs the page faults of the pages written, not a malloc
// and a 16 KiB clear (what the first queries on a fresh Planner used to pay).
#pragma once

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <cstdint>
#include <new>
#include <limits>
#include <memory>
#include <queue>
#include <utility>
#include <vector>

#include "types.hpp"

#if defined(__unix__) || defined(__APPLE__)
#include <sys/mman.h>
#endif

namespace rmb {

// Zeroed tiles of `tile_cells` values of T (trivially copyable, all-zero
// bytes a valid value), cut from chunks of up to `chunk_tiles` tiles, never
// more than the `limit` tiles a table can ask for (a small grid maps no more
// than its own tiles). On POSIX a chunk is an anonymous mapping, its pages
// faulted in at once (MAP_POPULATE, where there is one): handing out a tile
// is a pointer bump, with no clear and no allocation. Elsewhere a chunk is
// calloc'ed.
template <class T, std::size_t tile_cells, std::size_t chunk_tiles = 64>
class TilePool {
  public:
    TilePool() = default;
    TilePool(const TilePool&) = delete;
    TilePool& operator=(const TilePool&) = delete;
    TilePool(TilePool&& other) noexcept { swap(other); }
    TilePool& operator=(TilePool&& other) noexcept {
        if (this != &other) {
            release();
            swap(other);
        }
        return *this;
    }
    ~TilePool() { release(); }

    // The most tiles the pool will be asked for until the next release.
    void limit(std::size_t tiles) { limit_ = tiles; }
    // A zeroed tile.
    T* take() {
        if (left_ == 0) {
            const std::size_t tiles = std::max<std::size_t>(1, std::min(chunk_tiles, limit_ - std::min(limit_, taken_)));
            chunks_.push_back({nullptr, 0});  // may throw before anything is mapped
            T* chunk = map_chunk(tiles);
            chunks_.back() = {chunk, tiles};
            next_ = chunk;
            left_ = tiles;
        }
        T* tile = next_;
        next_ += tile_cells;
        --left_;
        ++taken_;
        return tile;
    }
    // Tiles handed out since the last release.
    std::size_t taken() const { return taken_; }
    // Unmaps every chunk (the tiles handed out become invalid).
    void release() {
        for (const auto& [chunk, tiles] : chunks_) unmap_chunk(chunk, tiles);
        chunks_.clear();
        next_ = nullptr;
        left_ = 0;
        taken_ = 0;
    }

  private:
    static constexpr std::size_t tile_bytes = sizeof(T) * tile_cells;
    static T* map_chunk(std::size_t tiles) {
        const std::size_t bytes = tile_bytes * tiles;
#if defined(__unix__) || defined(__APPLE__)
#if defined(MAP_POPULATE)
        constexpr int populate = MAP_POPULATE;  // the chunk's pages faulted in by one call, not one trap each
#else
        constexpr int populate = 0;
#endif
        void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANON | populate, -1, 0);
        if (p == MAP_FAILED) throw std::bad_alloc();
#else
        void* p = std::calloc(1, bytes);
        if (p == nullptr) throw std::bad_alloc();
#endif
        return static_cast<T*>(p);
    }
    static void unmap_chunk(T* chunk, std::size_t tiles) {
        if (chunk == nullptr) return;
#if defined(__unix__) || defined(__APPLE__)
        munmap(chunk, tile_bytes * tiles);
#else
        std::free(chunk);
#endif
    }
    void swap(TilePool& other) noexcept {
        std::swap(chunks_, other.chunks_);
        std::swap(next_, other.next_);
        std::swap(left_, other.left_);
        std::swap(taken_, other.taken_);
        std::swap(limit_, other.limit_);
    }

    std::vector<std::pair<T*, std::size_t>> chunks_;  // (chunk, its tiles)
    T* next_ = nullptr;
    std::size_t left_ = 0;
    std::size_t taken_ = 0;
    std::size_t limit_ = chunk_tiles;
};

class SearchState {
  public:
    static constexpr std::int32_t no_parent = -1;
    static constexpr int tile_shift = 10;
    static constexpr std::size_t tile_cells = std::size_t{1} << tile_shift;

    SearchState() = default;
    SearchState(const SearchState&) = delete;
    SearchState& operator=(const SearchState&) = delete;
    SearchState(SearchState&&) = default;
    SearchState& operator=(SearchState&&) = default;

    // Sizes the state for a grid of `cells` cells. Keeps the tiles when the
    // tile count does not change (rebinding to a grid of the same size).
    void resize(std::size_t cells) {
        const std::size_t tiles = (cells + tile_cells - 1) / tile_cells;
        if (tiles == tiles_.size() && blank_) return;
        release();
        if (!blank_) blank_ = std::make_unique<Node[]>(tile_cells);  // zero stamps: never seen
        tiles_.assign(tiles, blank_.get());
        pool_.limit(tiles);
        generation_ = 0;
    }

    // Starts a new search: every cell becomes unseen.
    void begin() {
        if (generation_ >= max_generation) {
            for (Node* tile : tiles_)
                if (tile != blank_.get())
                    for (std::size_t k = 0; k < tile_cells; ++k) tile[k].stamp = 0u;
            generation_ = 0;
        }
        ++generation_;
    }

    // stamp = generation << 2 | tag << 1 | closed.
    bool seen(std::int32_t i) const { return current(node(i)); }
    bool closed(std::int32_t i) const { return (node(i).stamp & ~2u) == ((generation_ << 2) | 1u); }
    // A planner's one-bit mark of how the cell was reached (RMB's openings rule).
    unsigned tag(std::int32_t i) const { return (node(i).stamp >> 1) & 1u; }
    // g of a seen cell; +inf for an unseen one.
    double g(std::int32_t i) const {
        const Node& n = node(i);
        return current(n) ? n.g : std::numeric_limits<double>::infinity();
    }
    std::int32_t parent(std::int32_t i) const { return node(i).parent; }
    // Would g improve on the cell's g, the cell not being closed? (One lookup.)
    bool improves(std::int32_t i, double g) const {
        const Node& n = node(i);
        const bool seen = current(n);
        const double current = seen ? n.g : std::numeric_limits<double>::infinity();
        return (!seen | !(n.stamp & 1u)) & (g < current);  // branch-free: the outcome is data-dependent
    }

    RMB_INLINE void set(std::int32_t i, double g, std::int32_t parent, unsigned tag = 0) {
        Node*& tile = tiles_[static_cast<std::uint32_t>(i) >> tile_shift];
        if (RMB_UNLIKELY(tile == blank_.get())) tile = allocate_tile();
        tile[static_cast<std::uint32_t>(i) & (tile_cells - 1)] = Node{g, parent, (generation_ << 2) | (tag << 1)};
    }
    // close and reopen apply to seen cells, whose tile exists.
    void close(std::int32_t i) { mutable_node(i).stamp |= 1u; }
    // Closes the seen cell i and returns its g, parent and tag (g(i),
    // parent(i) and tag(i), read with the one look-up of the close).
    struct Closed {
        double g;
        std::int32_t parent;
        unsigned tag;
    };
    Closed close_seen(std::int32_t i) {
        Node& n = mutable_node(i);
        n.stamp |= 1u;
        return {n.g, n.parent, (n.stamp >> 1) & 1u};
    }
    void reopen(std::int32_t i) { mutable_node(i).stamp &= ~1u; }

    static constexpr std::size_t bytes_per_cell() { return sizeof(Node); }
    // A hint that cell i's state is needed soon.
    void prefetch(std::int32_t i) const {
#if defined(__GNUC__) || defined(__clang__)
        __builtin_prefetch(&node(i));
#else
        (void)i;
#endif
    }
    // Bytes held now: the tiles allocated so far and the tile table.
    std::size_t allocated_bytes() const {
        return pool_.taken() * tile_cells * sizeof(Node) + tiles_.size() * sizeof(Node*);
    }
    // Frees every tile (a Planner can shed the memory of a long query).
    void release() {
        pool_.release();
        std::fill(tiles_.begin(), tiles_.end(), blank_.get());
    }

  private:
    struct Node {
        double g;
        std::int32_t parent;
        std::uint32_t stamp;
    };
    static_assert(sizeof(Node) == 16, "search state: 16 bytes per cell");
    static constexpr std::uint32_t max_generation = (1u << 30) - 2;

    const Node& node(std::int32_t i) const {
        return tiles_[static_cast<std::uint32_t>(i) >> tile_shift][static_cast<std::uint32_t>(i) & (tile_cells - 1)];
    }
    // Tiles are owned and writable; node() is the one index computation.
    Node& mutable_node(std::int32_t i) { return const_cast<Node&>(node(i)); }
    // Was the node written in the current search?
    bool current(const Node& n) const { return (n.stamp >> 2) == generation_; }
    // Zero stamps: every cell of a new tile is unseen in every generation >= 1.
    // Out of line: set() stays small enough to inline into the search loops.
    RMB_NOINLINE Node* allocate_tile() { return pool_.take(); }

    std::vector<Node*> tiles_;  // blank_ until first written
    TilePool<Node, tile_cells> pool_;
    std::unique_ptr<Node[]> blank_;
    std::uint32_t generation_ = 0;
};

// One OPEN entry (16 bytes): f, the cell and g rounded to float (a tie-break
// rank only; the exact g stays in the search state). Ties on f go to the
// larger g (the deeper node), then to the smaller cell index, so the order is
// fully deterministic. With the search's step lengths (search_sqrt2) and the
// octile heuristic, equal-length paths have bit-equal f, so the tie rule
// decides, not rounding.
//
// The order is that of one unsigned 128-bit key: the bits of f (for f >= 0
// the order of the bit patterns is that of the values), then the complement
// of the bits of float(g) (g >= 0: a larger g gives a smaller complement),
// then the index. `depth` holds that complement.
struct OpenEntry {
    double f;
    std::int32_t index;
    std::uint32_t depth;  // ~bits(float(g))

    static std::uint32_t depth_of(double g) {
        const float rounded = static_cast<float>(g);
        std::uint32_t bits;
        std::memcpy(&bits, &rounded, sizeof bits);
        return ~bits;
    }
};
static_assert(sizeof(OpenEntry) == 16, "OPEN entry: 16 bytes");

// Compares the two 64-bit halves of the key without branches (which child of
// a heap node is larger is close to a coin toss, and a mispredicted branch
// per comparison costs more than evaluating the whole key).
struct OpenEntryLater {
    bool operator()(const OpenEntry& a, const OpenEntry& b) const {
        std::uint64_t fa, fb;
        std::memcpy(&fa, &a.f, sizeof fa);
        std::memcpy(&fb, &b.f, sizeof fb);
        const std::uint64_t ta = std::uint64_t{a.depth} << 32 | static_cast<std::uint32_t>(a.index);
        const std::uint64_t tb = std::uint64_t{b.depth} << 32 | static_cast<std::uint32_t>(b.index);
#if defined(__SIZEOF_INT128__)
        __extension__ typedef unsigned __int128 Key;  // one compare and subtract-with-borrow on x86-64
        return ((static_cast<Key>(fa) << 64) | ta) > ((static_cast<Key>(fb) << 64) | tb);
#else
        return (fa > fb) | ((fa == fb) & (ta > tb));
#endif
    }
};

// std::priority_queue with lazy deletion: stale entries stay and are skipped
// when popped. The container is kept between searches.
class OpenList {
  public:
    void clear() { queue_.clear(); }
    static OpenEntry entry(double f, double g, std::int32_t index) { return {f, index, OpenEntry::depth_of(g)}; }
    void push(double f, double g, std::int32_t index) { queue_.push(entry(f, g, index)); }
    void push(const OpenEntry& e) { queue_.push(e); }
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
        // Empties the heap, keeping the storage's capacity.
        void clear() { this->c.clear(); }
    };
    Queue queue_;
};

// A 4-ary min-heap with lazy deletion, the OPEN list of the JPS family
// (jps.hpp). OpenEntryLater is a total order on the entries of distinct
// cells (two entries of one cell with equal keys expand alike), so the
// entries come out as from OpenList: the same expansions and paths. A node's
// four children are compared in two independent pairs, without a branch on
// which is the earlier (a coin toss the binary heap's sift mispredicts), and
// a push or pop walks half the levels: on the JPS searches of MovingAI maps
// about a fifth of the mispredicted branches go (bench/results/warthog.md).
// The storage is kept between searches.
class QuadOpenList {
  public:
    static constexpr std::size_t arity = 4;

    void clear() { heap_.clear(); }
    static OpenEntry entry(double f, double g, std::int32_t index) { return OpenList::entry(f, g, index); }
    void push(double f, double g, std::int32_t index) { push(entry(f, g, index)); }
    RMB_INLINE void push(const OpenEntry& e) {  // inlined where JPS gathers its successors
        heap_.push_back(e);
        sift_up(heap_.size() - 1, e);
    }
    bool empty() const { return heap_.empty(); }
    OpenEntry pop() {
        const OpenEntry top = heap_.front();
        const OpenEntry last = heap_.back();
        heap_.pop_back();
        const std::size_t n = heap_.size();
        if (n == 0) return top;
        // The hole at the root moves down along the earliest children to a
        // leaf, then the last entry moves up from there (Floyd's pop).
        const OpenEntryLater later;
        OpenEntry* h = heap_.data();
        std::size_t hole = 0;
        for (;;) {
            const std::size_t c = arity * hole + 1;
            std::size_t best;
            if (c + 3 < n) {
                const std::size_t x = c + later(h[c], h[c + 1]);
                const std::size_t y = c + 2 + later(h[c + 2], h[c + 3]);
                best = later(h[x], h[y]) ? y : x;
            } else if (c < n) {
                best = c;
                for (std::size_t j = c + 1; j < n; ++j) best = later(h[best], h[j]) ? j : best;
            } else {
                break;
            }
            h[hole] = h[best];
            hole = best;
        }
        sift_up(hole, last);
        return top;
    }

  private:
    void sift_up(std::size_t k, const OpenEntry& e) {
        const OpenEntryLater later;
        OpenEntry* h = heap_.data();
        while (k > 0) {
            const std::size_t parent = (k - 1) / arity;
            if (!later(h[parent], e)) break;
            h[k] = h[parent];
            k = parent;
        }
        h[k] = e;
    }
    std::vector<OpenEntry> heap_;
};

// A binary heap with decrease-key (Options::open_list = indexed): every cell
// is in it at most once, with its current key, and a cell reached again with
// a smaller g moves up in place instead of being pushed again (no stale
// entries: one pop per expansion, a heap no larger than the frontier). The
// order is OpenEntryLater's, a total order, so the nodes come out in the
// binary heap's order exactly: the same expansions and paths as OpenList.
// Each cell's position in the heap is kept in tiles of 1,024 cells (4 bytes
// a cell, from a TilePool) taken when a cell of the tile is first pushed; a
// position is read only for a cell in the heap (seen and not closed in the
// search state).
class IndexedOpenList {
  public:
    static constexpr int tile_shift = SearchState::tile_shift;
    static constexpr std::size_t tile_cells = SearchState::tile_cells;

    // Sizes the position tiles for a grid of `cells` cells (kept when the
    // tile count does not change).
    void resize(std::size_t cells) {
        const std::size_t tiles = (cells + tile_cells - 1) / tile_cells;
        if (tiles == tiles_.size()) return;
        pool_.release();
        pool_.limit(tiles);
        tiles_.assign(tiles, nullptr);
        heap_.clear();
    }
    void clear() { heap_.clear(); }
    static OpenEntry entry(double f, double g, std::int32_t index) { return OpenList::entry(f, g, index); }
    bool empty() const { return heap_.empty(); }
    const OpenEntry& top() const { return heap_.front(); }
    // A cell not in the heap.
    void push(const OpenEntry& e) {
        std::int32_t*& tile = tiles_[static_cast<std::uint32_t>(e.index) >> tile_shift];
        if (tile == nullptr) tile = pool_.take();
        heap_.push_back(e);
        sift_up(heap_.size() - 1, e);
    }
    // A cell in the heap, with a key no later than its present one.
    void decrease(const OpenEntry& e) { sift_up(static_cast<std::size_t>(position(e.index)), e); }
    OpenEntry pop() {
        const OpenEntry top = heap_.front();
        const OpenEntry last = heap_.back();
        heap_.pop_back();
        const std::size_t n = heap_.size();
        if (n == 0) return top;
        // The hole at the root moves down along the earlier children to a
        // leaf, then the last entry moves up from there (Floyd's pop: one
        // comparison per level on the way down).
        std::size_t hole = 0;
        const OpenEntryLater later;
        for (std::size_t child = 1; child < n; child = 2 * hole + 1) {
            child += (child + 1 < n) & later(heap_[child], heap_[child + 1]);
            place(hole, heap_[child]);
            hole = child;
        }
        sift_up(hole, last);
        return top;
    }
    // Frees the heap's storage and the position tiles (between searches).
    void release() {
        heap_ = {};
        pool_.release();
        std::fill(tiles_.begin(), tiles_.end(), nullptr);
    }
    std::size_t allocated_bytes() const {
        return pool_.taken() * tile_cells * sizeof(std::int32_t) + tiles_.size() * sizeof(tiles_[0]) +
               heap_.capacity() * sizeof(OpenEntry);
    }

  private:
    std::int32_t& position(std::int32_t i) {
        return tiles_[static_cast<std::uint32_t>(i) >> tile_shift][static_cast<std::uint32_t>(i) & (tile_cells - 1)];
    }
    void place(std::size_t k, const OpenEntry& e) {
        heap_[k] = e;
        position(e.index) = static_cast<std::int32_t>(k);
    }
    void sift_up(std::size_t k, const OpenEntry& e) {
        const OpenEntryLater later;
        while (k > 0) {
            const std::size_t parent = (k - 1) / 2;
            if (!later(heap_[parent], e)) break;
            place(k, heap_[parent]);
            k = parent;
        }
        place(k, e);
    }

    std::vector<OpenEntry> heap_;
    std::vector<std::int32_t*> tiles_;  // nullptr until a cell of the tile is pushed
    TilePool<std::int32_t, tile_cells> pool_;
};

// A radix heap (Ahuja, Mehlhorn, Orlin and Tarjan, "Faster algorithms for
// the shortest path problem", 1990) over the bits of f: for a non-negative
// double, the order of its bit pattern as an unsigned integer is the order
// of its value. It needs monotone keys — no entry pushed below the last one
// popped — which holds for Dijkstra and for A* with a consistent heuristic
// (costs >= 1 and the Euclidean or octile distance: docs/design.md §6). An
// entry rounded an ulp below the last popped f is pushed at that f. Pop
// takes an entry of least f; among equal f the order is not the binary
// heap's tie rule, so paths of equal cost may differ from OpenList's.
// Each entry moves down the 65 buckets at most 64 times, usually once or
// twice, against log2(size) sift steps of the binary heap.
class RadixOpenList {
  public:
    void clear() {
        for (auto& b : buckets_) b.clear();
        size_ = 0;
        last_ = 0;
        occupied_ = 0;
    }
    static OpenEntry entry(double f, double g, std::int32_t index) { return OpenList::entry(f, g, index); }
    void push(double f, double g, std::int32_t index) { push(entry(f, g, index)); }
    void push(OpenEntry e) {
        std::uint64_t k = key(e.f);
        if (k < last_) {
            k = last_;
            e.f = value(k);
        }
        const int b = bucket(k);
        buckets_[b].push_back(e);
        occupied_ |= std::uint64_t{1} << b;
        ++size_;
    }
    bool empty() const { return size_ == 0; }
    OpenEntry pop() {
        if (buckets_[0].empty()) {
            // The lowest non-empty bucket: its least key becomes the last popped,
            // and its entries move to lower buckets (at least one to bucket 0).
            const int b = lowest_bit64(occupied_ & ~std::uint64_t{1});
            std::vector<OpenEntry>& from = buckets_[b];
            std::uint64_t least = key(from[0].f);
            for (const OpenEntry& e : from) least = std::min(least, key(e.f));
            last_ = least;
            occupied_ &= ~(std::uint64_t{1} << b);
            for (const OpenEntry& e : from) {
                const int to = bucket(key(e.f));
                buckets_[to].push_back(e);
                occupied_ |= std::uint64_t{1} << to;
            }
            from.clear();
        }
        OpenEntry top = buckets_[0].back();
        buckets_[0].pop_back();
        if (buckets_[0].empty()) occupied_ &= ~std::uint64_t{1};
        --size_;
        return top;
    }

  private:
    static std::uint64_t key(double f) {
        std::uint64_t k;
        std::memcpy(&k, &f, sizeof k);
        return k;
    }
    static double value(std::uint64_t k) {
        double f;
        std::memcpy(&f, &k, sizeof f);
        return f;
    }
    static int lowest_bit64(std::uint64_t v) {
#if defined(__GNUC__) || defined(__clang__)
        return __builtin_ctzll(v);
#else
        int i = 0;
        while (!(v & 1u)) v >>= 1, ++i;
        return i;
#endif
    }
    // Bucket 0 holds keys equal to the last popped; bucket i >= 1 those whose
    // highest bit differing from it is bit i - 1. Keys of non-negative
    // doubles are below 2^63, so 64 buckets hold them all.
    int bucket(std::uint64_t k) const {
        const std::uint64_t x = k ^ last_;
#if defined(__GNUC__) || defined(__clang__)
        return x == 0 ? 0 : 64 - __builtin_clzll(x);
#else
        int b = 0;
        for (; x >> b; ++b) {}
        return b;
#endif
    }
    std::array<std::vector<OpenEntry>, 64> buckets_;
    std::size_t size_ = 0;
    std::uint64_t last_ = 0;
    std::uint64_t occupied_ = 0;  // bit b: bucket b is not empty
};

}  // namespace rmb
