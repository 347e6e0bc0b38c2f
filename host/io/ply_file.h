#pragma once
// Generic PLY (Stanford polygon format) parsing: the header (format, elements, properties)
// and a reader that walks the body row by row. Shared by the particle reader and, later,
// mesh readers. ASCII, binary_little_endian and binary_big_endian.
//
// Every count in the header is checked against the bytes after the header before anything
// is allocated, and every read is bounds-checked: malformed input fails with bc::Error
// naming the file, the line or byte offset, and the cause.
#include <cstdint>
#include <string>
#include <vector>

#include "io/byte_order.h"

namespace bc::ply {

enum class Format { Ascii, BinaryLittleEndian, BinaryBigEndian };
enum class Type { None, Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

int type_size(Type t);  // bytes in a binary body; 0 for None

// One binary value of type t at p, as a double (0 for None).
inline double load_value(Type t, const char* p, bool big_endian)
{
  switch (t) {
    case Type::Int8: return load_bytes<int8_t>(p, big_endian);
    case Type::UInt8: return load_bytes<uint8_t>(p, big_endian);
    case Type::Int16: return load_bytes<int16_t>(p, big_endian);
    case Type::UInt16: return load_bytes<uint16_t>(p, big_endian);
    case Type::Int32: return load_bytes<int32_t>(p, big_endian);
    case Type::UInt32: return load_bytes<uint32_t>(p, big_endian);
    case Type::Float32: return load_bytes<float>(p, big_endian);
    case Type::Float64: return load_bytes<double>(p, big_endian);
    case Type::None: break;
  }
  return 0;
}
const char* type_name(Type t);

struct Property {
  std::string name;
  Type type = Type::None;        // the value type (of the items, for a list)
  Type count_type = Type::None;  // the list-length type; None for a scalar property
  bool is_list() const { return count_type != Type::None; }
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
  int header_line = 0;  // where the element was declared

  int find(const std::string& property) const;  // index in properties, or -1
  bool has_lists() const;
  // The fewest bytes one row can take in a binary body (lists counted as empty).
  uint64_t min_row_bytes() const;
};

struct Header {
  Format format = Format::Ascii;
  std::vector<Element> elements;
  std::vector<std::string> comments;  // "comment" and "obj_info" lines, without the keyword
  size_t body_offset = 0;             // byte offset of the first body byte
  int body_line = 1;                  // line number of the body's first line

  int find(const std::string& element) const;  // index in elements, or -1
};

// Parses the header of the PLY file held in `data`; `source` names the file in messages.
Header parse_header(std::string_view data, const std::string& source);

// Walks the body of a parsed file, element by element in file order: for each element,
// call read_row() element.count times, or skip_rows() once.
class BodyReader {
 public:
  BodyReader(std::string_view data, const Header& header, const std::string& source);

  // Reads the next row of `element`: scalar property k's value goes to scalars[k]
  // (scalars has one slot per property); list property k's items replace (*lists)[k]
  // when lists is non-null (it is resized to the property count), else they are skipped.
  void read_row(const Element& element, double* scalars, std::vector<std::vector<double>>* lists = nullptr);

  // Skips `count` rows of `element` (fast for binary rows of fixed size).
  void skip_rows(const Element& element, uint64_t count);

  // Where the last row read began: "line N" (ASCII) or "byte offset N" (binary).
  std::string row_where() const;
  // Where the reader is now, in the same form.
  std::string where() const;

 private:
  [[noreturn]] void bad_here(const std::string& cause) const;
  [[gnu::always_inline]] inline double binary_value(Type t, size_t at) const;
  [[gnu::always_inline]] inline void need_bytes(uint64_t n, const Element& e) const;
  [[noreturn, gnu::noinline, gnu::cold]] void truncated(uint64_t n, const Element& e) const;
  bool next_ascii_line();

  std::string_view data_;
  const Header& header_;
  const std::string& source_;
  size_t pos_;
  size_t row_start_;
  int line_;      // ASCII: the line of the current row
  int row_line_;  // ASCII: the line of the last row read
  std::vector<double> tokens_;  // ASCII: the values of the current line
  const Element* fixed_row_element_ = nullptr;  // binary: the element of the last row read,
  uint64_t fixed_row_bytes_ = 0;                // and its row size when it has no lists (else 0)
};

}  // namespace bc::ply
