// rmb/bitgrid.hpp — a grid packed one bit per cell (1 = free), for scans that
// look at a machine word of cells at a time (the bit-parallel jumps of JPS;
// Harabor & Grastien, "Improving Jump Point Search", ICAPS 2014, section
// "Block-based symmetry breaking").
//
// Layout: each row is `words_per_row()` 64-bit words; cell (r, c) is bit
// (64 + c) of row r, so one word of zero bits pads the row on the left and at
// least one on the right, and rows -1 and rows() are stored too, all zero.
// Everything outside the grid therefore reads as blocked, and a scan needs no
// bounds test: it stops at the edge as it stops at an obstacle.
// A scan reads windows of 64 bits starting at any cell: on little-endian
// machines one unaligned load and a shift (56 new cells per window), else two
// aligned words (63 new cells per window).
// `BitGrids` holds the grid and its transpose (column c of the grid is row c
// of the transpose), so a vertical scan is a horizontal scan of the transpose
// and walks contiguous memory.
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

#include "bits.hpp"
#include "grid.hpp"

namespace rmb {

class BitGrid {
  public:
    BitGrid() = default;
    BitGrid(int rows, int cols)
        : rows_(rows), cols_(cols), words_(static_cast<std::size_t>(cols + 63) / 64 + 2),
          bits_(words_ * static_cast<std::size_t>(rows + 2), 0u) {}

    int rows() const { return rows_; }
    int cols() const { return cols_; }
    std::size_t words_per_row() const { return words_; }
    std::size_t bytes() const { return bits_.size() * sizeof(std::uint64_t); }

    void set_free(int r, int c) {
        const std::size_t bit = static_cast<std::size_t>(c) + 64;
        bits_[(static_cast<std::size_t>(r) + 1) * words_ + bit / 64] |= std::uint64_t{1} << (bit % 64);
    }

    // Row r, -1 <= r <= rows().
    const std::uint64_t* row(int r) const { return bits_.data() + static_cast<std::ptrdiff_t>(r + 1) * words_; }

    // Is (r, c) free? Any -1 <= r <= rows(), -64 <= c < 64 * (words_per_row() - 1).
    bool free(int r, int c) const {
        const std::size_t bit = static_cast<std::size_t>(c + 64);
        return (row(r)[bit / 64] >> (bit % 64)) & 1u;
    }

    // A window of a row: the bits of cells c .. c + window_span (bit 0 = cell
    // c) for `ahead`, of cells c - window_span .. c (bit 63 = cell c) for
    // `behind`; the other bits are not to be used. 0 <= c <= cols().
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    // Little-endian: one unaligned 8-byte load and a shift of under 8 bits.
    static constexpr int window_span = 56;
    static std::uint64_t ahead(const std::uint64_t* row, int c) {
        const unsigned bit = static_cast<unsigned>(c + 64);
        return load(row, bit / 8) >> (bit % 8);
    }
    static std::uint64_t behind(const std::uint64_t* row, int c) {
        const unsigned bit = static_cast<unsigned>(c + 64);
        return load(row, bit / 8 - 7) << (7 - bit % 8);
    }
#else
    static constexpr int window_span = 63;
    static std::uint64_t ahead(const std::uint64_t* row, int c) {
        const unsigned bit = static_cast<unsigned>(c + 64);
        const unsigned shift = bit % 64;
        const std::uint64_t* w = row + bit / 64;
        // (x << 1) << (63 - shift) is x << (64 - shift), and 0 when shift is 0.
        return (w[0] >> shift) | ((w[1] << 1) << (63 - shift));
    }
    static std::uint64_t behind(const std::uint64_t* row, int c) { return ahead(row, c - 63); }
#endif

  private:
    static std::uint64_t load(const std::uint64_t* row, unsigned byte) {
        std::uint64_t v;
        std::memcpy(&v, reinterpret_cast<const unsigned char*>(row) + byte, sizeof v);
        return v;
    }

    int rows_ = 0;
    int cols_ = 0;
    std::size_t words_ = 0;
    std::vector<std::uint64_t> bits_;
};

// A grid bit-packed as it is and transposed; built once per grid.
struct BitGrids {
    BitGrid cells;       // cell (r, c) at row r, column c
    BitGrid transposed;  // cell (r, c) at row c, column r

    explicit BitGrids(const Grid& grid) : cells(grid.rows(), grid.cols()), transposed(grid.cols(), grid.rows()) {
        for (int r = 0; r < grid.rows(); ++r) {
            const std::uint8_t* row = grid.row_data(r);
            for (int c = 0; c < grid.cols(); ++c)
                if (!row[c]) {
                    cells.set_free(r, c);
                    transposed.set_free(c, r);
                }
        }
    }

    std::size_t bytes() const { return cells.bytes() + transposed.bytes(); }
};

// No target on a line, for scan_line.
inline constexpr int no_target = -(1 << 30);

// A straight scan along `line` (a row of a BitGrid) from position x, a free
// cell, towards +1 (Ahead) or -1: the offset of the first cell that is blocked
// (or outside), is the target position `goal_x` (or no_target), or is a
// jump point: a cell whose neighbour on side row `side_a` or `side_b` is free
// while the neighbour before it on that side row is blocked. `forward` says
// the direction; the returned offset i >= 1 names cell x + i or x - i.
// `*free` tells whether that cell is free (a jump point or the goal) or not.
// With `targeted` false, goal_x is not read: no cell is the target.
template <bool forward, bool targeted = true>
inline int scan_line(const std::uint64_t* line, const std::uint64_t* side_a, const std::uint64_t* side_b, int x,
                     int goal_x, bool* free) {
    constexpr int span = BitGrid::window_span;
    // The cells a window answers for: offsets 1 .. span.
    constexpr std::uint64_t low_bits = (std::uint64_t{2} << (span - 1)) - 1u;  // bits 0 .. span - 1
    constexpr std::uint64_t valid = forward ? (low_bits << 1) : (low_bits << (63 - span));
    int travelled = 0;
    for (;;) {
        if (forward) {
            const std::uint64_t l = BitGrid::ahead(line, x), a = BitGrid::ahead(side_a, x),
                                b = BitGrid::ahead(side_b, x);
            std::uint64_t stop = (~l | (a & ~(a << 1)) | (b & ~(b << 1))) & valid;
            if (targeted) {
                const unsigned to_goal = static_cast<unsigned>(goal_x - x);
                if (to_goal - 1u < static_cast<unsigned>(span)) stop |= std::uint64_t{1} << to_goal;
            }
            if (stop) {
                const int i = count_trailing_zeros(stop);
                *free = (l >> i) & 1u;
                return travelled + i;
            }
            x += span;
        } else {
            const std::uint64_t l = BitGrid::behind(line, x), a = BitGrid::behind(side_a, x),
                                b = BitGrid::behind(side_b, x);
            std::uint64_t stop = (~l | (a & ~(a >> 1)) | (b & ~(b >> 1))) & valid;
            if (targeted) {
                const unsigned to_goal = static_cast<unsigned>(x - goal_x);
                if (to_goal - 1u < static_cast<unsigned>(span)) stop |= std::uint64_t{1} << (63 - to_goal);
            }
            if (stop) {
                const int i = count_leading_zeros(stop);
                *free = (l >> (63 - i)) & 1u;
                return travelled + i;
            }
            x -= span;
        }
        travelled += span;
    }
}

}  // namespace rmb
