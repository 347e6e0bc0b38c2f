// VTK XML particle files: UnstructuredGrid (.vtu) and PolyData (.vtp), as ParaView and newer
// SPlisHSPlasH write them. Data arrays in format="ascii", "binary" (base64, raw or
// vtkZLibDataCompressor or vtkLZ4DataCompressor blocks) or "appended" (<AppendedData
// encoding="raw" or "base64">),
// either byte order, UInt32 or UInt64 headers, several Pieces. The XML is read by a small
// tokenizer of its own (elements, attributes, comments, processing instructions, CDATA): the
// files are simple, and the appended section is raw bytes that no XML parser accepts anyway.
#include <zlib.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cstring>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "io/byte_order.h"
#include "io/particles/particle_formats.h"
#include "io/particles/vtk_types.h"

namespace bc::particles {
namespace {

VType xml_type(std::string_view name)
{
  if (name == "Int8") return VType::I8;
  if (name == "UInt8") return VType::U8;
  if (name == "Int16") return VType::I16;
  if (name == "UInt16") return VType::U16;
  if (name == "Int32") return VType::I32;
  if (name == "UInt32") return VType::U32;
  if (name == "Int64") return VType::I64;
  if (name == "UInt64") return VType::U64;
  if (name == "Float32") return VType::F32;
  if (name == "Float64") return VType::F64;
  return VType::None;
}

// -1: not a base64 digit.
constexpr std::array<int8_t, 256> kBase64 = [] {
  std::array<int8_t, 256> t{};
  t.fill(-1);
  const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(digits[i])] = static_cast<int8_t>(i);
  return t;
}();

// An element or attribute name from the file, for messages: printable, without printable's quotes.
std::string shown(std::string_view name)
{
  std::string p = printable(name);
  return p.substr(1, p.size() - 2);
}

// Decodes one LZ4 block (the raw block format, as vtkLZ4DataCompressor writes it with
// LZ4_compress_default) into exactly dst_size bytes; "" on success, else the cause.
std::string lz4_block(std::string_view src, char* dst, uint64_t dst_size)
{
  const auto* in = reinterpret_cast<const unsigned char*>(src.data());
  const size_t n = src.size();
  size_t ip = 0;
  uint64_t op = 0;
  auto length = [&](size_t len) -> std::optional<size_t> {  // a 4-bit length of 15 goes on in bytes of 255
    if (len != 15) return len;
    unsigned char b;
    do {
      if (ip >= n) return std::nullopt;
      b = in[ip++];
      len += b;
    } while (b == 255);
    return len;
  };
  while (ip < n) {
    const unsigned char token = in[ip++];
    std::optional<size_t> literals = length(token >> 4);
    if (!literals || *literals > n - ip) return "truncated LZ4 data (a literal run past the end of the block)";
    if (*literals > dst_size - op) return "LZ4 data inflates to more than the " + std::to_string(dst_size) + " bytes the header gives";
    std::memcpy(dst + op, in + ip, *literals);
    ip += *literals;
    op += *literals;
    if (ip == n) break;  // the last sequence holds only literals
    if (n - ip < 2) return "truncated LZ4 data (a match offset past the end of the block)";
    const size_t offset = in[ip] | (size_t(in[ip + 1]) << 8);
    ip += 2;
    if (offset == 0 || offset > op) return "corrupt LZ4 data (a match offset of " + std::to_string(offset) + " before the start)";
    std::optional<size_t> match = length(token & 15);
    if (!match) return "truncated LZ4 data (a match length past the end of the block)";
    const uint64_t m = *match + 4;
    if (m > dst_size - op) return "LZ4 data inflates to more than the " + std::to_string(dst_size) + " bytes the header gives";
    if (offset >= m) std::memcpy(dst + op, dst + op - offset, m);
    else
      for (uint64_t k = 0; k < m; ++k) dst[op + k] = dst[op + k - offset];  // overlapping: a repeating pattern
    op += m;
  }
  if (op != dst_size) return "LZ4 data inflates to " + std::to_string(op) + " bytes, the header gives " + std::to_string(dst_size);
  return {};
}

// One start or end tag.
struct Tag {
  std::string_view name;
  std::vector<std::pair<std::string_view, std::string>> attributes;
  size_t at = 0;  // offset of its '<'
  bool closing = false, self_closing = false;

  const std::string* find(std::string_view key) const
  {
    for (const auto& [k, v] : attributes)
      if (k == key) return &v;
    return nullptr;
  }
};

enum class Role { Points, Radius, Strength, Velocity };
enum class Encoding { Ascii, Base64, Appended };

// A data array that is read: where it is and how its values are stored.
struct ArrayRef {
  std::string label;  // "line 12: <DataArray Name="radius"> in Piece 0", for messages
  Role role = Role::Points;
  VType type = VType::None;
  std::string type_name;
  uint64_t components = 1;
  Encoding encoding = Encoding::Ascii;
  uint64_t offset = 0;                              // into the appended data
  std::vector<std::pair<size_t, size_t>> text;      // inline content: [begin, end) segments
  std::string joined;                               // the segments joined, when there are several
};

struct PieceRef {
  std::string label;  // "line 4: Piece 0"
  uint64_t points = 0;
  std::optional<ArrayRef> positions;
  std::vector<ArrayRef> attributes;
};

// Bytes taken in order from raw data or from base64 text. Base64 is decoded group by group, so
// that a header encoded on its own (its padding ending the group) and one encoded together with
// the data read alike, as VTK writes both.
class ByteStream {
 public:
  // Decoded base64 goes into `buffer`, which must outlive the views take() returns.
  ByteStream(std::string_view s, bool base64, std::string& buffer) : s_(s), base64_(base64), buf_(buffer) {}

  // At most this many bytes can still come (exact for raw data).
  uint64_t bound() const { return base64_ ? (s_.size() - p_) / 4 * 3 + (pending_.size() - pending_pos_) : s_.size() - p_; }

  // The next n bytes, valid until the next call; `fail_with(cause)` reports an error.
  // Sizes are checked against what is left before anything is allocated.
  template <typename Fail>
  std::string_view take(uint64_t n, Fail&& fail_with)
  {
    if (n > bound())
      fail_with(std::to_string(n) + " bytes are needed but at most " + std::to_string(bound()) +
                " are left (truncated data or a wrong size)");
    if (!base64_) {
      std::string_view v = s_.substr(p_, n);
      p_ += n;
      return v;
    }
    buf_.resize(n);
    size_t got = 0;
    while (got < n && pending_pos_ < pending_.size()) buf_[got++] = pending_[pending_pos_++];
    while (got < n) {
      // Fast path: four digits in a row.
      if (p_ + 4 <= s_.size() && n - got >= 3) {
        int a = kBase64[static_cast<unsigned char>(s_[p_])], b = kBase64[static_cast<unsigned char>(s_[p_ + 1])];
        int c = kBase64[static_cast<unsigned char>(s_[p_ + 2])], d = kBase64[static_cast<unsigned char>(s_[p_ + 3])];
        if ((a | b | c | d) >= 0) {
          uint32_t v = (uint32_t(a) << 18) | (uint32_t(b) << 12) | (uint32_t(c) << 6) | uint32_t(d);
          buf_[got] = static_cast<char>(v >> 16);
          buf_[got + 1] = static_cast<char>(v >> 8);
          buf_[got + 2] = static_cast<char>(v);
          got += 3;
          p_ += 4;
          continue;
        }
      }
      char bytes[3];
      int k = group(bytes, fail_with, got, n);
      int used = static_cast<int>(std::min<uint64_t>(k, n - got));
      std::copy(bytes, bytes + used, buf_.data() + got);
      got += used;
      pending_.assign(bytes + used, bytes + k);
      pending_pos_ = 0;
    }
    return buf_;
  }

 private:
  // One group of four characters (whitespace skipped), decoded into 1-3 bytes.
  template <typename Fail>
  int group(char* out, Fail& fail_with, size_t got, uint64_t n)
  {
    uint32_t v = 0;
    int k = 0, pad = 0;
    while (k < 4) {
      if (p_ >= s_.size())
        fail_with(k ? std::string("truncated base64 data: it ends inside a group of 4 characters")
                    : "truncated base64 data: it ends after " + std::to_string(got) + " of " + std::to_string(n) + " bytes");
      char c = s_[p_++];
      if (is_space(c)) continue;
      int d = kBase64[static_cast<unsigned char>(c)];
      if (c == '=' && k >= 2) {
        ++pad;
        d = 0;
      } else if (d < 0 || pad > 0) {
        fail_with("invalid base64 character " + printable(std::string_view(&c, 1)) + " at character " +
                  std::to_string(p_ - 1) + " of the data");
      }
      v = (v << 6) | static_cast<uint32_t>(d);
      ++k;
    }
    out[0] = static_cast<char>(v >> 16);
    out[1] = static_cast<char>(v >> 8);
    out[2] = static_cast<char>(v);
    return 3 - pad;
  }

  std::string_view s_;
  bool base64_;
  size_t p_ = 0;
  std::string& buf_;
  std::string pending_;
  size_t pending_pos_ = 0;
};

class VtkXmlReader {
 public:
  VtkXmlReader(std::string_view data, const std::string& source, ParticleSet& out) : d_(data), src_(source), out_(out) {}

  void parse()
  {
    scan();
    if (!have_root_) fail(src_, ": not a VTK XML file (no <VTKFile> element)");
    if (pieces_.empty()) fail(src_, ": line ", line_of(dataset_at_), ": <", dataset_, "> has no <Piece>");
    for (size_t k = 0; k < pieces_.size(); ++k) read_piece(pieces_[k]);
  }

 private:
  // Lines are counted on from the last offset asked for when they can be: the labels of the
  // arrays ask in file order, so that a file of many arrays is still read in linear time.
  size_t line_of(size_t off) const
  {
    off = std::min(off, d_.size());
    if (off < counted_to_) counted_to_ = 0, counted_lines_ = 1;
    counted_lines_ += std::count(d_.begin() + static_cast<std::ptrdiff_t>(counted_to_), d_.begin() + static_cast<std::ptrdiff_t>(off), '\n');
    counted_to_ = off;
    return counted_lines_;
  }
  template <typename... Parts>
  [[noreturn]] void bad(size_t off, const Parts&... parts) const
  {
    if (!have_root_) fail(src_, ": line ", line_of(off), ": not a VTK XML file: ", parts...);  // garbage before any element
    fail(src_, ": line ", line_of(off), ": ", parts...);
  }

  // ---- the XML ---------------------------------------------------------------------------

  static bool is_name_char(char c) { return !is_space(c) && c != '/' && c != '>' && c != '=' && c != '<'; }

  std::string unescape(std::string_view v, size_t at) const
  {
    std::string out;
    for (size_t i = 0; i < v.size(); ++i) {
      if (v[i] != '&') {
        out += v[i];
        continue;
      }
      size_t semi = v.find(';', i);
      std::string_view e = semi == std::string_view::npos ? std::string_view() : v.substr(i + 1, semi - i - 1);
      char c = e == "lt" ? '<' : e == "gt" ? '>' : e == "amp" ? '&' : e == "quot" ? '"' : e == "apos" ? '\'' : 0;
      if (!c) bad(at, "unsupported character reference in attribute value ", printable(v.substr(i)));
      out += c;
      i = semi;
    }
    return out;
  }

  // The tag at pos_ (a '<' not starting a comment, a declaration or a processing instruction).
  Tag read_tag()
  {
    Tag t;
    t.at = pos_++;
    if (pos_ < d_.size() && d_[pos_] == '/') {
      t.closing = true;
      ++pos_;
    }
    size_t start = pos_;
    while (pos_ < d_.size() && is_name_char(d_[pos_])) ++pos_;
    t.name = std::string_view(d_.data() + start, pos_ - start);
    if (t.name.empty()) bad(t.at, "'<' is not followed by an element name");
    while (true) {
      while (pos_ < d_.size() && is_space(d_[pos_])) ++pos_;
      if (pos_ >= d_.size()) bad(t.at, "truncated: the tag <", shown(t.name), " is not closed with '>'");
      char c = d_[pos_];
      if (c == '>') {
        ++pos_;
        return t;
      }
      if (c == '/' && !t.closing && pos_ + 1 < d_.size() && d_[pos_ + 1] == '>') {
        pos_ += 2;
        t.self_closing = true;
        return t;
      }
      if (t.closing) bad(t.at, "unexpected ", printable(std::string_view(&c, 1)), " in the end tag </", shown(t.name), ">");
      size_t ns = pos_;
      while (pos_ < d_.size() && is_name_char(d_[pos_])) ++pos_;
      std::string_view key(d_.data() + ns, pos_ - ns);
      if (key.empty()) bad(t.at, "<", shown(t.name), ">: unexpected ", printable(std::string_view(&c, 1)));
      while (pos_ < d_.size() && is_space(d_[pos_])) ++pos_;
      if (pos_ >= d_.size() || d_[pos_] != '=')
        bad(t.at, "<", shown(t.name), ">: attribute ", printable(key), " has no '=value'");
      ++pos_;
      while (pos_ < d_.size() && is_space(d_[pos_])) ++pos_;
      if (pos_ >= d_.size() || (d_[pos_] != '"' && d_[pos_] != '\''))
        bad(t.at, "<", shown(t.name), ">: the value of attribute ", printable(key), " is not quoted");
      char q = d_[pos_++];
      size_t end = d_.find(q, pos_);
      if (end == std::string::npos)
        bad(t.at, "truncated: <", shown(t.name), ">: the value of attribute ", printable(key), " is not closed");
      t.attributes.emplace_back(key, unescape(std::string_view(d_.data() + pos_, end - pos_), t.at));
      pos_ = end + 1;
    }
  }

  void skip_past(std::string_view end, const char* what)
  {
    size_t e = d_.find(end, pos_);
    if (e == std::string::npos) bad(pos_, "truncated: ", what, " is not closed with '", end, "'");
    pos_ = e + end.size();
  }

  void scan()
  {
    std::vector<std::string_view> open;
    while (true) {
      size_t lt = d_.find('<', pos_);
      size_t text_end = lt == std::string::npos ? d_.size() : lt;
      // Only the array's own text: not that of elements inside it (<InformationKey>, as ParaView writes).
      const bool collect = collecting_ && open.size() == collect_depth_;
      if (collect && text_end > pos_) collecting_->text.emplace_back(pos_, text_end);
      if (lt == std::string::npos) break;
      pos_ = lt;
      if (d_.compare(pos_, 4, "<!--") == 0) {
        skip_past("-->", "a comment");
      } else if (d_.compare(pos_, 2, "<?") == 0) {
        skip_past("?>", "a processing instruction");
      } else if (d_.compare(pos_, 9, "<![CDATA[") == 0) {
        size_t start = pos_ + 9;
        skip_past("]]>", "a CDATA section");
        if (collect) collecting_->text.emplace_back(start, pos_ - 3);
      } else if (d_.compare(pos_, 2, "<!") == 0) {
        skip_past(">", "a declaration");
      } else {
        Tag t = read_tag();
        if (t.closing) {
          if (open.empty() || open.back() != t.name)
            bad(t.at, "</", shown(t.name), "> does not close ",
                open.empty() ? std::string("any element") : "<" + shown(open.back()) + ">");
          close(t.name);
          open.pop_back();
          if (open.empty()) return;  // the end of <VTKFile>: anything after it is ignored
          continue;
        }
        start(t, open);
        if (t.name == "AppendedData") return;  // raw bytes follow: no more XML to read
        if (t.self_closing) close(t.name);
        else open.push_back(t.name);
        if (collecting_ && collect_depth_ == 0) collect_depth_ = open.size();
      }
    }
    if (!have_root_) return;
    if (!open.empty()) fail(src_, ": truncated: the file ends inside <", shown(open.back()), ">");
  }

  uint64_t count_attribute(const Tag& t, const char* key, uint64_t fallback, bool required) const
  {
    const std::string* v = t.find(key);
    if (!v) {
      if (required) bad(t.at, "<", t.name, "> has no ", key, " attribute");
      return fallback;
    }
    uint64_t n = 0;
    auto [end, ec] = std::from_chars(v->data(), v->data() + v->size(), n);
    if (ec != std::errc() || end != v->data() + v->size() || n > (1ull << 40))
      bad(t.at, "<", t.name, ">: ", key, "=", printable(*v), " is not a valid count");
    return n;
  }

  void start(const Tag& t, const std::vector<std::string_view>& open)
  {
    std::string_view parent = open.empty() ? std::string_view() : open.back();
    if (open.empty()) {
      if (t.name != "VTKFile")
        bad(t.at, "the first element is <", shown(t.name), ">, expected <VTKFile>");
      root(t);
    } else if (open.size() == 1 && t.name == dataset_) {
      dataset_at_ = t.at;
    } else if (t.name == "Piece" && open.size() == 2 && parent == dataset_) {
      PieceRef p;
      p.label = "line " + std::to_string(line_of(t.at)) + ": Piece " + std::to_string(pieces_.size());
      p.points = count_attribute(t, "NumberOfPoints", 0, true);
      pieces_.push_back(std::move(p));
    } else if (t.name == "DataArray" && open.size() == 4 && open[2] == "Piece" && open[1] == dataset_ &&
               (parent == "Points" || parent == "PointData")) {
      data_array(t, parent == "Points");
    } else if (t.name == "AppendedData" && open.size() == 1) {
      appended(t);
    }
  }

  void close(std::string_view name)
  {
    if (name == "DataArray") {
      collecting_ = nullptr;
      collect_depth_ = 0;
    }
  }

  void root(const Tag& t)
  {
    have_root_ = true;
    const std::string* type = t.find("type");
    if (!type) bad(t.at, "<VTKFile> has no type attribute");
    if (*type != "UnstructuredGrid" && *type != "PolyData")
      bad(t.at, "<VTKFile type=", printable(*type), "> is not supported (expected UnstructuredGrid or PolyData)");
    dataset_ = *type;
    const std::string* order = t.find("byte_order");
    if (order && *order != "LittleEndian" && *order != "BigEndian")
      bad(t.at, "<VTKFile byte_order=", printable(*order), ">: expected LittleEndian or BigEndian");
    big_endian_ = order && *order == "BigEndian";
    const std::string* header = t.find("header_type");
    if (header && *header != "UInt32" && *header != "UInt64")
      bad(t.at, "<VTKFile header_type=", printable(*header), ">: expected UInt32 or UInt64");
    header_bytes_ = header && *header == "UInt64" ? 8 : 4;
    const std::string* compressor = t.find("compressor");
    compressor_ = !compressor || compressor->empty()        ? Compressor::None
                  : *compressor == "vtkZLibDataCompressor" ? Compressor::Zlib
                  : *compressor == "vtkLZ4DataCompressor"  ? Compressor::Lz4
                                                           : Compressor::Unsupported;
    if (compressor_ == Compressor::Unsupported)
      bad(t.at, "<VTKFile compressor=", printable(*compressor),
          "> is not supported (expected vtkZLibDataCompressor or vtkLZ4DataCompressor; save uncompressed, with zlib or LZ4)");
  }

  void data_array(const Tag& t, bool points)
  {
    PieceRef& piece = pieces_.back();
    const std::string* name = t.find("Name");
    ArrayRef a;
    a.label = "line " + std::to_string(line_of(t.at)) + ": <DataArray" + (name ? " Name=\"" + shown(*name) + "\"" : std::string()) +
              "> in " +
              (points ? "<Points> of " : "") + piece.label.substr(piece.label.find("Piece"));
    auto bad_array = [&](const auto&... parts) { fail(src_, ": ", a.label, ": ", parts...); };
    if (points) {
      if (piece.positions) bad_array("a second <DataArray> in <Points>");
      a.role = Role::Points;
    } else {
      Attr kind = name ? attribute_of(*name) : Attr::None;
      if (kind == Attr::None) return;  // an array not used: not read at all
      a.role = kind == Attr::Radius ? Role::Radius : kind == Attr::Strength ? Role::Strength : Role::Velocity;
      for (const ArrayRef& other : piece.attributes)
        if (other.role == a.role) bad_array("a second radius/strength/velocity array of this kind (", other.label, ")");
    }
    a.components = count_attribute(t, "NumberOfComponents", 1, false);
    uint64_t want = a.role == Role::Points || a.role == Role::Velocity ? 3 : 1;
    if (a.components != want) bad_array("has ", a.components, " components, expected ", want);
    const std::string* type = t.find("type");
    if (!type) bad_array("no type attribute");
    a.type = xml_type(*type);
    a.type_name = *type;
    if (a.type == VType::None)
      bad_array("type=", printable(*type), " is not supported (expected Float32, Float64 or an integer type)");
    const std::string* format = t.find("format");
    if (!format || *format == "ascii") a.encoding = Encoding::Ascii;
    else if (*format == "binary") a.encoding = Encoding::Base64;
    else if (*format == "appended") a.encoding = Encoding::Appended;
    else bad_array("format=", printable(*format), " is not supported (expected ascii, binary or appended)");
    if (a.encoding == Encoding::Appended) a.offset = count_attribute(t, "offset", 0, true);
    std::vector<ArrayRef>* list = nullptr;
    if (points) piece.positions = std::move(a);
    else (list = &piece.attributes)->push_back(std::move(a));
    ArrayRef& stored = points ? *piece.positions : list->back();
    if (!t.self_closing && stored.encoding != Encoding::Appended) collecting_ = &stored;
  }

  void appended(const Tag& t)
  {
    const std::string* enc = t.find("encoding");
    if (!enc || (*enc != "raw" && *enc != "base64"))
      bad(t.at, "<AppendedData> needs encoding=\"raw\" or \"base64\", got ",
          enc ? printable(*enc) : std::string("no encoding attribute"));
    appended_base64_ = *enc == "base64";
    if (t.self_closing) {
      appended_start_ = appended_end_ = pos_;
      return;
    }
    while (pos_ < d_.size() && is_space(d_[pos_])) ++pos_;
    if (pos_ >= d_.size() || d_[pos_] != '_') bad(t.at, "<AppendedData>: the data must start with '_'");
    appended_start_ = pos_ + 1;
    // Raw data may hold any byte, but not before its own end tag: the last </AppendedData> ends
    // it (the end of the file when it was cut), so that a short array never reads the XML after it.
    size_t end_tag = d_.rfind("</AppendedData>");
    appended_end_ = end_tag == std::string::npos || end_tag < appended_start_ ? d_.size() : end_tag;
    if (appended_base64_) appended_end_ = std::min(appended_end_, d_.find('<', appended_start_));
  }

  // ---- the values ------------------------------------------------------------------------

  template <typename... Parts>
  [[noreturn]] void bad_array(const ArrayRef& a, const Parts&... parts) const
  {
    fail(src_, ": ", a.label, ": ", parts...);
  }

  [[noreturn]] void wrong_count(const ArrayRef& a, uint64_t values, uint64_t points) const
  {
    if (a.components == 1) bad_array(a, values, " values for ", points, " points");
    bad_array(a, values, " values for ", points, " points of ", a.components, " components (expected ", a.components * points, ")");
  }

  std::string_view inline_text(ArrayRef& a) const
  {
    if (a.text.empty()) return {};
    if (a.text.size() == 1) return std::string_view(d_.data() + a.text[0].first, a.text[0].second - a.text[0].first);
    a.joined.clear();
    for (auto [b, e] : a.text) a.joined.append(d_, b, e - b).push_back('\n');
    return a.joined;
  }

  // The array's decoded bytes (n tuples), checked against the sizes in the file.
  std::string_view binary_bytes(ArrayRef& a, uint64_t n)
  {
    const uint64_t type_size = vtk_size(a.type), want = a.components * n * type_size;
    std::string_view source;
    bool base64 = true;
    if (a.encoding == Encoding::Base64) {
      source = inline_text(a);
    } else {
      if (appended_start_ == std::string::npos) bad_array(a, "format=\"appended\", but the file has no <AppendedData>");
      uint64_t size = appended_end_ - appended_start_;
      if (a.offset > size)
        bad_array(a, "offset ", a.offset, " is past the end of the appended data (", size, appended_base64_ ? " characters)" : " bytes)");
      source = std::string_view(d_.data() + appended_start_ + a.offset, size - a.offset);
      base64 = appended_base64_;
    }
    ByteStream in(source, base64, decoded_);
    std::string what;
    auto failing = [&](const std::string& cause) { bad_array(a, what, ": ", cause); };
    auto header = [&](const char* part) {
      what = part;
      const char* p = in.take(header_bytes_, failing).data();
      return header_bytes_ == 8 ? load_bytes<uint64_t>(p, big_endian_) : load_bytes<uint32_t>(p, big_endian_);
    };
    auto check_total = [&](uint64_t bytes) {
      if (bytes % type_size)
        bad_array(a, "the header gives ", bytes, " bytes, not a whole number of ", a.type_name, " values (", type_size, " bytes)");
      if (bytes != want) wrong_count(a, bytes / type_size, n);
    };
    if (compressor_ == Compressor::None) {
      check_total(header("the header (byte count)"));
      what = "the data";
      return in.take(want, failing);
    }
    const uint64_t blocks = header("the compression header (block count)");
    const uint64_t block_size = header("the compression header (block size)");
    const uint64_t last_size = header("the compression header (last block size)");
    if (blocks > in.bound() / header_bytes_)
      bad_array(a, "the compression header claims ", blocks, " blocks, more than the data can describe (truncated or corrupt)");
    if (last_size > block_size) bad_array(a, "the last block size ", last_size, " exceeds the block size ", block_size);
    if (blocks > 0 && block_size == 0) bad_array(a, "the compression header gives a block size of 0");
    const uint64_t full = last_size ? blocks - (blocks > 0) : blocks;
    if (block_size && full > (1ull << 50) / block_size) bad_array(a, "the compression header's sizes overflow");
    const uint64_t total = blocks == 0 ? 0 : full * block_size + (last_size ? last_size : 0);
    check_total(total);
    what = "the compression header (compressed sizes)";
    std::string_view size_bytes = in.take(blocks * header_bytes_, failing);
    std::vector<uint64_t> sizes(blocks);
    uint64_t compressed = 0;
    for (uint64_t b = 0; b < blocks; ++b) {
      const char* p = size_bytes.data() + b * header_bytes_;
      sizes[b] = header_bytes_ == 8 ? load_bytes<uint64_t>(p, big_endian_) : load_bytes<uint32_t>(p, big_endian_);
      compressed += sizes[b];
      if (sizes[b] > in.bound() || compressed > in.bound())
        bad_array(a, "compressed blocks 0..", b, " claim ", compressed, " bytes, but at most ", in.bound(),
                  " are left (truncated data or a corrupt header)");
    }
    // zlib inflates at most about 1032:1, LZ4 about 255:1: a larger claim is a corrupt header,
    // refused before allocating.
    if (total > (compressor_ == Compressor::Zlib ? 1100 : 260) * compressed + 64 * blocks)
      bad_array(a, "the compression header claims ", total, " bytes from ", compressed, " compressed bytes, more than ",
                compressor_ == Compressor::Zlib ? "zlib" : "LZ4", " can produce");
    inflated_.resize(total);
    uint64_t at = 0;
    for (uint64_t b = 0; b < blocks; ++b) {
      what = "compressed block " + std::to_string(b);
      std::string_view z = in.take(sizes[b], failing);
      const uint64_t expect = b + 1 == blocks && last_size ? last_size : block_size;
      if (compressor_ == Compressor::Lz4) {
        if (std::string cause = lz4_block(z, inflated_.data() + at, expect); !cause.empty()) bad_array(a, what, ": ", cause);
        at += expect;
        continue;
      }
      uLongf got = static_cast<uLongf>(expect);
      int rc = uncompress(reinterpret_cast<Bytef*>(inflated_.data() + at), &got, reinterpret_cast<const Bytef*>(z.data()),
                          static_cast<uLong>(z.size()));
      if (rc != Z_OK || got != expect)
        bad_array(a, what, ": ",
                  rc == Z_BUF_ERROR ? "inflates to more than the " + std::to_string(expect) + " bytes the header gives, or is truncated"
                  : rc == Z_OK      ? "inflates to " + std::to_string(got) + " bytes, the header gives " + std::to_string(expect)
                                    : std::string("corrupt zlib data (") + zError(rc) + ")");
      at += expect;
    }
    return inflated_;
  }

  // Reads n K-tuples of `a`: ready() once the values are known to be there, then sink(i, tuple).
  template <int K, typename Ready, typename Sink>
  void read_array(ArrayRef& a, uint64_t n, Ready ready, Sink sink)
  {
    if (a.encoding != Encoding::Ascii) {
      std::string_view bytes = binary_bytes(a, n);
      ready();
      for_each_vtk_tuple<K>(a.type, big_endian_, bytes.data(), 0, n, [&](uint64_t i, const std::array<double, K>& v, size_t) {
        sink(i, v);
      });
      return;
    }
    std::string_view s = inline_text(a);
    uint64_t values = 0;
    for (size_t i = 0; i < s.size(); ++i) values += !is_space(s[i]) && (i == 0 || is_space(s[i - 1]));
    if (values != K * n) wrong_count(a, values, n);
    ready();
    std::array<double, K> v;
    size_t p = 0;
    for (uint64_t i = 0; i < n; ++i) {
      for (int k = 0; k < K; ++k) {
        while (p < s.size() && is_space(s[p])) ++p;
        size_t start = p;
        while (p < s.size() && !is_space(s[p])) ++p;
        std::string_view tok = s.substr(start, p - start);
        if (!parse_number(tok, v[k])) bad_array(a, "value ", K * i + k, ": ", printable(tok), " is not a number");
      }
      sink(i, v);
    }
  }

  void read_piece(PieceRef& piece)
  {
    const size_t base = out_.positions.size();
    const uint64_t n = piece.points;
    check_count(src_, piece.label, base + n);
    if (!piece.positions) {
      if (n > 0) fail(src_, ": ", piece.label, ": NumberOfPoints=", n, " but no <Points> <DataArray>");
    } else {
      ArrayRef& a = *piece.positions;
      auto where = [&] { return a.label; };
      // reserve and push_back: the memory is touched once, as it is written (resize would zero it first).
      read_array<3>(a, n, [&] { out_.positions.reserve(base + n); }, [&](uint64_t i, const std::array<double, 3>& v) {
        glm::dvec3 p(v[0], v[1], v[2]);
        check_position(src_, base + i, p, where);
        out_.positions.push_back(p);
      });
    }
    for (ArrayRef& a : piece.attributes) {
      auto where = [&] { return a.label; };
      const char* kind = a.role == Role::Radius ? "radius" : a.role == Role::Strength ? "strength" : "velocity";
      size_t have = a.role == Role::Radius ? out_.radius.size() : a.role == Role::Strength ? out_.strength.size() : out_.velocity.size();
      if (have != base) bad_array(a, "an earlier Piece has no ", kind, " array (every Piece needs one, or none)");
      if (a.role == Role::Velocity) {
        read_array<3>(a, n, [&] { out_.velocity.reserve(base + n); },
                      [&](uint64_t, const std::array<double, 3>& v) { out_.velocity.emplace_back(v[0], v[1], v[2]); });
      } else if (a.role == Role::Radius) {
        read_array<1>(a, n, [&] { out_.radius.reserve(base + n); }, [&](uint64_t i, const std::array<double, 1>& v) {
          check_radius(src_, base + i, v[0], where);
          out_.radius.push_back(v[0]);
        });
      } else {
        read_array<1>(a, n, [&] { out_.strength.reserve(base + n); }, [&](uint64_t i, const std::array<double, 1>& v) {
          check_strength(src_, base + i, v[0], where);
          out_.strength.push_back(v[0]);
        });
      }
    }
    auto lacks = [&](size_t size, const char* kind) {
      if (size != 0 && size != base + n)
        fail(src_, ": ", piece.label, ": no ", kind, " array, but an earlier Piece has one (every Piece needs one, or none)");
    };
    lacks(out_.radius.size(), "radius");
    lacks(out_.strength.size(), "strength");
    lacks(out_.velocity.size(), "velocity");
  }

  std::string_view d_;
  const std::string& src_;
  ParticleSet& out_;
  size_t pos_ = 0;
  bool have_root_ = false;
  std::string dataset_;
  size_t dataset_at_ = 0;
  enum class Compressor { None, Zlib, Lz4, Unsupported };
  Compressor compressor_ = Compressor::None;
  bool big_endian_ = false, appended_base64_ = false;
  int header_bytes_ = 4;
  std::vector<PieceRef> pieces_;
  ArrayRef* collecting_ = nullptr;  // the array whose inline text is being gathered
  size_t collect_depth_ = 0;        // the depth of its element
  size_t appended_start_ = std::string::npos, appended_end_ = std::string::npos;
  mutable size_t counted_to_ = 0, counted_lines_ = 1;  // line_of's memo: the line at offset counted_to_
  std::string decoded_, inflated_;  // an array's base64-decoded and inflated bytes
};

}  // namespace

void read_vtk_xml(std::string_view data, const std::string& source, ParticleSet& out)
{
  VtkXmlReader(data, source, out).parse();
}

}  // namespace bc::particles
