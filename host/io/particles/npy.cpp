// NumPy .npy particle files (format versions 1.0, 2.0 and 3.0): a float32 or float64 array of
// shape (N, 3) (x y z) or (N, 4) (x y z radius), either byte order, C or Fortran order.
#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "io/byte_order.h"
#include "io/particles/particle_formats.h"
#include "io/particles/vtk_types.h"

namespace bc::particles {
namespace {

struct NpyHeader {
  VType type = VType::None;
  bool big_endian = false, fortran_order = false;
  std::vector<uint64_t> shape;
};

// The header is a Python dict literal: {'descr': '<f4', 'fortran_order': False, 'shape': (N, 3), }.
class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& src, size_t offset) : s_(text), src_(src), offset_(offset) {}

  NpyHeader parse()
  {
    NpyHeader h;
    bool have_descr = false, have_order = false, have_shape = false;
    expect('{', "the header dict to start with '{'");
    while (true) {
      skip_space();
      if (peek() == '}') break;
      std::string key = string_literal("a key");
      expect(':', "':' after the key");
      skip_space();
      if (key == "descr") {
        if (peek() == '[') bad("'descr' is a structured type (a list of fields); only plain float arrays are read");
        descr(string_literal("the 'descr' string"), h);
        have_descr = true;
      } else if (key == "fortran_order") {
        h.fortran_order = boolean();
        have_order = true;
      } else if (key == "shape") {
        h.shape = tuple();
        have_shape = true;
      } else {
        skip_value();  // a key of a later version: not needed
      }
      skip_space();
      if (peek() == ',') ++p_;
      else if (peek() != '}') bad("expected ',' or '}' after the value of '", key, "'");
    }
    if (!have_descr || !have_order || !have_shape)
      bad("the header dict lacks ", !have_descr ? "'descr'" : !have_order ? "'fortran_order'" : "'shape'");
    return h;
  }

 private:
  template <typename... Parts>
  [[noreturn]] void bad(const Parts&... parts) const
  {
    fail(src_, ": byte offset ", offset_ + std::min(p_, s_.size()), ": npy header: ", parts...);
  }
  char peek() const { return p_ < s_.size() ? s_[p_] : '\0'; }
  void skip_space()
  {
    while (p_ < s_.size() && is_space(s_[p_])) ++p_;
  }
  void expect(char c, const char* what)
  {
    skip_space();
    if (peek() != c) bad("expected ", what);
    ++p_;
  }

  std::string string_literal(const char* what)
  {
    skip_space();
    char q = peek();
    if (q != '\'' && q != '"') bad("expected ", what, " in quotes");
    size_t end = s_.find(q, ++p_);
    if (end == std::string_view::npos) bad(what, " is not closed");
    std::string v(s_.substr(p_, end - p_));
    p_ = end + 1;
    return v;
  }

  bool boolean()
  {
    if (s_.substr(p_, 4) == "True") return p_ += 4, true;
    if (s_.substr(p_, 5) == "False") return p_ += 5, false;
    bad("'fortran_order' must be True or False");
  }

  std::vector<uint64_t> tuple()
  {
    expect('(', "'shape' to be a tuple '(...)'");
    std::vector<uint64_t> dims;
    while (true) {
      skip_space();
      if (peek() == ')') break;
      uint64_t n = 0;
      auto [end, ec] = std::from_chars(s_.data() + p_, s_.data() + s_.size(), n);
      if (ec != std::errc() || n > (1ull << 40)) bad("'shape' holds something that is not a valid size");
      p_ = static_cast<size_t>(end - s_.data());
      if (peek() == 'L') ++p_;  // Python 2 longs
      dims.push_back(n);
      if (dims.size() > 32) bad("'shape' has more than 32 dimensions");
      skip_space();
      if (peek() == ',') ++p_;
      else if (peek() != ')') bad("expected ',' or ')' in 'shape'");
    }
    ++p_;
    return dims;
  }

  void skip_value()
  {
    int depth = 0;
    while (p_ < s_.size()) {
      char c = s_[p_];
      if (c == '\'' || c == '"') {
        string_literal("a string");
        continue;
      }
      if (depth == 0 && (c == ',' || c == '}')) return;
      if (c == '(' || c == '[' || c == '{') ++depth;
      if (c == ')' || c == ']' || c == '}') --depth;
      ++p_;
    }
  }

  void descr(const std::string& d, NpyHeader& h) const
  {
    const bool native_big = std::endian::native == std::endian::big;
    if (d.size() == 3 && (d[0] == '<' || d[0] == '>' || d[0] == '=') && d[1] == 'f' && (d[2] == '4' || d[2] == '8')) {
      h.big_endian = d[0] == '>' || (d[0] == '=' && native_big);
      h.type = d[2] == '4' ? VType::F32 : VType::F64;
      return;
    }
    fail(src_, ": npy header: 'descr' ", printable(d),
         " is not supported (expected float32 or float64: '<f4', '<f8', '>f4' or '>f8')");
  }

  std::string_view s_;
  const std::string& src_;
  size_t offset_;
  size_t p_ = 0;
};

}  // namespace

void read_npy(std::string_view data, const std::string& src, ParticleSet& out)
{
  if (data.size() < 10 || std::memcmp(data.data(), "\x93NUMPY", 6) != 0)
    fail(src, ": byte offset 0: not a NumPy .npy file (no '\\x93NUMPY' magic)");
  const int major = static_cast<unsigned char>(data[6]);
  if (major < 1 || major > 3)
    fail(src, ": byte offset 6: unsupported .npy format version ", major, ".", static_cast<int>(static_cast<unsigned char>(data[7])),
         " (expected 1.0, 2.0 or 3.0)");
  const size_t len_bytes = major == 1 ? 2 : 4;
  if (data.size() < 8 + len_bytes) fail(src, ": byte offset 8: truncated: the file ends inside the header length");
  const uint64_t header_len = major == 1 ? load_bytes<uint16_t>(data.data() + 8, false) : load_bytes<uint32_t>(data.data() + 8, false);
  const size_t header_at = 8 + len_bytes;
  if (header_len > data.size() - header_at)
    fail(src, ": byte offset 8: the header length ", header_len, " runs past the end of the file (", data.size(), " bytes)");
  NpyHeader h = HeaderParser(std::string_view(data).substr(header_at, header_len), src, header_at).parse();

  auto shape_text = [&] {
    std::string s = "(";
    for (size_t k = 0; k < h.shape.size(); ++k) s += (k ? ", " : "") + std::to_string(h.shape[k]);
    return s + (h.shape.size() == 1 ? ",)" : ")");
  };
  if (h.shape.size() != 2 || (h.shape[1] != 3 && h.shape[1] != 4))
    fail(src, ": npy header: shape ", shape_text(), " is not supported (expected (N, 3) for x y z or (N, 4) for x y z radius)");
  const uint64_t n = h.shape[0], columns = h.shape[1], size = vtk_size(h.type);
  check_count(src, "npy header", n);
  const size_t body = header_at + header_len;
  const uint64_t need = n * columns * size, have = data.size() - body;
  if (need != have)
    fail(src, ": byte offset ", body, ": shape ", shape_text(), " of ", size == 4 ? "float32" : "float64", " needs ", need,
         " data bytes, the file has ", have, have < need ? " (truncated file)" : " (extra bytes after the array)");

  // C order: row i is particle i; Fortran order: column k holds coordinate k of every particle.
  const uint64_t row_step = h.fortran_order ? size : columns * size, column_step = h.fortran_order ? n * size : size;
  out.positions.reserve(n);  // reserve and push_back: the memory is touched once, as it is written
  if (columns == 4) out.radius.reserve(n);
  const char* base = data.data() + body;
  auto value = [&](uint64_t i, uint64_t k) {
    const char* p = base + i * row_step + k * column_step;
    return h.type == VType::F32 ? static_cast<double>(load_bytes<float>(p, h.big_endian)) : load_bytes<double>(p, h.big_endian);
  };
  for (uint64_t i = 0; i < n; ++i) {
    auto where = [&] { return "byte offset " + std::to_string(body + i * row_step); };
    const glm::dvec3 p(value(i, 0), value(i, 1), value(i, 2));
    check_position(src, i, p, where);
    out.positions.push_back(p);
    if (columns == 4) {
      const double r = value(i, 3);
      check_radius(src, i, r, where);
      out.radius.push_back(r);
    }
  }
}

}  // namespace bc::particles
