// VTK legacy particle files: ASCII or BINARY (big-endian), DATASET UNSTRUCTURED_GRID or POLYDATA.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "core/error.h"
#include "io/particles/particle_formats.h"
#include "io/particles/vtk_types.h"

namespace bc::particles {
namespace {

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

class VtkReader {
 public:
  VtkReader(std::string_view data, const std::string& source, ParticleSet& out)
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
      for_each_vtk_tuple<K>(t, true, d_.data(), pos_, n, sink);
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

  std::string_view d_;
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

}  // namespace

void read_vtk(std::string_view data, const std::string& source, ParticleSet& out)
{
  VtkReader(data, source, out).parse();
}

}  // namespace bc::particles
