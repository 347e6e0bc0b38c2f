#pragma once
// Whitespace tokens and strict numbers for the text formats (VTK, PLY, CSV headers).
#include <charconv>
#include <string_view>
#include <system_error>
#include <vector>

namespace bc::text {

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

inline std::vector<std::string_view> split_whitespace(std::string_view line)
{
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

// The whole token must be a number (a leading '+' allowed); no locale, no partial parses.
inline bool parse_number(std::string_view s, double& out)
{
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

}  // namespace bc::text
