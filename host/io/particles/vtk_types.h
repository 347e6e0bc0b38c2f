#pragma once
// The numeric types of VTK data arrays, shared by the legacy reader (vtk.cpp, big-endian) and
// the XML reader (vtk_xml.cpp, either byte order): sizes, and a decoder of whole arrays with one
// loop per type, so that a large binary array decodes without a type switch per value.
#include <array>
#include <cstdint>
#include <type_traits>

#include "io/byte_order.h"

namespace bc::particles {

enum class VType { Bit, I8, U8, I16, U16, I32, U32, I64, U64, F32, F64, None };

inline int vtk_size(VType t)
{
  switch (t) {
    case VType::I8:
    case VType::U8: return 1;
    case VType::I16:
    case VType::U16: return 2;
    case VType::I32:
    case VType::U32:
    case VType::F32: return 4;
    case VType::I64:
    case VType::U64:
    case VType::F64: return 8;
    case VType::Bit:
    case VType::None: return 0;
  }
  return 0;
}

// Calls sink(i, tuple, offset) for the n K-tuples of type t from data + offset.
template <int K, typename Sink>
void for_each_vtk_tuple(VType t, bool big_endian, const char* data, size_t offset, uint64_t n, Sink&& sink)
{
  auto decode = [&](auto type, auto big) {
    using T = decltype(type);
    const char* p = data + offset;
    std::array<double, K> v;
    for (uint64_t i = 0; i < n; ++i, p += K * sizeof(T)) {
      for (int k = 0; k < K; ++k) v[k] = static_cast<double>(load_bytes<T>(p + k * sizeof(T), decltype(big)::value));
      sink(i, v, offset + i * K * sizeof(T));
    }
  };
  auto by_type = [&](auto big) {
    switch (t) {
      case VType::I8: return decode(int8_t{}, big);
      case VType::U8: return decode(uint8_t{}, big);
      case VType::I16: return decode(int16_t{}, big);
      case VType::U16: return decode(uint16_t{}, big);
      case VType::I32: return decode(int32_t{}, big);
      case VType::U32: return decode(uint32_t{}, big);
      case VType::I64: return decode(int64_t{}, big);
      case VType::U64: return decode(uint64_t{}, big);
      case VType::F32: return decode(float{}, big);
      case VType::F64: return decode(double{}, big);
      case VType::Bit:
      case VType::None: return;
    }
  };
  if (big_endian) by_type(std::true_type{});
  else by_type(std::false_type{});
}

}  // namespace bc::particles
