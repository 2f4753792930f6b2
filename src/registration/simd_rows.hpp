#pragma once
// Vector types and the row gather shared by the vectorised kernels (internal). Eight lanes of float in GCC/Clang
// vector types, which the compiler maps onto the ISA of each function clone (simd_clones.hpp).

#include <cstdint>
#include <cstring>

namespace recal::detail {

using Float4 = float __attribute__((vector_size(16)));
using Float8 = float __attribute__((vector_size(32)));
using Int8 = std::int32_t __attribute__((vector_size(32)));
using Double8 = double __attribute__((vector_size(64)));

/// Reads the 16-byte rows j[0..7] of `rows` (four floats each) and transposes them: column c of the result holds
/// element c of the eight rows, lane l from row j[l]. Rows j0 | j4, j1 | j5, ... go into the two 128-bit halves,
/// then a 4 x 4 transpose runs within each half; one load per row instead of four scattered ones.
inline __attribute__((always_inline)) void gather_rows(const float* rows, const std::uint32_t* j, Float8 (&column)[4]) {
  Float8 row[4];
  for (int l = 0; l < 4; ++l) {
    Float4 low, high;
    std::memcpy(&low, rows + 4 * static_cast<std::size_t>(j[l]), sizeof low);
    std::memcpy(&high, rows + 4 * static_cast<std::size_t>(j[l + 4]), sizeof high);
    row[l] = __builtin_shufflevector(low, high, 0, 1, 2, 3, 4, 5, 6, 7);
  }
  const Float8 t0 = __builtin_shufflevector(row[0], row[1], 0, 8, 1, 9, 4, 12, 5, 13);
  const Float8 t1 = __builtin_shufflevector(row[0], row[1], 2, 10, 3, 11, 6, 14, 7, 15);
  const Float8 t2 = __builtin_shufflevector(row[2], row[3], 0, 8, 1, 9, 4, 12, 5, 13);
  const Float8 t3 = __builtin_shufflevector(row[2], row[3], 2, 10, 3, 11, 6, 14, 7, 15);
  column[0] = __builtin_shufflevector(t0, t2, 0, 1, 8, 9, 4, 5, 12, 13);
  column[1] = __builtin_shufflevector(t0, t2, 2, 3, 10, 11, 6, 7, 14, 15);
  column[2] = __builtin_shufflevector(t1, t3, 0, 1, 8, 9, 4, 5, 12, 13);
  column[3] = __builtin_shufflevector(t1, t3, 2, 3, 10, 11, 6, 7, 14, 15);
}

}  // namespace recal::detail
