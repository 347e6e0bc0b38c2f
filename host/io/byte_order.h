#pragma once
// Binary numbers of either byte order from unaligned bytes (VTK, BGEO, PLY, XYZ bodies):
// one load and at most one byte swap, so that whole arrays decode at memory speed.
#include <bit>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace bc {

template <typename T>
inline T load_bytes(const char* p, bool big_endian)
{
  static_assert(sizeof(T) == 1 || sizeof(T) == 2 || sizeof(T) == 4 || sizeof(T) == 8);
  using U = std::conditional_t<sizeof(T) == 1, uint8_t,
                               std::conditional_t<sizeof(T) == 2, uint16_t,
                                                  std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>>;
  U u;
  std::memcpy(&u, p, sizeof u);
  if (big_endian != (std::endian::native == std::endian::big)) {
    if constexpr (sizeof(T) == 2) u = __builtin_bswap16(u);
    if constexpr (sizeof(T) == 4) u = __builtin_bswap32(u);
    if constexpr (sizeof(T) == 8) u = __builtin_bswap64(u);
  }
  return std::bit_cast<T>(u);
}

}  // namespace bc
