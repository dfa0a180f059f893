// rmb/distance.hpp — the exact Euclidean distance transform of a grid's
// blocked cells, and nav2's inflation codes computed from it (docs/design.md §6).
//
// Felzenszwalb & Huttenlocher, "Distance Transforms of Sampled Functions"
// (Theory of Computing 8, 2012): two 1-D passes. Down and up each column, the
// distance to the nearest blocked cell of that column; then along each row the
// lower envelope of the parabolas (q - k)^2 + dy(k)^2, whose minimum at q is
// the squared distance from (row, q) to the nearest blocked cell. The
// envelope's breakpoints are kept as exact fractions, so every squared
// distance is an exact integer. Linear in the cells; what is held beyond the
// output is one value per cell of the column pass (the output's own memory
// when both are one byte) and a few arrays of one row. Nothing here allocates
// per cell or touches Python: the bindings run it with the GIL released.
//
// Distances are centre to centre, in cells; the grid's edge is not an obstacle.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace rmb {

// A grid of one byte per cell, row-major with unit column stride: cell (r, c)
// is data[r * stride + c].
struct ByteRows {
    const std::uint8_t* data = nullptr;
    std::ptrdiff_t stride = 0;

    const std::uint8_t* row(std::ptrdiff_t r) const { return data + r * stride; }
};

namespace distance_detail {

// Is n1 / d1 <= n2 / d2, for d1, d2 > 0? Exact: the products need up to
// 2 w (h^2 + w^2) < 2^63 without a 128-bit type, which is far beyond any grid
// that fits in memory; with one (GCC, Clang) any int64 inputs are exact.
inline bool fraction_at_most(std::int64_t n1, std::int64_t d1, std::int64_t n2, std::int64_t d2) {
#if defined(__SIZEOF_INT128__)
    __extension__ typedef __int128 Wide;
    return static_cast<Wide>(n1) * d2 <= static_cast<Wide>(n2) * d1;
#else
    return n1 * d2 <= n2 * d1;
#endif
}

}  // namespace distance_detail

// The blocked cells of a distance transform: the non-zero cells of
// `blocked` that are zero in `except` (nullptr: none excepted).
struct BlockedCells {
    ByteRows blocked;
    const ByteRows* except = nullptr;
};

// Pass 1: column[r * w + c] = the distance from (r, c) down or up column c to
// its nearest blocked cell, or `cap` when that is `cap` or more (or the column
// has none). T holds 0..cap, and cap + 1 fits in unsigned.
template <class T>
void column_distances(std::ptrdiff_t h, std::ptrdiff_t w, const BlockedCells& cells, T cap, T* column) {
    const unsigned limit = cap;
    for (std::ptrdiff_t r = 0; r < h; ++r) {
        T* row = column + r * w;
        const std::uint8_t* blocked = cells.blocked.row(r);
        const std::uint8_t* except = cells.except ? cells.except->row(r) : nullptr;
        if (r == 0) {
            for (std::ptrdiff_t c = 0; c < w; ++c) row[c] = blocked[c] ? T(0) : cap;
        } else {
            const T* above = row - w;
            for (std::ptrdiff_t c = 0; c < w; ++c)
                row[c] = blocked[c] ? T(0) : static_cast<T>(std::min(unsigned(above[c]) + 1u, limit));
        }
        if (except != nullptr)  // excepted cells are not blocked: their distance is from the row above
            for (std::ptrdiff_t c = 0; c < w; ++c)
                if (blocked[c] && except[c])
                    row[c] = r == 0 ? cap : static_cast<T>(std::min(unsigned(row[c - w]) + 1u, limit));
    }
    for (std::ptrdiff_t r = h - 2; r >= 0; --r) {
        T* row = column + r * w;
        const T* below = row + w;
        for (std::ptrdiff_t c = 0; c < w; ++c)
            row[c] = static_cast<T>(std::min(unsigned(row[c]), unsigned(below[c]) + 1u));
    }
}

// Pass 2, one row at a time: the lower envelope of the parabolas
// (q - k)^2 + dy[k]^2 over the columns k with dy[k] < cap. Its buffers are of
// one row and reused for every row.
class LowerEnvelope {
  public:
    explicit LowerEnvelope(std::ptrdiff_t w)
        : apex_(static_cast<std::size_t>(w) + 1), height_(static_cast<std::size_t>(w) + 1),
          from_num_(static_cast<std::size_t>(w) + 1), from_den_(static_cast<std::size_t>(w) + 1),
          first_(static_cast<std::size_t>(w) + 1) {}

    // Builds the envelope of a row of column distances; false when no k has
    // dy[k] < cap (the envelope is empty).
    template <class T>
    bool build(const T* dy, std::ptrdiff_t w, T cap) {
        // Parabola j of the envelope has its apex at column apex_[j] and
        // height height_[j] = dy^2, and is the lowest from
        // from_num_[j] / from_den_[j] on (parabola 0 from -infinity).
        std::ptrdiff_t count = 0;
        for (std::ptrdiff_t q = 0; q < w; ++q) {
            if (dy[q] >= cap) continue;
            const std::int64_t hq = std::int64_t(dy[q]) * dy[q];
            std::int64_t num = 0, den = 1;
            while (count > 0) {
                const std::int64_t p = apex_[count - 1];
                // Where parabola q meets parabola p (p < q): (hq + q^2 - hp - p^2) / (2 (q - p)).
                num = hq + std::int64_t(q) * q - height_[count - 1] - p * p;
                den = 2 * (std::int64_t(q) - p);
                // Parabola p is hidden when q overtakes it where p itself starts.
                if (count > 1 &&
                    distance_detail::fraction_at_most(num, den, from_num_[count - 1], from_den_[count - 1]))
                    --count;
                else
                    break;
            }
            apex_[count] = q;
            height_[count] = hq;
            from_num_[count] = num;
            from_den_[count] = den;
            ++count;
        }
        // The first column each parabola is the lowest at: the smallest integer
        // above where it starts (where two meet, both give the same value).
        count_ = count;
        if (count == 0) return false;
        // The breakpoints increase, so one walk finds them all, without a division:
        // q * d <= n while q is not above n / d (q * d < 2 w^2 and n fit in 64 bits).
        first_[0] = 0;
        for (std::ptrdiff_t j = 1; j < count; ++j) {
            const std::int64_t n = from_num_[j], d = from_den_[j];
            const std::int64_t floor = n >= 0 ? n / d : -((-n + d - 1) / d);
            first_[j] = std::clamp<std::int64_t>(floor + 1, 0, w);
        }
        first_[count] = w;
        return true;
    }

    // Calls run(from, to, apex, height) for the columns [from, to) of the
    // row whose squared distance is (q - apex)^2 + height, left to right,
    // covering 0 .. w - 1.
    template <class Run>
    void for_each_run(Run&& run) const {
        for (std::ptrdiff_t j = 0; j < count_; ++j)
            if (first_[j] < first_[j + 1]) run(first_[j], first_[j + 1], apex_[j], height_[j]);
    }

  private:
    std::vector<std::int64_t> apex_, height_, from_num_, from_den_, first_;
    std::ptrdiff_t count_ = 0;
};

// Both passes: for every row r in order, builds the row's envelope and calls
// emit(r, envelope) (nullptr when it is empty). The envelope gives the row's
// squared distances to the nearest blocked cell, exact wherever that distance
// is below `cap` and >= cap^2 elsewhere; it is empty when no blocked cell is
// nearer than cap in any column (every distance of the row is >= cap). With
// cap >= h every distance is exact (empty: nothing is blocked). `column` is
// h * w values of scratch; emit(r, ...) may overwrite row r of it (it is read
// before), so it can be the output's own memory.
template <class T, class Emit>
void squared_distances(std::ptrdiff_t h, std::ptrdiff_t w, const BlockedCells& cells, T cap, T* column, Emit&& emit) {
    column_distances(h, w, cells, cap, column);
    LowerEnvelope envelope(w);
    for (std::ptrdiff_t r = 0; r < h; ++r) {
        const bool any = envelope.build(column + r * w, w, cap);
        emit(r, any ? &envelope : static_cast<const LowerEnvelope*>(nullptr));
    }
}

// The largest r with r^2 <= n (n >= 0), for every n up to INT64_MAX: the
// squares are compared as r <= n / r, which cannot overflow.
inline std::int64_t isqrt(std::int64_t n) {
    if (n <= 0) return 0;
    auto root = static_cast<std::int64_t>(std::sqrt(static_cast<double>(n)));
    while (root > 0 && root > n / root) --root;
    while (root + 1 <= n / (root + 1)) ++root;
    return root;
}

// The column cap that makes every squared distance up to `reach` exact:
// isqrt(reach) + 1, and no more than h (a column distance is below h).
inline std::int64_t cap_for_reach(std::int64_t reach, std::ptrdiff_t h) {
    return std::min<std::int64_t>(isqrt(reach) + 1, h);
}

// Runs f(T{}) with T the narrowest unsigned type that holds 0..cap + 1.
template <class F>
void with_column_type(std::int64_t cap, F&& f) {
    if (cap < 255)
        f(std::uint8_t{});
    else if (cap < 65535)
        f(std::uint16_t{});
    else
        f(std::uint32_t{});
}

// Where the column pass of a one-byte-a-cell result keeps its distances:
// in the result's own bytes when T is one byte (a row's column distances are
// read before the row is written), else in `scratch`.
template <class T>
T* column_storage(std::ptrdiff_t h, std::ptrdiff_t w, std::uint8_t* out, std::vector<T>& scratch) {
    if constexpr (sizeof(T) == 1) {
        return reinterpret_cast<T*>(out);
    } else {
        scratch.resize(static_cast<std::size_t>(h) * static_cast<std::size_t>(w));
        return scratch.data();
    }
}

// The squared distance transform into out (h * w doubles, row-major):
// 0 on blocked cells, +infinity everywhere when nothing is blocked.
inline void squared_distance_transform(std::ptrdiff_t h, std::ptrdiff_t w, ByteRows blocked, double* out) {
    with_column_type(h, [&](auto type) {
        using T = decltype(type);
        std::vector<T> column(static_cast<std::size_t>(h) * static_cast<std::size_t>(w));
        squared_distances(
            h, w, BlockedCells{blocked}, T(h), column.data(),
            [&](std::ptrdiff_t r, const LowerEnvelope* envelope) {
                double* row = out + r * w;
                if (envelope == nullptr) {
                    std::fill(row, row + w, std::numeric_limits<double>::infinity());
                    return;
                }
                envelope->for_each_run([&](std::int64_t from, std::int64_t to, std::int64_t apex, std::int64_t height) {
                    for (std::int64_t q = from; q < to; ++q) row[q] = static_cast<double>((q - apex) * (q - apex) + height);
                });
            });
    });
}

// out[r * w + c] = 1 when the squared distance from (r, c) to the nearest
// blocked cell is at most max_squared, else 0 (h * w bytes, row-major): the
// grid grown by a disc (rmbcore.inflate).
inline void within_squared_distance(std::ptrdiff_t h, std::ptrdiff_t w, ByteRows blocked, std::int64_t max_squared,
                                    std::uint8_t* out) {
    const std::int64_t cap = cap_for_reach(max_squared, h);
    with_column_type(cap, [&](auto type) {
        using T = decltype(type);
        std::vector<T> scratch;
        T* column = column_storage(h, w, out, scratch);
        squared_distances(
            h, w, BlockedCells{blocked}, T(cap), column,
            [&](std::ptrdiff_t r, const LowerEnvelope* envelope) {
                std::uint8_t* row = out + r * w;
                std::fill(row, row + w, std::uint8_t{0});
                if (envelope == nullptr) return;
                envelope->for_each_run([&](std::int64_t from, std::int64_t to, std::int64_t apex, std::int64_t height) {
                    // The columns within the disc of the run's parabola: (q - apex)^2 <= max_squared - height.
                    if (height > max_squared) return;
                    const std::int64_t half = isqrt(max_squared - height);
                    const std::int64_t lo = std::max(from, apex - half), hi = std::min(to, apex + half + 1);
                    if (lo < hi) std::fill(row + lo, row + hi, std::uint8_t{1});
                });
            });
    });
}

// nav2's codes (nav2_costmap_2d cost_values; docs/design.md §6).
inline constexpr std::uint8_t max_non_obstacle = 252, inscribed_code = 253, lethal_code = 254, unknown_code = 255;

// The inflation code of a squared distance s (cells) to the nearest lethal
// cell: table[s] below table_size (the caller's table, computed by the rule
// the Python layer defines), 0 beyond `reach` (past the inflation radius or
// where the decay has reached 0), and between the two the rule itself:
// 253 within inscribed (+ touch), floor(252 exp(-k (d - inscribed))) up to
// inflation (+ touch), 0 beyond, with d = sqrt(s) * resolution, in the same
// double operations as rmbcore.costmap.inflation_cost.
struct InflationRule {
    const std::uint8_t* table = nullptr;
    std::int64_t table_size = 0;
    std::int64_t reach = 0;
    double resolution = 1, inscribed = 0, inflation = 0, scaling = 0, touch = 0;

    std::uint8_t code(std::int64_t s) const {
        if (s < table_size) return table[s];
        if (s > reach) return 0;
        const double d = std::sqrt(static_cast<double>(s)) * resolution;
        if (d > inflation + touch) return 0;
        if (d <= inscribed + touch) return d == 0 ? lethal_code : inscribed_code;
        return static_cast<std::uint8_t>(std::floor(max_non_obstacle * std::exp(-scaling * std::max(d - inscribed, 0.0))));
    }
};

// The layers of a costmap (rmbcore.costmap): optional unknown cells (non-zero
// = unknown) and a static layer of int8 values 0..100 with the code of each
// of the 256 byte values.
struct CostmapLayers {
    ByteRows occupancy;                 // non-zero = blocked; blocked and not unknown = lethal
    const ByteRows* unknown = nullptr;  // nullptr: nothing is unknown
    const ByteRows* static_values = nullptr;
    const std::uint8_t* static_codes = nullptr;  // 256 entries, indexed by the value's byte
    bool inflate_unknown = false;
};

// nav2's static and inflation layers into out (h * w codes, row-major): the
// inflation code of every cell's distance to the nearest lethal cell, the
// larger of it and the static layer's code on cells neither lethal nor
// unknown, unknown cells 255 unless inflated to 253 (any code with
// inflate_unknown), lethal cells 254.
inline void inflation_codes(std::ptrdiff_t h, std::ptrdiff_t w, const CostmapLayers& layers, const InflationRule& rule,
                            std::uint8_t* out) {
    const ByteRows occupancy = layers.occupancy;
    const ByteRows* unknown = layers.unknown;
    const BlockedCells lethal{occupancy, unknown};
    const std::int64_t cap = cap_for_reach(rule.reach, h);
    const unsigned keep_unknown_below = layers.inflate_unknown ? 1u : unsigned(inscribed_code);
    with_column_type(cap, [&](auto type) {
        using T = decltype(type);
        std::vector<T> scratch;
        T* column = column_storage(h, w, out, scratch);
        squared_distances(h, w, lethal, T(cap), column, [&](std::ptrdiff_t r, const LowerEnvelope* envelope) {
            std::uint8_t* row = out + r * w;
            if (envelope == nullptr) {
                std::fill(row, row + w, std::uint8_t{0});
            } else if (rule.table_size > rule.reach) {  // every code from the table (0 beyond it)
                const std::uint8_t* table = rule.table;
                const std::int64_t size = rule.table_size;
                envelope->for_each_run([&](std::int64_t from, std::int64_t to, std::int64_t apex, std::int64_t height) {
                    for (std::int64_t q = from; q < to; ++q) {
                        const std::int64_t s = (q - apex) * (q - apex) + height;
                        row[q] = s < size ? table[s] : std::uint8_t{0};
                    }
                });
            } else {
                envelope->for_each_run([&](std::int64_t from, std::int64_t to, std::int64_t apex, std::int64_t height) {
                    for (std::int64_t q = from; q < to; ++q) row[q] = rule.code((q - apex) * (q - apex) + height);
                });
            }
            // A lethal cell's distance is 0, its code 254 already; the other layers:
            if (unknown == nullptr && layers.static_values == nullptr) return;
            const std::uint8_t* occupied = occupancy.row(r);
            const std::uint8_t* unknown_row = unknown ? unknown->row(r) : nullptr;
            const std::uint8_t* static_row = layers.static_values ? layers.static_values->row(r) : nullptr;
            for (std::ptrdiff_t q = 0; q < w; ++q) {
                const bool is_unknown = unknown_row != nullptr && unknown_row[q] != 0;
                const bool is_lethal = occupied[q] != 0 && !is_unknown;
                std::uint8_t code = row[q];
                if (static_row != nullptr && !is_lethal && !is_unknown)
                    code = std::max(code, layers.static_codes[static_row[q]]);
                if (is_unknown && code < keep_unknown_below) code = unknown_code;
                if (is_lethal) code = lethal_code;
                row[q] = code;
            }
        });
    });
}

// Each cell's blocked bit and cost to enter from its code, by two tables of
// the 256 codes (rmbcore.traversal_costs; docs/design.md §6): one pass.
inline void traversal_from_codes(std::ptrdiff_t h, std::ptrdiff_t w, ByteRows codes, const std::uint8_t* blocked_of,
                                 const float* cost_of, std::uint8_t* blocked, float* costs) {
    for (std::ptrdiff_t r = 0; r < h; ++r) {
        const std::uint8_t* row = codes.row(r);
        std::uint8_t* blocked_row = blocked + r * w;
        float* cost_row = costs + r * w;
        for (std::ptrdiff_t q = 0; q < w; ++q) {
            blocked_row[q] = blocked_of[row[q]];
            cost_row[q] = cost_of[row[q]];
        }
    }
}

}  // namespace rmb
