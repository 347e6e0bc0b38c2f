#include "io/ply_file.h"
#include "io/byte_order.h"
#include "io/text_tokens.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <sstream>
#include <string_view>

#include "core/error.h"

namespace bc::ply {
namespace {

using text::is_space;
using text::parse_number;

inline std::vector<std::string_view> split(std::string_view line) { return text::split_whitespace(line); }


Type parse_type(std::string_view s)
{
  if (s == "char" || s == "int8") return Type::Int8;
  if (s == "uchar" || s == "uint8") return Type::UInt8;
  if (s == "short" || s == "int16") return Type::Int16;
  if (s == "ushort" || s == "uint16") return Type::UInt16;
  if (s == "int" || s == "int32") return Type::Int32;
  if (s == "uint" || s == "uint32") return Type::UInt32;
  if (s == "float" || s == "float32") return Type::Float32;
  if (s == "double" || s == "float64") return Type::Float64;
  return Type::None;
}

bool is_integer_type(Type t) { return t != Type::Float32 && t != Type::Float64 && t != Type::None; }

}  // namespace

int type_size(Type t)
{
  switch (t) {
    case Type::Int8:
    case Type::UInt8: return 1;
    case Type::Int16:
    case Type::UInt16: return 2;
    case Type::Int32:
    case Type::UInt32:
    case Type::Float32: return 4;
    case Type::Float64: return 8;
    case Type::None: return 0;
  }
  return 0;
}

const char* type_name(Type t)
{
  switch (t) {
    case Type::Int8: return "char";
    case Type::UInt8: return "uchar";
    case Type::Int16: return "short";
    case Type::UInt16: return "ushort";
    case Type::Int32: return "int";
    case Type::UInt32: return "uint";
    case Type::Float32: return "float";
    case Type::Float64: return "double";
    case Type::None: return "none";
  }
  return "?";
}

int Element::find(const std::string& property) const
{
  for (size_t i = 0; i < properties.size(); ++i)
    if (properties[i].name == property) return static_cast<int>(i);
  return -1;
}

bool Element::has_lists() const
{
  for (const Property& p : properties)
    if (p.is_list()) return true;
  return false;
}

uint64_t Element::min_row_bytes() const
{
  uint64_t n = 0;
  for (const Property& p : properties) n += type_size(p.is_list() ? p.count_type : p.type);
  return n;
}

int Header::find(const std::string& element) const
{
  for (size_t i = 0; i < elements.size(); ++i)
    if (elements[i].name == element) return static_cast<int>(i);
  return -1;
}

Header parse_header(std::string_view data, const std::string& source)
{
  if (data.empty()) fail(source, ": empty file");
  Header h;
  size_t pos = 0;
  int line_no = 0;
  bool have_format = false, ended = false;
  while (pos < data.size()) {
    size_t nl = data.find('\n', pos);
    size_t end = nl == std::string::npos ? data.size() : nl;
    std::string_view line(data.data() + pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++line_no;
    pos = nl == std::string::npos ? data.size() : nl + 1;
    if (line_no == 1) {
      if (line != "ply") fail(source, ": line 1: not a PLY file (the first line must be 'ply')");
      continue;
    }
    std::vector<std::string_view> t = split(line);
    if (t.empty()) continue;
    auto bad = [&](const auto&... parts) { fail(source, ": line ", line_no, ": ", parts...); };
    if (t[0] == "comment" || t[0] == "obj_info") {
      size_t at = line.find(t[0]) + t[0].size();
      std::string_view rest = line.substr(at);
      while (!rest.empty() && is_space(rest.front())) rest.remove_prefix(1);
      h.comments.emplace_back(rest);
    } else if (t[0] == "format") {
      if (have_format) bad("second 'format' line");
      if (t.size() != 3) bad("expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      if (t[1] == "ascii") h.format = Format::Ascii;
      else if (t[1] == "binary_little_endian") h.format = Format::BinaryLittleEndian;
      else if (t[1] == "binary_big_endian") h.format = Format::BinaryBigEndian;
      else bad("unknown format '", t[1], "' (expected ascii, binary_little_endian or binary_big_endian)");
      if (t[2] != "1.0" && t[2] != "1") bad("unsupported PLY version '", t[2], "' (expected 1.0)");
      have_format = true;
    } else if (t[0] == "element") {
      if (!have_format) bad("'element' before the 'format' line");
      if (t.size() != 3) bad("expected 'element NAME COUNT'");
      Element e;
      e.name = std::string(t[1]);
      e.header_line = line_no;
      auto [p, ec] = std::from_chars(t[2].data(), t[2].data() + t[2].size(), e.count);
      if (ec != std::errc() || p != t[2].data() + t[2].size())
        bad("element '", e.name, "': count '", t[2], "' is not a non-negative integer");
      if (h.find(e.name) >= 0) bad("second element named '", e.name, "'");
      h.elements.push_back(std::move(e));
    } else if (t[0] == "property") {
      if (h.elements.empty()) bad("'property' before any 'element'");
      Element& e = h.elements.back();
      Property p;
      if (t.size() >= 2 && t[1] == "list") {
        if (t.size() != 5) bad("expected 'property list COUNT_TYPE ITEM_TYPE NAME'");
        p.count_type = parse_type(t[2]);
        p.type = parse_type(t[3]);
        p.name = std::string(t[4]);
        if (p.count_type == Type::None) bad("unknown list count type '", t[2], "'");
        if (!is_integer_type(p.count_type)) bad("list count type '", t[2], "' must be an integer type");
        if (p.type == Type::None) bad("unknown property type '", t[3], "'");
      } else {
        if (t.size() != 3) bad("expected 'property TYPE NAME'");
        p.type = parse_type(t[1]);
        p.name = std::string(t[2]);
        if (p.type == Type::None) bad("unknown property type '", t[1], "'");
      }
      if (e.find(p.name) >= 0) bad("element '", e.name, "': second property named '", p.name, "'");
      e.properties.push_back(std::move(p));
    } else if (t[0] == "end_header") {
      if (t.size() != 1) bad("unexpected text after 'end_header'");
      ended = true;
      break;
    } else {
      bad("unknown header keyword '", t[0], "'");
    }
  }
  if (!ended) fail(source, ": line ", line_no, ": no 'end_header' line (truncated or not a PLY header)");
  if (!have_format) fail(source, ": no 'format' line in the header");
  h.body_offset = pos;
  h.body_line = line_no + 1;

  // Refuse counts that cannot fit in the bytes that follow, before anything is allocated.
  const uint64_t left = data.size() - pos;
  uint64_t needed = 0;
  for (const Element& e : h.elements) {
    if (e.count == 0) continue;
    if (e.properties.empty())
      fail(source, ": line ", e.header_line, ": element '", e.name, "' has ", e.count, " rows but no properties");
    // Binary: the fixed part of each row; ASCII: a character and a separator per value.
    uint64_t row = h.format == Format::Ascii ? 2 * e.properties.size() : e.min_row_bytes();
    uint64_t room = left - std::min(left, needed) + (h.format == Format::Ascii ? 1 : 0);
    if (e.count > room / row)
      fail(source, ": line ", e.header_line, ": element '", e.name, "' claims ", e.count, " rows, which need at least ",
           row, " bytes each, but only ", left, " bytes follow the header (wrong count or truncated file)");
    needed += e.count * row;
  }
  return h;
}

BodyReader::BodyReader(std::string_view data, const Header& header, const std::string& source)
    : data_(data), header_(header), source_(source), pos_(header.body_offset), row_start_(header.body_offset),
      line_(header.body_line), row_line_(header.body_line)
{
}

std::string BodyReader::row_where() const
{
  return header_.format == Format::Ascii ? "line " + std::to_string(row_line_)
                                         : "byte offset " + std::to_string(row_start_);
}

std::string BodyReader::where() const
{
  return header_.format == Format::Ascii ? "line " + std::to_string(line_) : "byte offset " + std::to_string(pos_);
}

void BodyReader::bad_here(const std::string& cause) const { fail(source_, ": ", where(), ": ", cause); }

void BodyReader::need_bytes(uint64_t n, const Element& e) const
{
  if (n > data_.size() - pos_) [[unlikely]]
    truncated(n, e);
}

void BodyReader::truncated(uint64_t n, const Element& e) const
{
  bad_here("truncated: element '" + e.name + "' needs " + std::to_string(n) + " more bytes, only " +
           std::to_string(data_.size() - pos_) + " left");
}

double BodyReader::binary_value(Type t, size_t at) const
{
  return load_value(t, data_.data() + at, header_.format == Format::BinaryBigEndian);
}

// Reads the next non-blank body line into tokens_; false at the end of the data.
bool BodyReader::next_ascii_line()
{
  tokens_.clear();
  while (pos_ < data_.size()) {
    size_t nl = data_.find('\n', pos_);
    size_t end = nl == std::string::npos ? data_.size() : nl;
    std::string_view line(data_.data() + pos_, end - pos_);
    std::vector<std::string_view> t = split(line);
    if (t.empty()) {
      pos_ = nl == std::string::npos ? data_.size() : nl + 1;
      ++line_;
      continue;
    }
    tokens_.reserve(t.size());
    for (std::string_view s : t) {
      double v;
      if (!parse_number(s, v)) {
        std::string shown;
        for (char c : s.substr(0, 40)) shown += (c >= 32 && c < 127) ? c : '?';
        fail(source_, ": ", where(), ": '", shown, "' is not a number");
      }
      tokens_.push_back(v);
    }
    row_line_ = line_;
    pos_ = nl == std::string::npos ? data_.size() : nl + 1;
    ++line_;
    return true;
  }
  return false;
}

void BodyReader::read_row(const Element& e, double* scalars, std::vector<std::vector<double>>* lists)
{
  if (lists) lists->resize(e.properties.size());
  if (header_.format == Format::Ascii) {
    if (!next_ascii_line())
      bad_here("truncated: the data ends inside element '" + e.name + "' (fewer rows than its count)");
    size_t k = 0;
    auto fail_row = [&](const std::string& cause) { fail(source_, ": line ", row_line_, ": element '", e.name, "': ", cause); };
    for (size_t p = 0; p < e.properties.size(); ++p) {
      const Property& prop = e.properties[p];
      if (k >= tokens_.size())
        fail_row("row has " + std::to_string(tokens_.size()) + " values, too few for its properties");
      if (!prop.is_list()) {
        scalars[p] = tokens_[k++];
        continue;
      }
      double c = tokens_[k++];
      if (!(c >= 0) || c != std::floor(c)) fail_row("list '" + prop.name + "' has an invalid length");
      if (c > static_cast<double>(tokens_.size() - k)) {
        std::ostringstream claimed;  // c may be far beyond any integer type (found by fuzzing)
        claimed.precision(17);
        claimed << c;
        fail_row("list '" + prop.name + "' claims " + claimed.str() + " items but the row has only " +
                 std::to_string(tokens_.size() - k) + " more values");
      }
      size_t n = static_cast<size_t>(c);
      scalars[p] = c;
      if (lists) (*lists)[p].assign(tokens_.begin() + k, tokens_.begin() + k + n);
      k += n;
    }
    if (k != tokens_.size())
      fail_row("row has " + std::to_string(tokens_.size()) + " values, more than its properties take (" +
               std::to_string(k) + ")");
    return;
  }
  row_start_ = pos_;
  if (fixed_row_element_ != &e) {
    fixed_row_element_ = &e;
    fixed_row_bytes_ = e.has_lists() ? 0 : e.min_row_bytes();
  }
  if (fixed_row_bytes_ > 0 && fixed_row_bytes_ <= data_.size() - pos_) {  // no lists: one bounds check a row
    for (size_t p = 0; p < e.properties.size(); ++p) {
      const Type t = e.properties[p].type;
      scalars[p] = binary_value(t, pos_);
      pos_ += type_size(t);
    }
    return;
  }
  // Lists, or a row cut short (the loop names where it ends).
  for (size_t p = 0; p < e.properties.size(); ++p) {
    const Property& prop = e.properties[p];
    if (!prop.is_list()) {
      need_bytes(type_size(prop.type), e);
      scalars[p] = binary_value(prop.type, pos_);
      pos_ += type_size(prop.type);
      continue;
    }
    need_bytes(type_size(prop.count_type), e);
    double c = binary_value(prop.count_type, pos_);
    if (c < 0) bad_here("element '" + e.name + "': list '" + prop.name + "' has a negative length");
    pos_ += type_size(prop.count_type);
    uint64_t n = static_cast<uint64_t>(c);
    uint64_t bytes = n * type_size(prop.type);
    need_bytes(bytes, e);
    scalars[p] = c;
    if (lists) {
      std::vector<double>& out = (*lists)[p];
      out.resize(n);
      for (uint64_t i = 0; i < n; ++i) out[i] = binary_value(prop.type, pos_ + i * type_size(prop.type));
    }
    pos_ += bytes;
  }
}

void BodyReader::skip_rows(const Element& e, uint64_t count)
{
  if (header_.format != Format::Ascii && !e.has_lists()) {
    uint64_t row = e.min_row_bytes();
    if (row && count > (data_.size() - pos_) / row)
      bad_here("truncated: element '" + e.name + "' needs " + std::to_string(count) + " rows of " +
               std::to_string(row) + " bytes, only " + std::to_string(data_.size() - pos_) + " bytes left");
    row_start_ = pos_;
    pos_ += count * row;
    return;
  }
  std::vector<double> scratch(e.properties.size());
  for (uint64_t i = 0; i < count; ++i) read_row(e, scratch.data(), nullptr);
}

}  // namespace bc::ply
