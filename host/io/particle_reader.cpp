#include "io/particle_reader.h"
#include "io/text_tokens.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string_view>

#include "core/error.h"
#include "io/byte_order.h"
#include "io/ply_file.h"

namespace bc {
namespace {

namespace fs = std::filesystem;

// Files above this are refused before they are read (50M particles in ASCII fit well below).
constexpr uint64_t kMaxFileBytes = 8ull << 30;

// ---- text helpers ----------------------------------------------------------------------

using text::is_space;
using text::parse_number;

std::string lower(std::string_view s)
{
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

std::string upper(std::string_view s)
{
  std::string out(s);
  for (char& c : out)
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  return out;
}

std::string_view trim(std::string_view s)
{
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

inline std::vector<std::string_view> split_ws(std::string_view line) { return text::split_whitespace(line); }


// A short, printable rendering of a token taken from untrusted input, for messages.
std::string printable(std::string_view s)
{
  std::string out = "'";
  for (char c : s.substr(0, 40)) out += (c >= 32 && c < 127) ? c : '?';
  if (s.size() > 40) out += "...";
  return out + "'";
}

// ---- attribute names and checks --------------------------------------------------------

enum class Attr { None, Radius, Strength, Velocity };

Attr attribute_of(std::string_view name)
{
  std::string n = lower(name);
  if (n == "radius" || n == "radii" || n == "pscale" || n == "particle_radius") return Attr::Radius;
  if (n == "strength") return Attr::Strength;
  if (n == "velocity" || n == "velocities" || n == "vel" || n == "v") return Attr::Velocity;
  return Attr::None;
}

bool finite3(const glm::dvec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

// The checks run once per value of large files: the test inline, the message out of line.
[[noreturn, gnu::noinline, gnu::cold]] void bad_position(const std::string& src, const std::string& where, size_t i,
                                                         const glm::dvec3& p)
{
  fail(src, ": ", where, ": particle ", i, ": position (", p.x, ", ", p.y, ", ", p.z, ") is not finite (NaN or inf)");
}

[[noreturn, gnu::noinline, gnu::cold]] void bad_radius(const std::string& src, const std::string& where, size_t i, double r)
{
  fail(src, ": ", where, ": particle ", i, ": radius ", r, " must be finite and > 0");
}

[[noreturn, gnu::noinline, gnu::cold]] void bad_strength(const std::string& src, const std::string& where, size_t i,
                                                         double s)
{
  fail(src, ": ", where, ": particle ", i, ": strength ", s, " is not finite");
}

template <typename Where>
void check_position(const std::string& src, size_t i, const glm::dvec3& p, Where where)
{
  if (!finite3(p)) [[unlikely]] bad_position(src, where(), i, p);
}

template <typename Where>
void check_radius(const std::string& src, size_t i, double r, Where where)
{
  if (!std::isfinite(r) || !(r > 0)) [[unlikely]] bad_radius(src, where(), i, r);
}

template <typename Where>
void check_strength(const std::string& src, size_t i, double s, Where where)
{
  if (!std::isfinite(s)) [[unlikely]] bad_strength(src, where(), i, s);
}

void check_count(const std::string& src, const std::string& where, uint64_t n)
{
  if (n > kMaxParticles) fail(src, ": ", where, ": ", n, " particles exceed the limit of ", kMaxParticles);
}

// ---- VTK legacy ------------------------------------------------------------------------

enum class VType { Bit, I8, U8, I16, U16, I32, U32, I64, U64, F32, F64, None };

VType vtk_type(std::string_view name)
{
  std::string n = lower(name);
  if (n == "bit") return VType::Bit;
  if (n == "char" || n == "signed_char" || n == "vtktypeint8") return VType::I8;
  if (n == "unsigned_char" || n == "vtktypeuint8") return VType::U8;
  if (n == "short" || n == "vtktypeint16") return VType::I16;
  if (n == "unsigned_short" || n == "vtktypeuint16") return VType::U16;
  if (n == "int" || n == "vtkidtype" || n == "vtktypeint32") return VType::I32;
  if (n == "unsigned_int" || n == "vtktypeuint32") return VType::U32;
  if (n == "long" || n == "vtktypeint64") return VType::I64;
  if (n == "unsigned_long" || n == "vtktypeuint64") return VType::U64;
  if (n == "float" || n == "vtktypefloat32") return VType::F32;
  if (n == "double" || n == "vtktypefloat64") return VType::F64;
  return VType::None;
}

int vtk_size(VType t)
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

// Calls sink(i, tuple, offset) for the n big-endian K-tuples of type t from data + offset:
// one loop per type, so that a large binary array decodes without a type switch per value.
template <int K, typename Sink>
void for_each_vtk_tuple(VType t, const char* data, size_t offset, uint64_t n, Sink&& sink)
{
  auto decode = [&](auto type) {
    using T = decltype(type);
    const char* p = data + offset;
    std::array<double, K> v;
    for (uint64_t i = 0; i < n; ++i, p += K * sizeof(T)) {
      for (int k = 0; k < K; ++k) v[k] = static_cast<double>(load_bytes<T>(p + k * sizeof(T), true));
      sink(i, v, offset + i * K * sizeof(T));
    }
  };
  switch (t) {
    case VType::I8: return decode(int8_t{});
    case VType::U8: return decode(uint8_t{});
    case VType::I16: return decode(int16_t{});
    case VType::U16: return decode(uint16_t{});
    case VType::I32: return decode(int32_t{});
    case VType::U32: return decode(uint32_t{});
    case VType::I64: return decode(int64_t{});
    case VType::U64: return decode(uint64_t{});
    case VType::F32: return decode(float{});
    case VType::F64: return decode(double{});
    case VType::Bit:
    case VType::None: return;
  }
}

class VtkReader {
 public:
  VtkReader(const std::string& data, const std::string& source, ParticleSet& out)
      : d_(data), src_(source), out_(out)
  {
  }

  void parse()
  {
    std::string_view l1 = raw_line();
    if (l1.rfind("# vtk DataFile Version", 0) != 0)
      fail(src_, ": line 1: not a VTK legacy file (expected '# vtk DataFile Version x.y')");
    if (pos_ >= d_.size()) fail(src_, ": line 2: truncated: the file ends after the first line");
    raw_line();  // the title
    std::vector<std::string_view> t;
    if (!next_line(t)) fail(src_, ": line 3: truncated: no ASCII or BINARY line");
    std::string fmt = upper(t[0]);
    if (t.size() != 1 || (fmt != "ASCII" && fmt != "BINARY"))
      fail(src_, ": line ", line_of(line_start_), ": expected ASCII or BINARY, got ", printable(t[0]));
    binary_ = fmt == "BINARY";

    while (next_line(t)) keyword(t);
    if (!have_dataset_) fail(src_, ": no DATASET line (expected DATASET UNSTRUCTURED_GRID or POLYDATA)");
    if (!have_points_) fail(src_, ": no POINTS section");
  }

 private:
  size_t line_of(size_t off) const
  {
    return 1 + std::count(d_.begin(), d_.begin() + static_cast<std::ptrdiff_t>(std::min(off, d_.size())), '\n');
  }
  std::string at(size_t off) const
  {
    return binary_ ? "byte offset " + std::to_string(off) : "line " + std::to_string(line_of(off));
  }
  template <typename... Parts>
  [[noreturn]] void bad(size_t off, const Parts&... parts) const
  {
    fail(src_, ": ", at(off), ": ", parts...);
  }

  // The next line as it is (blank or not), without its line end.
  std::string_view raw_line()
  {
    line_start_ = pos_;
    size_t nl = d_.find('\n', pos_);
    size_t end = nl == std::string::npos ? d_.size() : nl;
    std::string_view line(d_.data() + pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = nl == std::string::npos ? d_.size() : nl + 1;
    return line;
  }

  // The next non-blank line, split into tokens; false at the end of the data.
  bool next_line(std::vector<std::string_view>& tokens)
  {
    while (pos_ < d_.size() && is_space(d_[pos_])) ++pos_;
    if (pos_ >= d_.size()) return false;
    tokens = split_ws(raw_line());
    return true;
  }

  uint64_t count(std::string_view s, const char* what) const
  {
    uint64_t n = 0;
    auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), n);
    if (ec != std::errc() || end != s.data() + s.size() || n > (1ull << 40))
      bad(line_start_, what, " ", printable(s), " is not a valid count");
    return n;
  }

  VType type(std::string_view s) const
  {
    VType t = vtk_type(s);
    if (t == VType::None) bad(line_start_, "unsupported data type ", printable(s));
    return t;
  }

  void expect_tokens(const std::vector<std::string_view>& t, size_t lo, size_t hi, const char* form) const
  {
    if (t.size() < lo || t.size() > hi) bad(line_start_, "expected '", form, "'");
  }

  // Checks, before anything is allocated, that `n` values of type `t` can fit in what is left.
  void check_fits(VType t, uint64_t n, const std::string& what) const
  {
    uint64_t left = d_.size() - pos_;
    if (binary_) {
      uint64_t bytes = t == VType::Bit ? (n + 7) / 8 : n * vtk_size(t);
      if (bytes > left)
        bad(pos_, what, ": ", n, " values need ", bytes, " bytes but only ", left,
            " bytes are left (wrong count or truncated file)");
    } else if (n > 0 && n - 1 > left / 2) {  // each value takes a character and a separator
      bad(line_start_, what, ": ", n, " values cannot fit in the ", left, " bytes that are left (wrong count or truncated file)");
    }
  }

  // Reads n tuples of K values; sink(index, tuple, offset of its first value).
  template <int K, typename Sink>
  void read_tuples(VType t, uint64_t n, const std::string& what, Sink sink)
  {
    check_fits(t, K * n, what);
    if (binary_) {
      if (t == VType::Bit) {
        pos_ += (K * n + 7) / 8;
        return;
      }
      for_each_vtk_tuple<K>(t, d_.data(), pos_, n, sink);
      pos_ += K * n * vtk_size(t);
      return;
    }
    std::array<double, K> v;
    for (uint64_t i = 0; i < n; ++i) {
      size_t first = pos_;
      for (int k = 0; k < K; ++k) {
        while (pos_ < d_.size() && is_space(d_[pos_])) ++pos_;
        if (pos_ >= d_.size()) bad(pos_, "truncated: ", what, ": expected ", K * n, " values, found ", K * i + k);
        size_t start = pos_;
        if (k == 0) first = start;
        while (pos_ < d_.size() && !is_space(d_[pos_])) ++pos_;
        std::string_view tok(d_.data() + start, pos_ - start);
        if (!parse_number(tok, v[k])) bad(start, what, ": ", printable(tok), " is not a number");
      }
      sink(i, v, first);
    }
  }

  // Reads n values; sink(index, value, offset of the value).
  template <typename Sink>
  void read_values(VType t, uint64_t n, const std::string& what, Sink sink)
  {
    read_tuples<1>(t, n, what, [&](uint64_t i, const std::array<double, 1>& v, size_t off) { sink(i, v[0], off); });
  }

  // Reads n (x, y, z) triples; sink(index, triple, offset of its first value).
  template <typename Sink>
  void read_triples(VType t, uint64_t n, const std::string& what, Sink sink)
  {
    read_tuples<3>(t, n, what, [&](uint64_t i, const std::array<double, 3>& v, size_t off) {
      sink(i, glm::dvec3(v[0], v[1], v[2]), off);
    });
  }

  void skip_values(VType t, uint64_t n, const std::string& what)
  {
    read_values(t, n, what, [](uint64_t, double, size_t) {});
  }

  void need_section(const std::string& kw) const
  {
    if (section_ == Section::None) bad(line_start_, kw, " outside POINT_DATA or CELL_DATA");
  }

  // One data array: stored when it is a point attribute with a known name, else skipped.
  void array(std::string_view name, uint64_t components, uint64_t tuples, VType t, const std::string& kind)
  {
    std::string what = kind + " '" + std::string(name.substr(0, 40)) + "'";
    if (components > 1000000) bad(line_start_, what, ": ", components, " components is not a valid count");
    Attr a = section_ == Section::PointData ? attribute_of(name) : Attr::None;
    if (a == Attr::None) {
      skip_values(t, components * tuples, what);
      return;
    }
    uint64_t want = a == Attr::Velocity ? 3 : 1;
    if (components != want) bad(line_start_, what, ": has ", components, " components, expected ", want);
    if (tuples != npoints_) bad(line_start_, what, ": has ", tuples, " tuples, expected one per point (", npoints_, ")");
    if (t == VType::Bit) bad(line_start_, what, ": bit arrays are not supported for particle attributes");
    bool taken = a == Attr::Radius ? !out_.radius.empty() : a == Attr::Strength ? !out_.strength.empty() : !out_.velocity.empty();
    if (taken && npoints_ > 0) bad(line_start_, what, ": a second radius/strength/velocity array of this kind");
    check_fits(t, components * tuples, what);
    if (a == Attr::Velocity) {
      out_.velocity.resize(npoints_);
      read_triples(t, tuples, what, [&](uint64_t i, const glm::dvec3& v, size_t) { out_.velocity[i] = v; });
    } else if (a == Attr::Radius) {
      out_.radius.resize(npoints_);
      read_values(t, tuples, what, [&](uint64_t i, double v, size_t off) {
        check_radius(src_, i, v, [&] { return at(off); });
        out_.radius[i] = v;
      });
    } else {
      out_.strength.resize(npoints_);
      read_values(t, tuples, what, [&](uint64_t i, double v, size_t off) {
        check_strength(src_, i, v, [&] { return at(off); });
        out_.strength[i] = v;
      });
    }
  }

  // CELLS / VERTICES / LINES / POLYGONS / TRIANGLE_STRIPS n size, in the classic or the 5.x layout.
  void cells(const std::vector<std::string_view>& t, const std::string& kw)
  {
    expect_tokens(t, 3, 3, (kw + " N SIZE").c_str());
    uint64_t n = count(t[1], kw.c_str()), size = count(t[2], kw.c_str());
    size_t save = pos_, save_line = line_start_;
    std::vector<std::string_view> o;
    if (next_line(o) && upper(o[0]) == "OFFSETS") {  // VTK 5.x: OFFSETS type, then CONNECTIVITY type
      expect_tokens(o, 2, 2, "OFFSETS TYPE");
      skip_values(type(o[1]), n, kw + " OFFSETS");
      std::vector<std::string_view> c;
      if (!next_line(c) || upper(c[0]) != "CONNECTIVITY") bad(pos_, kw, ": expected CONNECTIVITY after OFFSETS");
      expect_tokens(c, 2, 2, "CONNECTIVITY TYPE");
      skip_values(type(c[1]), size, kw + " CONNECTIVITY");
      return;
    }
    pos_ = save;
    line_start_ = save_line;
    skip_values(VType::I32, size, kw);
  }

  void keyword(const std::vector<std::string_view>& t)
  {
    std::string kw = upper(t[0]);
    if (kw == "DATASET") {
      expect_tokens(t, 2, 2, "DATASET UNSTRUCTURED_GRID|POLYDATA");
      std::string ds = upper(t[1]);
      if (have_dataset_) bad(line_start_, "second DATASET line");
      if (ds != "UNSTRUCTURED_GRID" && ds != "POLYDATA")
        bad(line_start_, "DATASET ", printable(t[1]), " is not supported (expected UNSTRUCTURED_GRID or POLYDATA)");
      have_dataset_ = true;
    } else if (kw == "POINTS") {
      if (!have_dataset_) bad(line_start_, "POINTS before the DATASET line");
      if (have_points_) bad(line_start_, "second POINTS section");
      expect_tokens(t, 3, 3, "POINTS N float|double");
      uint64_t n = count(t[1], "POINTS");
      VType ty = type(t[2]);
      if (ty == VType::Bit) bad(line_start_, "POINTS of type bit");
      check_fits(ty, 3 * n, "POINTS " + std::to_string(n));
      check_count(src_, at(line_start_), n);
      npoints_ = n;
      have_points_ = true;
      out_.positions.resize(n);
      read_triples(ty, n, "POINTS", [&](uint64_t i, const glm::dvec3& p, size_t off) {
        check_position(src_, i, p, [&] { return at(off); });
        out_.positions[i] = p;
      });
    } else if (kw == "CELLS" || kw == "VERTICES" || kw == "LINES" || kw == "POLYGONS" || kw == "TRIANGLE_STRIPS") {
      if (!have_dataset_) bad(line_start_, kw, " before the DATASET line");
      cells(t, kw);
    } else if (kw == "CELL_TYPES") {
      expect_tokens(t, 2, 2, "CELL_TYPES N");
      skip_values(VType::I32, count(t[1], "CELL_TYPES"), "CELL_TYPES");
    } else if (kw == "POINT_DATA") {
      expect_tokens(t, 2, 2, "POINT_DATA N");
      uint64_t n = count(t[1], "POINT_DATA");
      if (!have_points_) bad(line_start_, "POINT_DATA before POINTS");
      if (n != npoints_) bad(line_start_, "POINT_DATA ", n, " does not match POINTS ", npoints_);
      section_ = Section::PointData;
      section_count_ = n;
    } else if (kw == "CELL_DATA") {
      expect_tokens(t, 2, 2, "CELL_DATA N");
      section_ = Section::CellData;
      section_count_ = count(t[1], "CELL_DATA");
    } else if (kw == "SCALARS") {
      need_section(kw);
      expect_tokens(t, 3, 4, "SCALARS NAME TYPE [COMPONENTS]");
      VType ty = type(t[2]);
      uint64_t comps = t.size() == 4 ? count(t[3], "SCALARS components") : 1;
      if (comps < 1 || comps > 4) bad(line_start_, "SCALARS: ", comps, " components is outside 1..4");
      std::string_view name = t[1];
      size_t kw_line = line_start_;
      // The LOOKUP_TABLE line that may follow (in binary data it must follow at once).
      size_t save = pos_;
      if (!binary_)
        while (pos_ < d_.size() && is_space(d_[pos_])) ++pos_;
      if (d_.compare(pos_, 12, "LOOKUP_TABLE") == 0) raw_line();
      else pos_ = save;
      line_start_ = kw_line;
      array(name, comps, section_count_, ty, "SCALARS");
    } else if (kw == "VECTORS" || kw == "NORMALS") {
      need_section(kw);
      expect_tokens(t, 3, 3, (kw + " NAME TYPE").c_str());
      array(t[1], 3, section_count_, type(t[2]), kw);
    } else if (kw == "TENSORS" || kw == "TENSORS6") {
      need_section(kw);
      expect_tokens(t, 3, 3, (kw + " NAME TYPE").c_str());
      array(t[1], kw == "TENSORS" ? 9 : 6, section_count_, type(t[2]), kw);
    } else if (kw == "TEXTURE_COORDINATES") {
      need_section(kw);
      expect_tokens(t, 4, 4, "TEXTURE_COORDINATES NAME DIM TYPE");
      uint64_t dim = count(t[2], "TEXTURE_COORDINATES dim");
      if (dim < 1 || dim > 3) bad(line_start_, "TEXTURE_COORDINATES: dimension ", dim, " is outside 1..3");
      skip_values(type(t[3]), dim * section_count_, kw);
    } else if (kw == "COLOR_SCALARS") {
      need_section(kw);
      expect_tokens(t, 3, 3, "COLOR_SCALARS NAME N");
      uint64_t n = count(t[2], "COLOR_SCALARS");
      if (n > 1000) bad(line_start_, "COLOR_SCALARS: ", n, " components is not a valid count");
      skip_values(binary_ ? VType::U8 : VType::F32, n * section_count_, kw);
    } else if (kw == "LOOKUP_TABLE") {
      expect_tokens(t, 3, 3, "LOOKUP_TABLE NAME N");
      skip_values(binary_ ? VType::U8 : VType::F32, 4 * count(t[2], "LOOKUP_TABLE"), kw);
    } else if (kw == "FIELD") {
      expect_tokens(t, 3, 3, "FIELD NAME N");
      uint64_t arrays = count(t[2], "FIELD");
      for (uint64_t k = 0; k < arrays; ++k) {
        std::vector<std::string_view> a;
        if (!next_line(a)) bad(pos_, "truncated: FIELD ", printable(t[1]), ": expected ", arrays, " arrays, found ", k);
        if (upper(a[0]) == "NULL_ARRAY") continue;
        expect_tokens(a, 4, 4, "NAME COMPONENTS TUPLES TYPE");
        uint64_t comps = count(a[1], "FIELD array components"), tuples = count(a[2], "FIELD array tuples");
        array(a[0], comps, tuples, type(a[3]), "FIELD array");
      }
    } else if (kw == "METADATA") {
      while (pos_ < d_.size())  // up to a blank line
        if (trim(raw_line()).empty()) break;
    } else {
      bad(line_start_, "unknown keyword ", printable(t[0]));
    }
  }

  enum class Section { None, PointData, CellData };

  const std::string& d_;
  const std::string& src_;
  ParticleSet& out_;
  size_t pos_ = 0;
  size_t line_start_ = 0;
  bool binary_ = false;
  bool have_dataset_ = false, have_points_ = false;
  uint64_t npoints_ = 0;
  Section section_ = Section::None;
  uint64_t section_count_ = 0;
};

// ---- BGEO ------------------------------------------------------------------------------

// Streams a gzip file's decompressed bytes on demand, so that memory follows the data that
// is really there and never what a header claims.
class Inflater {
 public:
  Inflater(const std::string& gz, const std::string& source) : in_(gz), src_(source)
  {
    std::memset(&zs_, 0, sizeof(zs_));
    if (inflateInit2(&zs_, 15 + 16) != Z_OK) fail(src_, ": cannot start gzip decompression");
  }
  ~Inflater() { inflateEnd(&zs_); }
  Inflater(const Inflater&) = delete;
  Inflater& operator=(const Inflater&) = delete;

  const std::string& data() const { return out_; }

  // Decompresses until at least n bytes are there, or the stream ends.
  void ensure(uint64_t n)
  {
    while (out_.size() < n && !done_) {
      size_t old = out_.size();
      size_t chunk = static_cast<size_t>(std::clamp<uint64_t>(n - old, 1 << 16, 1 << 26));
      out_.resize(old + chunk);
      size_t got = step(out_.data() + old, chunk, old);
      out_.resize(old + got);
    }
  }

  // Decompresses (and drops) the rest, so that a truncated or corrupt stream, or a wrong
  // checksum, is reported even when all the bytes needed were already there.
  void finish()
  {
    char scratch[1 << 16];
    size_t total = out_.size();
    while (!done_) total += step(scratch, sizeof scratch, total);
  }

 private:
  // One inflate call into [dst, dst + cap); returns the bytes produced.
  size_t step(char* dst, size_t cap, size_t produced_so_far)
  {
    if (zs_.avail_in == 0) {
      size_t feed = std::min<size_t>(in_.size() - in_pos_, 1u << 30);
      zs_.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in_.data() + in_pos_));
      zs_.avail_in = static_cast<uInt>(feed);
      in_pos_ += feed;
    }
    zs_.next_out = reinterpret_cast<Bytef*>(dst);
    zs_.avail_out = static_cast<uInt>(cap);
    int rc = inflate(&zs_, Z_NO_FLUSH);
    size_t got = cap - zs_.avail_out;
    bool input_left = zs_.avail_in > 0 || in_pos_ < in_.size();
    if (rc == Z_STREAM_END) {
      // A further gzip member (concatenated streams) goes on; anything else after the end is ignored.
      const unsigned char* next =
          zs_.avail_in > 0 ? zs_.next_in : reinterpret_cast<const unsigned char*>(in_.data() + in_pos_);
      size_t rest = zs_.avail_in > 0 ? zs_.avail_in : in_.size() - in_pos_;
      if (input_left && rest >= 2 && next[0] == 0x1f && next[1] == 0x8b) inflateReset(&zs_);
      else done_ = true;
    } else if (rc == Z_BUF_ERROR && !input_left) {
      fail(src_, ": truncated gzip data: the compressed stream ends after ", produced_so_far + got, " decompressed bytes");
    } else if (rc != Z_OK) {
      fail(src_, ": corrupt gzip data near compressed byte offset ", in_pos_ - zs_.avail_in, ": ",
           zs_.msg ? zs_.msg : "inflate failed");
    }
    return got;
  }

  const std::string& in_;
  const std::string& src_;
  z_stream zs_;
  size_t in_pos_ = 0;
  std::string out_;
  bool done_ = false;
};

struct BgeoAttribute {
  std::string name;
  int size = 0;  // components
  int type = 0;  // 0 float, 1 int, 4 indexed string, 5 vector
  uint64_t offset = 0;  // byte offset inside a point record
  size_t def_offset = 0;
};

class BgeoReader {
 public:
  BgeoReader(const std::string& data, const std::string& source, ParticleSet& out) : raw_(data), src_(source), out_(out)
  {
  }

  void parse()
  {
    if (raw_.size() >= 2 && static_cast<unsigned char>(raw_[0]) == 0x1f && static_cast<unsigned char>(raw_[1]) == 0x8b) {
      gz_ = std::make_unique<Inflater>(raw_, src_);
    }
    const char* m = need(0, 4, "the magic number");
    if (std::memcmp(m, "Bgeo", 4) != 0) {
      if (static_cast<unsigned char>(m[0]) == 0x7f && std::memcmp(m + 1, "NSJ", 3) == 0)
        bad(0, "this is the JSON-based BGEO format (Houdini 12+), which is not supported: save classic .bgeo (V5)");
      bad(0, "not a BGEO file (no 'Bgeo' magic", gz_ ? " after gzip decompression)" : " and not gzip-compressed)");
    }
    const char* v = need(4, 5, "the version");
    if (v[0] != 'V') bad(4, "unsupported BGEO version character ", printable(std::string_view(v, 1)), " (expected 'V')");
    int32_t version = load_bytes<int32_t>(v + 1, true);
    if (version != 5) bad(5, "unsupported BGEO version ", version, " (expected 5)");
    const char* h = need(9, 32, "the header counts");
    static const char* names[8] = {"points", "primitives", "point groups", "primitive groups",
                                   "point attributes", "vertex attributes", "primitive attributes", "detail attributes"};
    int32_t counts[8];
    for (int i = 0; i < 8; ++i) {
      counts[i] = load_bytes<int32_t>(h + 4 * i, true);
      if (counts[i] < 0) bad(9 + 4 * i, "negative count of ", names[i], ": ", counts[i]);
    }
    const uint64_t npoints = static_cast<uint64_t>(counts[0]);

    uint64_t off = 41, point_bytes = 16;  // x y z w
    std::vector<BgeoAttribute> attrs;
    for (int32_t a = 0; a < counts[4]; ++a) {
      BgeoAttribute at;
      at.def_offset = off;
      uint16_t len = load_bytes<uint16_t>(need(off, 2, "an attribute name length"), true);
      at.name.assign(need(off + 2, len, "an attribute name"), len);
      off += 2 + len;
      const char* p = need(off, 6, "an attribute definition");
      at.size = load_bytes<uint16_t>(p, true);
      at.type = load_bytes<int32_t>(p + 2, true);
      off += 6;
      if (at.type == 0 || at.type == 1 || at.type == 5) {
        need(off, 4ull * at.size, "the attribute defaults");
        off += 4ull * at.size;
      } else if (at.type == 4) {  // indexed string: a table of strings, then an index per point
        int32_t strings = load_bytes<int32_t>(need(off, 4, "a string table size"), true);
        if (strings < 0) bad(off, "attribute ", printable(at.name), ": negative string count ", strings);
        off += 4;
        for (int32_t s = 0; s < strings; ++s) {
          uint16_t sl = load_bytes<uint16_t>(need(off, 2, "a string length"), true);
          need(off + 2, sl, "a string");
          off += 2 + sl;
        }
      } else {
        bad(at.def_offset, "attribute ", printable(at.name), ": unsupported attribute type ", at.type,
            " (expected 0 float, 1 int, 4 indexed string or 5 vector)");
      }
      at.offset = point_bytes;
      point_bytes += 4ull * at.size;
      attrs.push_back(std::move(at));
    }

    // Refuse a count the file cannot hold, before anything is decompressed or allocated.
    uint64_t body = npoints * point_bytes;  // < 2^31 * 2^34: no overflow
    if (gz_) {
      uint64_t most = 1032 * static_cast<uint64_t>(raw_.size()) + 4096;  // deflate's largest ratio
      if (off + body > most)
        bad(9, "the header claims ", npoints, " points of ", point_bytes, " bytes (", off + body,
            " bytes), more than a gzip file of ", raw_.size(), " bytes can hold (wrong count or truncated file)");
    } else if (off + body > raw_.size()) {
      bad(9, "the header claims ", npoints, " points of ", point_bytes, " bytes (", off + body,
          " bytes) but the file has only ", raw_.size(), " bytes (wrong count or truncated file)");
    }
    check_count(src_, "header", npoints);
    need(off, body, "the point data");

    int radius = -1, strength = -1, velocity = -1;
    for (size_t i = 0; i < attrs.size(); ++i) {
      const BgeoAttribute& at = attrs[i];
      Attr kind = attribute_of(at.name);
      if (kind == Attr::None) continue;
      int want = kind == Attr::Velocity ? 3 : 1;
      if ((at.type != 0 && at.type != 5) || at.size != want)
        bad(at.def_offset, "attribute ", printable(at.name), " must be ", want, " float", want == 1 ? "" : "s", ", got type ",
            at.type, " with ", at.size, " components");
      int& slot = kind == Attr::Radius ? radius : kind == Attr::Strength ? strength : velocity;
      if (slot >= 0) bad(at.def_offset, "attribute ", printable(at.name), ": a second attribute of this kind");
      slot = static_cast<int>(i);
    }

    if (gz_) gz_->finish();
    const std::string& d = gz_ ? gz_->data() : raw_;
    out_.positions.resize(npoints);
    if (radius >= 0) out_.radius.resize(npoints);
    if (strength >= 0) out_.strength.resize(npoints);
    if (velocity >= 0) out_.velocity.resize(npoints);
    for (uint64_t i = 0; i < npoints; ++i) {
      uint64_t base = off + i * point_bytes;
      const char* p = d.data() + base;
      auto where = [&] { return location(base); };
      glm::dvec3 pos(load_bytes<float>(p, true), load_bytes<float>(p + 4, true), load_bytes<float>(p + 8, true));
      check_position(src_, i, pos, where);
      out_.positions[i] = pos;
      if (radius >= 0) {
        out_.radius[i] = load_bytes<float>(p + attrs[radius].offset, true);
        check_radius(src_, i, out_.radius[i], where);
      }
      if (strength >= 0) {
        out_.strength[i] = load_bytes<float>(p + attrs[strength].offset, true);
        check_strength(src_, i, out_.strength[i], where);
      }
      if (velocity >= 0) {
        const char* q = p + attrs[velocity].offset;
        out_.velocity[i] = {load_bytes<float>(q, true), load_bytes<float>(q + 4, true), load_bytes<float>(q + 8, true)};
      }
    }
  }

 private:
  std::string location(uint64_t off) const
  {
    return "byte offset " + std::to_string(off) + (gz_ ? " (decompressed)" : "");
  }
  template <typename... Parts>
  [[noreturn]] void bad(uint64_t off, const Parts&... parts) const
  {
    fail(src_, ": ", location(off), ": ", parts...);
  }

  // n bytes at off, decompressing as far as needed; fails when the data ends first.
  const char* need(uint64_t off, uint64_t n, const char* what)
  {
    if (gz_) gz_->ensure(off + n);
    const std::string& d = gz_ ? gz_->data() : raw_;
    if (off + n > d.size())
      bad(off, "truncated: ", what, " needs ", n, " bytes but the ", gz_ ? "decompressed " : "", "data ends at byte ",
          d.size());
    return d.data() + off;
  }

  const std::string& raw_;
  const std::string& src_;
  ParticleSet& out_;
  std::unique_ptr<Inflater> gz_;
};

// ---- PLY -------------------------------------------------------------------------------

void read_ply(const std::string& data, const std::string& src, ParticleSet& out)
{
  ply::Header h = ply::parse_header(data, src);
  int vi = h.find("vertex");
  if (vi < 0) fail(src, ": no 'vertex' element in the header");
  const ply::Element& v = h.elements[vi];
  auto prop = [&](std::initializer_list<const char*> names, bool required) {
    for (const char* n : names) {
      int k = v.find(n);
      if (k < 0) continue;
      if (v.properties[k].is_list()) fail(src, ": line ", v.header_line, ": vertex property '", n, "' must not be a list");
      return k;
    }
    if (required) fail(src, ": line ", v.header_line, ": element 'vertex' has no '", *names.begin(), "' property");
    return -1;
  };
  int x = prop({"x"}, true), y = prop({"y"}, true), z = prop({"z"}, true);
  int r = prop({"radius", "pscale"}, false), s = prop({"strength"}, false);
  int vx = prop({"vx"}, false), vy = prop({"vy"}, false), vz = prop({"vz"}, false);
  if ((vx >= 0) != (vy >= 0) || (vx >= 0) != (vz >= 0))
    fail(src, ": line ", v.header_line, ": element 'vertex' has some but not all of vx, vy, vz");
  check_count(src, "line " + std::to_string(v.header_line), v.count);

  ply::BodyReader body(data, h, src);
  for (int e = 0; e < vi; ++e) body.skip_rows(h.elements[e], h.elements[e].count);
  size_t n = v.count;
  out.positions.resize(n);
  if (r >= 0) out.radius.resize(n);
  if (s >= 0) out.strength.resize(n);
  if (vx >= 0) out.velocity.resize(n);
  std::vector<double> row(v.properties.size());
  for (size_t i = 0; i < n; ++i) {
    body.read_row(v, row.data());
    auto where = [&] { return body.row_where(); };
    out.positions[i] = {row[x], row[y], row[z]};
    check_position(src, i, out.positions[i], where);
    if (r >= 0) {
      out.radius[i] = row[r];
      check_radius(src, i, row[r], where);
    }
    if (s >= 0) {
      out.strength[i] = row[s];
      check_strength(src, i, row[s], where);
    }
    if (vx >= 0) out.velocity[i] = {row[vx], row[vy], row[vz]};
  }
  // Elements after the vertices (faces, ...) are not needed.
}

// ---- XYZ -------------------------------------------------------------------------------

void read_xyz(const std::string& data, const std::string& src, ParticleSet& out)
{
  if (data.size() % 12 != 0)
    fail(src, ": byte offset ", data.size() / 12 * 12, ": file size ", data.size(),
         " bytes is not a multiple of 12 (x, y, z float32 per particle): truncated or not an .xyz file");
  size_t n = data.size() / 12;
  check_count(src, "file size", n);
  out.positions.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const char* p = data.data() + 12 * i;
    out.positions[i] = {load_bytes<float>(p, false), load_bytes<float>(p + 4, false), load_bytes<float>(p + 8, false)};
    check_position(src, i, out.positions[i], [&] { return "byte offset " + std::to_string(12 * i); });
  }
}

// ---- CSV -------------------------------------------------------------------------------

std::vector<std::string_view> split_csv(std::string_view line)
{
  std::vector<std::string_view> out;
  size_t start = 0;
  for (size_t i = 0; i <= line.size(); ++i)
    if (i == line.size() || line[i] == ',') {
      out.push_back(trim(line.substr(start, i - start)));
      start = i + 1;
    }
  return out;
}

void read_csv(const std::string& data, const std::string& src, ParticleSet& out)
{
  enum Col { X, Y, Z, R, S, VX, VY, VZ, NCOLS };
  static const char* names[NCOLS] = {"x", "y", "z", "radius", "strength", "vx", "vy", "vz"};
  int col[NCOLS];
  std::fill(col, col + NCOLS, -1);
  size_t fields = 0, pos = 0, line_no = 0;
  bool have_header = false;
  std::vector<std::string_view> f;
  while (pos < data.size()) {
    size_t nl = data.find('\n', pos);
    size_t end = nl == std::string::npos ? data.size() : nl;
    std::string_view line = trim(std::string_view(data.data() + pos, end - pos));
    pos = nl == std::string::npos ? data.size() : nl + 1;
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    auto bad = [&](const auto&... parts) { fail(src, ": line ", line_no, ": ", parts...); };
    f = split_csv(line);
    if (!have_header) {
      for (size_t k = 0; k < f.size(); ++k) {
        std::string_view name = f[k];
        if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
        std::string n = lower(trim(name));
        for (int c = 0; c < NCOLS; ++c)
          if (n == names[c]) {
            if (col[c] >= 0) bad("header names column '", names[c], "' twice");
            col[c] = static_cast<int>(k);
          }
      }
      for (int c : {X, Y, Z})
        if (col[c] < 0)
          bad("the header line names no '", names[c], "' column (it must name the columns: x,y,z[,radius,strength,vx,vy,vz])");
      if ((col[VX] >= 0) != (col[VY] >= 0) || (col[VX] >= 0) != (col[VZ] >= 0))
        bad("the header names some but not all of vx, vy, vz");
      fields = f.size();
      have_header = true;
      continue;
    }
    if (f.size() != fields) bad(f.size(), " fields, but the header has ", fields);
    double v[NCOLS] = {0, 0, 0, 0, 0, 0, 0, 0};
    for (int c = 0; c < NCOLS; ++c) {
      if (col[c] < 0) continue;
      std::string_view s = f[col[c]];
      if (!parse_number(s, v[c])) bad("column '", names[c], "': ", printable(s), " is not a number");
    }
    size_t i = out.positions.size();
    check_count(src, "line " + std::to_string(line_no), i + 1);
    auto where = [&] { return "line " + std::to_string(line_no); };
    glm::dvec3 p(v[X], v[Y], v[Z]);
    check_position(src, i, p, where);
    out.positions.push_back(p);
    if (col[R] >= 0) {
      check_radius(src, i, v[R], where);
      out.radius.push_back(v[R]);
    }
    if (col[S] >= 0) {
      check_strength(src, i, v[S], where);
      out.strength.push_back(v[S]);
    }
    if (col[VX] >= 0) out.velocity.push_back({v[VX], v[VY], v[VZ]});
  }
  if (!have_header) fail(src, ": no header line (only blank or comment lines)");
}

enum class Kind { Vtk, Bgeo, Ply, Xyz, Csv };

Kind format_of(const std::string& path)
{
  std::string name = lower(fs::path(path).filename().string());
  auto ends = [&](const char* e) {
    size_t n = std::strlen(e);
    return name.size() >= n && name.compare(name.size() - n, n, e) == 0;
  };
  if (ends(".vtk")) return Kind::Vtk;
  if (ends(".bgeo") || ends(".bgeo.gz")) return Kind::Bgeo;
  if (ends(".ply")) return Kind::Ply;
  if (ends(".xyz")) return Kind::Xyz;
  if (ends(".csv")) return Kind::Csv;
  std::string ext = fs::path(path).extension().string();
  fail(path, ": unknown particle format ", ext.empty() ? std::string("(no extension)") : printable(ext),
       " (expected .vtk, .bgeo, .ply, .xyz or .csv)");
}

}  // namespace

ParticleSet parse_particles(const std::string& data, const std::string& path)
{
  Kind kind = format_of(path);
  if (data.empty()) fail(path, ": empty file");
  ParticleSet out;
  out.source = path;
  switch (kind) {
    case Kind::Vtk: VtkReader(data, path, out).parse(); break;
    case Kind::Bgeo: BgeoReader(data, path, out).parse(); break;
    case Kind::Ply: read_ply(data, path, out); break;
    case Kind::Xyz: read_xyz(data, path, out); break;
    case Kind::Csv: read_csv(data, path, out); break;
  }
  return out;
}

ParticleSet read_particles(const std::string& path)
{
  format_of(path);  // an unknown format fails before the file is touched
  std::error_code ec;
  fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) fail(path, ": cannot open the particle file (no such file)");
  if (fs::is_directory(st)) fail(path, ": is a folder, not a particle file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, ": cannot open the particle file");
  in.seekg(0, std::ios::end);
  std::streamoff size = in.tellg();
  if (size < 0) fail(path, ": cannot read the particle file (not seekable)");
  if (static_cast<uint64_t>(size) > kMaxFileBytes)
    fail(path, ": file of ", size, " bytes exceeds the limit of ", kMaxFileBytes, " bytes");
  in.seekg(0, std::ios::beg);
  std::string data(static_cast<size_t>(size), '\0');
  in.read(data.data(), size);
  if (in.gcount() != size) fail(path, ": read error after ", in.gcount(), " of ", size, " bytes");
  return parse_particles(data, path);
}

}  // namespace bc
