// rmb/bits.hpp — the bit operations the planners use, written once: the
// compiler's intrinsic where there is one (GCC, Clang), a portable loop
// elsewhere. The neighbour policy reads its moves from 3 x 3 masks
// (motion_block.hpp); the bit-parallel jumps of jps scan 64-cell words
// (bitgrid.hpp).
#pragma once

#include <cstdint>

namespace rmb {

// Index of the lowest set bit; v != 0.
inline int count_trailing_zeros(std::uint64_t v) {
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_ctzll(v);
#else
    int n = 0;
    for (; !(v & 1u); v >>= 1) ++n;
    return n;
#endif
}

// Number of zero bits above the highest set bit; v != 0.
inline int count_leading_zeros(std::uint64_t v) {
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_clzll(v);
#else
    int n = 0;
    for (; !(v & (std::uint64_t{1} << 63)); v <<= 1) ++n;
    return n;
#endif
}

// Number of set bits.
inline int popcount(std::uint64_t v) {
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_popcountll(v);
#else
    int n = 0;
    for (; v; v &= v - 1) ++n;
    return n;
#endif
}

// Index of the lowest set bit of a mask; v != 0.
inline int lowest_bit(unsigned v) { return count_trailing_zeros(v); }

}  // namespace rmb
