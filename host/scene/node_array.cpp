#include "scene/node_array.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace bc {
namespace {

bool is_space(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Bytes that matter to scan_scene_text inside a nested value: strings and brackets.
constexpr std::array<bool, 256> kNestingBytes = [] {
  std::array<bool, 256> t{};
  for (unsigned char c : {'"', '[', ']', '{', '}'}) t[c] = true;
  return t;
}();

// Whether a top-level key's text (between its quotes) spells "nodes", escapes decoded.
bool is_nodes_key(std::string_view raw, bool has_escape)
{
  if (!has_escape) return raw == "nodes";
  try {
    return nlohmann::json::parse("\"" + std::string(raw) + "\"").get<std::string>() == "nodes";
  } catch (const nlohmann::json::exception&) {
    return false;  // not a valid string: the parse of the text reports it
  }
}

std::string shown_byte(char c)
{
  auto u = static_cast<unsigned char>(c);
  if (u >= 32 && u < 127) return std::string("'") + c + "'";
  static const char* hex = "0123456789abcdef";
  return std::string("byte 0x") + hex[u >> 4] + hex[u & 15];
}

// Thrown inside the parser, caught by parse_node_array.
struct Malformed {
  size_t offset;
  std::string cause;
};

class NodeArrayParser {
 public:
  NodeArrayParser(std::string_view text, NodeArraySpan span) : t_(text.substr(0, span.end)), i_(span.begin) {}

  void parse(NodeArray& out)
  {
    // A node takes at least 10 bytes ("[0,0,0,1],"): room for all without regrowing (pages
    // beyond those filled are never touched).
    out.nodes.reserve(std::min<size_t>((t_.size() - i_) / 10 + 1, kMaxNodes));
    ++i_;  // '['
    skip_space();
    if (peek() == ']') {
      ++i_;
    } else {
      for (size_t index = 0;; ++index) {
        element(out, index);
        out.count = index + 1;
        if (!another(']', "the node")) break;
      }
    }
    if (i_ != t_.size()) throw std::logic_error("parse_node_array: the array ends before the span found by the scan");
  }

 private:
  char peek() const { return i_ < t_.size() ? t_[i_] : '\0'; }
  std::string next_shown() const { return i_ < t_.size() ? shown_byte(t_[i_]) : "the end of the array"; }
  void skip_space()
  {
    while (i_ < t_.size() && is_space(t_[i_])) ++i_;
  }

  // After an item of an array or object: true at a ',' (and the next item's start), false
  // past the closing bracket.
  bool another(char close, const char* item)
  {
    skip_space();
    if (peek() == ',') {
      ++i_;
      skip_space();
      return true;
    }
    if (peek() != close) malformed(std::string("expected ',' or '") + close + "' after " + item + ", got " + next_shown());
    ++i_;
    return false;
  }

  [[noreturn]] void malformed(const std::string& cause) const
  {
    std::string where = "nodes[" + std::to_string(index_) + "]";
    if (value_ >= 0) where += "[" + std::to_string(value_) + "]";
    throw Malformed{i_, where + ": " + cause};
  }

  static void note(NodeArray& out, size_t index, int value, std::string cause)
  {
    if (!out.node_error) out.node_error = NodeArray::NodeError{index, value, std::move(cause)};
  }

  // One element of the array: a node, or any other value (an error noted, parsing goes on:
  // malformed JSON after it is reported first, as a DOM parse would).
  void element(NodeArray& out, size_t index)
  {
    index_ = index;
    value_ = -1;
    const char* shape = "expected [x, y, z, R] or [x, y, z, R, s]";
    if (peek() != '[') {
      value();
      note(out, index, -1, shape);
      return;
    }
    ++i_;
    skip_space();
    double v[5] = {0, 0, 0, 0, 0};
    const char* type[5] = {nullptr, nullptr, nullptr, nullptr, nullptr};  // nullptr: a number
    int k = 0;
    if (peek() == ']') {
      ++i_;
    } else {
      for (;; ++k) {
        value_ = k;
        double x = 0;
        const char* ty = nullptr;
        char c = peek();
        if (c == '-' || is_digit(c)) x = number();
        else ty = value();
        if (k < 5) v[k] = x, type[k] = ty;
        if (!another(']', "the value")) {
          ++k;
          break;
        }
      }
    }
    if (k != 4 && k != 5) return note(out, index, -1, shape);
    for (int j = 0; j < k; ++j)
      if (type[j]) return note(out, index, j, std::string("expected a number, got ") + type[j]);
    if (out.node_error || out.nodes.size() >= kMaxNodes) return;  // the scene fails: keep no more
    out.nodes.push_back({{v[0], v[1], v[2]}, v[3], k == 5 ? v[4] : 1.0});
  }

  // Skips any JSON value, checking its grammar; returns its type as nlohmann names it.
  const char* value()
  {
    char c = peek();
    switch (c) {
      case '[':
      case '{': {
        ++i_;
        skip_space();
        const char close = c == '[' ? ']' : '}';
        if (peek() == close) {
          ++i_;
          return c == '[' ? "array" : "object";
        }
        for (;;) {
          if (c == '{') {
            if (peek() != '"') malformed("expected a string as an object key, got " + next_shown());
            string();
            skip_space();
            if (peek() != ':') malformed("expected ':' after an object key, got " + next_shown());
            ++i_;
            skip_space();
          }
          value();
          if (!another(close, "the value")) return c == '[' ? "array" : "object";
        }
      }
      case '"': string(); return "string";
      case 't': literal("true"); return "boolean";
      case 'f': literal("false"); return "boolean";
      case 'n': literal("null"); return "null";
      default:
        if (c == '-' || is_digit(c)) {
          number();
          return "number";
        }
        if (c == 'N' || c == 'I' || c == 'i')
          malformed("invalid literal " + shown_byte(c) + " (NaN and Infinity are not JSON numbers)");
        malformed("expected a value, got " + next_shown());
    }
  }

  void literal(const char* word)
  {
    std::string_view w(word);
    if (t_.compare(i_, w.size(), w) != 0) malformed("invalid literal (expected " + std::string(w) + ")");
    i_ += w.size();
  }

  // A JSON number (the grammar checked here, as from_chars is more lenient), converted.
  void digits()
  {
    if (!is_digit(peek())) malformed("invalid number: expected a digit, got " + next_shown());
    while (is_digit(peek())) ++i_;
  }

  double number()
  {
    const size_t begin = i_;
    if (peek() == '-') ++i_;
    if (peek() == '0') ++i_;
    else digits();
    bool integer = true;
    if (peek() == '.') {
      ++i_;
      integer = false;
      digits();
    }
    if (peek() == 'e' || peek() == 'E') {
      ++i_;
      integer = false;
      if (peek() == '+' || peek() == '-') ++i_;
      digits();
    }
    const char* first = t_.data() + begin;
    const char* last = t_.data() + i_;
    double x = 0;
    auto [end, ec] = std::from_chars(first, last, x);
    if (ec == std::errc::result_out_of_range) {
      // Beyond a double either way: strtod, as nlohmann::json, gives inf (refused below) or a
      // subnormal or 0 (kept).
      x = std::strtod(std::string(first, last).c_str(), nullptr);
    } else if (ec != std::errc() || end != last) {
      throw std::logic_error("parse_node_array: from_chars refused a checked number");
    }
    if (!std::isfinite(x)) {
      i_ = begin;
      malformed("number overflow parsing '" + std::string(first, last) + "'");
    }
    return integer && x == 0 ? 0.0 : x;  // nlohmann reads "-0" as the integer 0
  }

  // A JSON string: escapes, no control characters, well-formed UTF-8 (nlohmann's rules).
  void string()
  {
    ++i_;  // '"'
    for (;;) {
      if (i_ >= t_.size()) malformed("unterminated string");
      auto c = static_cast<unsigned char>(t_[i_]);
      if (c == '"') {
        ++i_;
        return;
      }
      if (c == '\\') {
        escape();
      } else if (c < 0x20) {
        malformed("control character " + shown_byte(static_cast<char>(c)) + " in a string (it must be escaped)");
      } else if (c < 0x80) {
        ++i_;
      } else {
        utf8_sequence(c);
      }
    }
  }

  void escape()
  {
    ++i_;  // '\\'
    char e = peek();
    if (e == '"' || e == '\\' || e == '/' || e == 'b' || e == 'f' || e == 'n' || e == 'r' || e == 't') {
      ++i_;
      return;
    }
    if (e != 'u') malformed("invalid escape \\" + std::string(1, e) + " in a string");
    unsigned code = hex4();
    if (code >= 0xDC00 && code <= 0xDFFF) malformed("\\u escape of a lone low surrogate");
    if (code >= 0xD800 && code <= 0xDBFF) {
      if (peek() != '\\' || i_ + 1 >= t_.size() || t_[i_ + 1] != 'u')
        malformed("\\u escape of a high surrogate without its low surrogate");
      ++i_;
      unsigned low = hex4();
      if (low < 0xDC00 || low > 0xDFFF) malformed("\\u escape of a high surrogate without its low surrogate");
    }
  }

  unsigned hex4()  // at the 'u' of \uXXXX
  {
    ++i_;
    unsigned code = 0;
    for (int k = 0; k < 4; ++k, ++i_) {
      char h = peek();
      int d = is_digit(h) ? h - '0' : (h >= 'a' && h <= 'f') ? h - 'a' + 10 : (h >= 'A' && h <= 'F') ? h - 'A' + 10 : -1;
      if (d < 0) malformed("\\u escape needs 4 hexadecimal digits");
      code = code * 16 + static_cast<unsigned>(d);
    }
    return code;
  }

  // A multi-byte UTF-8 character whose lead byte is `lead` (RFC 3629: no overlong forms,
  // no surrogates, nothing past U+10FFFF).
  void utf8_sequence(unsigned char lead)
  {
    int more = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
    if (lead >= 0xC2 && lead <= 0xDF) more = 1;
    else if (lead == 0xE0) more = 2, lo = 0xA0;
    else if (lead == 0xED) more = 2, hi = 0x9F;
    else if (lead >= 0xE1 && lead <= 0xEF) more = 2;
    else if (lead == 0xF0) more = 3, lo = 0x90;
    else if (lead == 0xF4) more = 3, hi = 0x8F;
    else if (lead >= 0xF1 && lead <= 0xF3) more = 3;
    else malformed("invalid UTF-8 " + shown_byte(static_cast<char>(lead)) + " in a string");
    ++i_;
    for (int k = 0; k < more; ++k, ++i_) {
      auto b = static_cast<unsigned char>(peek());
      if (i_ >= t_.size() || b < (k == 0 ? lo : 0x80) || b > (k == 0 ? hi : 0xBF))
        malformed("invalid UTF-8 sequence in a string");
    }
  }

  std::string_view t_;
  size_t i_;
  size_t index_ = 0;  // the node being read, for messages
  int value_ = -1;    // its value being read, -1 between values
};

}  // namespace

std::optional<NodeArraySpan> scan_scene_text(std::string_view text, const std::string& source)
{
  std::optional<NodeArraySpan> span;
  constexpr size_t kNone = static_cast<size_t>(-1);
  size_t open = kNone;  // the '[' of the top-level "nodes" value being scanned
  int depth = 0;
  bool top_object = false, expect_key = false;
  enum class After { Other, NodesKey, NodesColon } after = After::Other;
  const char* d = text.data();
  const size_t n = text.size();
  for (size_t i = 0; i < n; ++i) {
    if (depth >= 2)  // inside a nested value only strings and brackets matter
      while (i < n && !kNestingBytes[static_cast<unsigned char>(d[i])]) ++i;
    if (i >= n) break;
    const char c = d[i];
    switch (c) {
      case '"': {
        size_t close = i + 1;
        bool escaped = false;
        for (; close < n && d[close] != '"'; ++close)
          if (d[close] == '\\') ++close, escaped = true;
        bool key = depth == 1 && top_object && expect_key && close < n;
        if (key && is_nodes_key(text.substr(i + 1, close - i - 1), escaped)) {
          after = After::NodesKey;
          span.reset();  // a later "nodes" replaces an earlier one
        } else {
          after = After::Other;
        }
        expect_key = false;
        i = close;
        break;
      }
      case '[':
      case '{':
        if (++depth > kMaxJsonDepth)
          fail(source, ":", 1 + std::count(d, d + i, '\n'), ": JSON nested deeper than ", kMaxJsonDepth, " levels");
        if (depth == 1) top_object = c == '{';
        if (depth == 2 && c == '[' && after == After::NodesColon) open = i;
        expect_key = depth == 1 && c == '{';
        after = After::Other;
        break;
      case ']':
      case '}':
        if (depth == 2 && open != kNone) {
          if (c == ']') span = NodeArraySpan{open, i + 1};
          open = kNone;
        }
        --depth;
        expect_key = false;
        after = After::Other;
        break;
      case ':':
        after = after == After::NodesKey && depth == 1 ? After::NodesColon : After::Other;
        expect_key = false;
        break;
      case ',':
        expect_key = depth == 1;
        after = After::Other;
        break;
      case ' ':
      case '\t':
      case '\n':
      case '\r': break;
      default:
        expect_key = false;
        after = After::Other;
        break;
    }
  }
  return span;
}

NodeArray parse_node_array(std::string_view text, NodeArraySpan span)
{
  NodeArray out;
  try {
    NodeArrayParser(text, span).parse(out);
  } catch (const Malformed& m) {
    out.syntax_error = NodeArray::SyntaxError{m.offset, m.cause};
  }
  return out;
}

}  // namespace bc
